#pragma once
// Where the project's shipped files are, for every program: installed (a Debian package, a
// `cmake --install` prefix, or a package extracted anywhere) or in the build tree.
#include <filesystem>

namespace pkm::layout {

/// The project's version (CMake's project(VERSION)): the Debian packages' and `pkmctl --version`.
const char* version();

/// The folder holding the shipped files under the source tree's relative paths
/// (deploy/dds/…, deploy/graphs/…, scenarios/files/…), the first that exists of:
/// 1. the running program's own prefix, <prefix>/share/pkm_cell for <prefix>/bin/PROGRAM — so an
///    installed or extracted package uses its own files, wherever it lies;
/// 2. the source tree the program was built from (a build-tree program; a program of another
///    project linking the libraries on the machine that built them);
/// 3. the install prefix configured at build time, then the Debian package's (/usr): a program
///    of another project on a machine where the project is installed.
std::filesystem::path shipped_dir();

/// `relative` (a source-tree path such as "deploy/dds/cyclone_loopback.xml") under shipped_dir().
std::filesystem::path shipped_file(const std::filesystem::path& relative);

}  // namespace pkm::layout
