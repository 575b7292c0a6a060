// Where the binaries find their data files (the default Fast DDS profile, the shipped models,
// helper scripts): beside the installed executable first, then the source tree the binary was
// built from. An installed binary (Debian packages, `cmake --install`) uses
//   <prefix>/share/firefleet/...         shared data (prefix = the executable's ../)
//   /etc/firefleet/...                   configuration, for prefix /usr; <root>/etc/firefleet for
//                                        <root>/usr (a scratch root); <prefix>/etc/firefleet else
// and a binary run from its build tree, where neither exists, uses the source tree compiled in
// (FIREFLEET_SOURCE_ROOT). Setting FIREFLEET_NO_SOURCE_TREE=1 turns that fallback off, so a test
// can prove that an installed binary needs nothing of the tree it was built from.
// In the Python module the executable is the interpreter (/usr/bin/python3): there the installed
// files of firefleet-common are used when that package is installed, else the source tree.
#pragma once

#include <string>
#include <vector>

namespace firefleet::core {

// Directory of the running executable (/proc/self/exe, symlinks resolved); "" if unknown.
std::string ExecutableDir();

// <prefix>/share/firefleet and the configuration directory of the running executable, where
// prefix is the parent of the executable's directory; "" when that directory does not exist or
// the executable's directory is not named bin (a build tree has neither).
std::string InstalledDataDir();
std::string InstalledConfigDir();
// The configuration directory of an installation prefix, whether or not it exists:
// /usr -> /etc/firefleet, <root>/usr -> <root>/etc/firefleet, else <prefix>/etc/firefleet.
std::string ConfigDirOfPrefix(const std::string& prefix);

// False when $FIREFLEET_NO_SOURCE_TREE is set to anything but "" or "0".
bool SourceTreeFallbackAllowed();

// A data file: the first of `installed` (absolute paths, "" entries skipped) that exists, else
// FIREFLEET_SOURCE_ROOT/`source_relative` when the fallback is allowed (what a build tree has
// always used, whether or not it exists). Without the fallback and with no installed file: the
// first non-empty candidate (installed directory, file removed: the caller's "cannot open"
// error names it), and with no candidate at all, throws one line saying so.
std::string FindDataFile(const std::vector<std::string>& installed,
                         const std::string& source_relative);

// FindDataFile for a file of the shared data directory: <share>/`share_relative`, else the
// source tree's `source_relative`.
std::string FindSharedFile(const std::string& share_relative, const std::string& source_relative);

}  // namespace firefleet::core
