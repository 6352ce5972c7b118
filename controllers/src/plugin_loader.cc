#include "pkm/controllers/plugin_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>

namespace pkm::controllers {
namespace {

std::string hex(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex << v;
  return s.str();
}

// The manifest of an opened library, checked; throws naming `file`.
const PluginManifest* checked_manifest(void* handle, const std::string& file) {
  using EntryPoint = const PluginManifest* (*)();
  const auto entry = reinterpret_cast<EntryPoint>(dlsym(handle, kPluginEntryPoint));
  if (!entry)
    throw PluginError(file + ": no entry point " + kPluginEntryPoint +
                      "() (a control-law plugin defines it with PKM_CONTROLLER_PLUGIN, "
                      "pkm/controllers/plugin.h)");
  const PluginManifest* m = entry();
  if (!m) throw PluginError(file + ": its entry point gave no manifest");
  if (m->api_version != PKM_CONTROLLER_PLUGIN_API_VERSION)
    throw PluginError(file + ": built for controller plugin API " + std::to_string(m->api_version) +
                      ", this pkm-cell has API " +
                      std::to_string(PKM_CONTROLLER_PLUGIN_API_VERSION) +
                      ": rebuild it against this pkm-cell");
  if (m->layout != plugin_layout())
    throw PluginError(file + ": built against another pkm-cell or toolchain (layout " +
                      hex(m->layout) + ", this pkm-cell's " + hex(plugin_layout()) +
                      "): rebuild it against this pkm-cell");
  if (m->law_count == 0 || !m->laws) throw PluginError(file + ": it exports no law");
  for (std::size_t i = 0; i < m->law_count; ++i)
    if (!m->laws[i].name || !m->laws[i].make)
      throw PluginError(file + ": its law " + std::to_string(i + 1) + " has no name or factory");
  return m;
}

}  // namespace

std::vector<std::string_view> LoadedPlugin::law_names() const {
  std::vector<std::string_view> names;
  for (std::size_t i = 0; i < manifest->law_count; ++i) names.push_back(manifest->laws[i].name);
  return names;
}

PluginLawFactory LoadedPlugin::factory(std::string_view law) const {
  std::string names;
  for (std::size_t i = 0; i < manifest->law_count; ++i) {
    if (law == manifest->laws[i].name) return manifest->laws[i].make;
    names += (names.empty() ? "" : ", ") + std::string(manifest->laws[i].name);
  }
  throw PluginError(path + " (" + manifest->name + ") exports no law '" + std::string(law) +
                    "'; it exports: " + names);
}

const LoadedPlugin& load_plugin(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::string, LoadedPlugin> loaded;  // never unloaded
  const std::string file = path.string();
  const std::lock_guard lock(mutex);
  if (const auto it = loaded.find(file); it != loaded.end()) return it->second;
  // RTLD_LOCAL: two plugins may define the same names; RTLD_NOW: a missing symbol fails here.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw PluginError(file + ": cannot load the plugin: " + dlerror());
  try {
    LoadedPlugin p{file, checked_manifest(handle, file)};
    return loaded.emplace(file, p).first->second;
  } catch (...) {
    dlclose(handle);
    throw;
  }
}

std::filesystem::path installed_plugin_dir() {
  return PKM_INSTALLED_PLUGIN_DIR;
}

std::filesystem::path find_plugin(const std::string& name, const std::filesystem::path& base_dir) {
  namespace fs = std::filesystem;
  if (name.empty()) throw PluginError("expected the plugin's file name");
  const fs::path given(name);
  if (given.is_absolute() || name.find('/') != std::string::npos) {
    const fs::path p = given.is_absolute() ? given : base_dir / given;
    if (!fs::exists(p)) throw PluginError(name + ": no such file (" + p.string() + ")");
    return fs::absolute(p).lexically_normal();
  }
  std::vector<fs::path> dirs{base_dir.empty() ? fs::path(".") : base_dir};
  if (const char* env = std::getenv("PKM_PLUGIN_PATH")) {
    std::stringstream list(env);
    for (std::string dir; std::getline(list, dir, ':');)
      if (!dir.empty()) dirs.emplace_back(dir);
  }
  dirs.push_back(installed_plugin_dir());
  std::string looked;
  for (const auto& dir : dirs) {
    if (fs::exists(dir / given)) return fs::absolute(dir / given).lexically_normal();
    looked += (looked.empty() ? "" : ", ") + dir.string();
  }
  throw PluginError(name + ": no such plugin in " + looked + " ($PKM_PLUGIN_PATH adds folders)");
}

}  // namespace pkm::controllers
