#include "pkm/layout.h"

#include <system_error>

namespace pkm::layout {

namespace fs = std::filesystem;

namespace {
// A folder holds the shipped files when it has the DDS profiles every participant starts from.
bool holds_shipped_files(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "deploy" / "dds" / "fastdds_loopback.xml", ec);
}

fs::path own_prefix_dir() {
  std::error_code ec;
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return program.parent_path().parent_path() / PKM_INSTALL_DATA_SUBDIR;
}
}  // namespace

fs::path shipped_dir() {
  // Found once: the program's place does not change while it runs.
  static const fs::path dir = [] {
    for (const fs::path& candidate :
         {own_prefix_dir(), fs::path(PKM_SOURCE_DIR), fs::path(PKM_INSTALL_DATA_DIR),
          fs::path(PKM_PACKAGE_DATA_DIR)})
      if (!candidate.empty() && holds_shipped_files(candidate)) return candidate.lexically_normal();
    return fs::path(PKM_INSTALL_DATA_DIR);
  }();
  return dir;
}

const char* version() {
  return PKM_VERSION;
}

fs::path shipped_file(const fs::path& relative) {
  return shipped_dir() / relative;
}

}  // namespace pkm::layout
