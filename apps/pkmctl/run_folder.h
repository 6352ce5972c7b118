#pragma once
// A run's folder, `runs/<graph>-<time ms>`: claimed atomically (create_directory), so that two
// launches from one working directory in the same millisecond (two cells on two domains, say)
// never share one — the second gets `-2`, then `-3`, …
#include <filesystem>
#include <string>

namespace pkmctl {

/// Creates and returns `runs/<name>-<stamp_ms>` (or the first free `…-N`, N ≥ 2) under `runs`,
/// creating `runs` if needed.
std::filesystem::path claim_run_folder(const std::filesystem::path& runs, const std::string& name,
                                       long long stamp_ms);

}  // namespace pkmctl
