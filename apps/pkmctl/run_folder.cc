#include "run_folder.h"

#include <stdexcept>

namespace pkmctl {

std::filesystem::path claim_run_folder(const std::filesystem::path& runs, const std::string& name,
                                       long long stamp_ms) {
  std::filesystem::create_directories(runs);
  const std::string base = name + "-" + std::to_string(stamp_ms);
  for (int n = 1; n < 1000; ++n) {
    const auto dir = runs / (n == 1 ? base : base + "-" + std::to_string(n));
    if (std::filesystem::create_directory(dir)) return dir;  // false: another run has it
  }
  throw std::runtime_error((runs / base).string() + ": 999 runs claimed this name already");
}

}  // namespace pkmctl
