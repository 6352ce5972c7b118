// A plugin built for another plugin API version (its manifest says 0).
#include "pkm/controllers/plugin.h"

extern "C" __attribute__((visibility("default"))) const pkm::controllers::PluginManifest*
pkm_controller_plugin() {
  static const pkm::controllers::PluginManifest manifest{0, pkm::controllers::plugin_layout(),
                                                         "old", nullptr, 0};
  return &manifest;
}
