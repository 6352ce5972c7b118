#pragma once
// The host's side of control-law plugins (plugin.h): a plugin found, loaded once per process and
// kept loaded (its code may run until the process ends), its manifest checked, its laws by name.
// Every failure is a PluginError naming the file and what failed.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pkm/controllers/plugin.h"

namespace pkm::controllers {

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadedPlugin {
  std::string path;  ///< as loaded
  const PluginManifest* manifest = nullptr;
  std::vector<std::string_view> law_names() const;
  /// Throws PluginError naming the plugin's laws when it has none called `law`.
  PluginLawFactory factory(std::string_view law) const;
};

/// The plugin at `path` (loaded at the first call, the same one after). Throws PluginError: the
/// file cannot be loaded (dlopen's reason), it has no entry point, its API version or layout
/// fingerprint is not this pkm-cell's (both named), or it exports no law.
const LoadedPlugin& load_plugin(const std::filesystem::path& path);

/// Where the plugin a scenario names is: a name with a '/' is a path, relative to `base_dir`
/// (the scenario's folder); a bare file name is looked for in `base_dir`, then in each folder of
/// $PKM_PLUGIN_PATH (':'-separated), then in the installed plugin folder
/// (<prefix>/lib/pkm_cell/plugins). Throws PluginError saying where it looked.
std::filesystem::path find_plugin(const std::string& name, const std::filesystem::path& base_dir);

/// The installed plugin folder this build searches.
std::filesystem::path installed_plugin_dir();

}  // namespace pkm::controllers
