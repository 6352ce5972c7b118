// Control-law plugins: a law from a shared library steps as the built-in one with the same
// formula does, to the bit, behind the same template method (hand-over, no allocation); every
// way a plugin can be wrong is refused naming the file and what failed.
#include "pkm/controllers/plugin_loader.h"

#include <gtest/gtest.h>

#include "law_fixture.h"
#include "pkm/controllers/registry.h"
#include "pkm/references/joint_reference.h"
#include "pkm/robots/catalogue.h"
#include "pkm/testing/allocation_counter.h"
#include "pkm/trajectory/builtin.h"

namespace pkm::controllers {
namespace {

const ParameterSet kGains{{"kp", {50.0}}, {"kd", {2.0}}};

struct Fixture : LawFixture {
  Fixture() : LawFixture("delta") {}
};

// What loading, finding or making a law of a plugin refused with ("" when nothing was).
template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Plugin, APluginsLawStepsAsTheBuiltInLawOfTheSameFormula) {
  Fixture f;
  EXPECT_EQ(load_plugin(PKM_TEST_LAWS).law_names(),
            (std::vector<std::string_view>{"test_pd", "throwing"}));
  auto mine = make_controller("test_pd", f.robot, kGains, PKM_TEST_LAWS);
  auto builtin = make_controller("pd", f.robot, kGains);
  EXPECT_EQ(mine->law(), "test_pd");
  JointVector a, b;
  const testing::AllocationScope allocations;
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(mine->step(f.input(i * 1e-3), 1e-3, a), StepResult::kOk);
    ASSERT_EQ(builtin->step(f.input(i * 1e-3), 1e-3, b), StepResult::kOk);
    ASSERT_EQ(a, b) << "cycle " << i;
  }
  EXPECT_EQ(allocations.allocations(), 0u);
  // The base class's hand-over, as for a built-in law.
  const JointVector applied = JointVector::Constant(3, 4.0);
  mine->hand_over(applied);
  ASSERT_EQ(mine->step(f.input(0.2), 1e-3, a), StepResult::kOk);
  EXPECT_LE((a - applied).norm(), 1e-12);
}

TEST(Plugin, EachWayAPluginIsWrongIsRefusedNamingTheFile) {
  Fixture f;
  const std::string good = PKM_TEST_LAWS, old_api = PKM_OLD_API_PLUGIN;
  const std::string no_entry = PKM_NO_ENTRY_PLUGIN;
  EXPECT_EQ(refusal([&] {
              (void)load_plugin("/nonexistent/libmine.so");
            }).rfind("/nonexistent/libmine.so: cannot load the plugin: ", 0),
            0u);
  EXPECT_EQ(refusal([&] { (void)load_plugin(no_entry); }),
            no_entry +
                ": no entry point pkm_controller_plugin() (a control-law plugin defines "
                "it with PKM_CONTROLLER_PLUGIN, pkm/controllers/plugin.h)");
  EXPECT_EQ(refusal([&] { (void)load_plugin(old_api); }),
            old_api +
                ": built for controller plugin API 0, this pkm-cell has API 1: rebuild it "
                "against this pkm-cell");
  EXPECT_EQ(refusal([&] { (void)make_controller("nope", f.robot, kGains, good); }),
            good + " (test_laws) exports no law 'nope'; it exports: test_pd, throwing");
  const std::string unknown = refusal([&] {
    (void)make_controller("test_pd", f.robot, {{"kp", {50.0}}, {"kd", {2.0}}, {"kq", {1.0}}}, good);
  });
  EXPECT_NE(unknown.find("test_pd"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("kq"), std::string::npos) << unknown;
  EXPECT_EQ(refusal([&] { (void)make_controller("throwing", f.robot, kGains, good); }),
            good + ": law throwing: its constructor threw: no gains for this robot");
}

TEST(Plugin, ABareNameIsFoundBesideTheScenarioThenOnThePluginPath) {
  const std::filesystem::path good = PKM_TEST_LAWS;
  const auto dir = good.parent_path();
  EXPECT_EQ(find_plugin(good.filename().string(), dir), good);
  setenv("PKM_PLUGIN_PATH", ("/nowhere:" + dir.string()).c_str(), 1);
  EXPECT_EQ(find_plugin(good.filename().string(), "/tmp"), good);
  unsetenv("PKM_PLUGIN_PATH");
  EXPECT_EQ(refusal([&] { (void)find_plugin("libabsent.so", "/tmp"); }),
            "libabsent.so: no such plugin in /tmp, " + installed_plugin_dir().string() +
                " ($PKM_PLUGIN_PATH adds folders)");
  EXPECT_EQ(refusal([&] { (void)find_plugin("lib/absent.so", "/tmp"); }),
            "lib/absent.so: no such file (/tmp/lib/absent.so)");
}

}  // namespace
}  // namespace pkm::controllers
