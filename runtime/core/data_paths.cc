#include "runtime/core/data_paths.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "runtime/core/check.h"

namespace firefleet::core {
namespace fs = std::filesystem;

namespace {

// The parent of the executable's bin directory, or "" when it is not in one.
fs::path InstallPrefix() {
  const std::string dir = ExecutableDir();
  if (dir.empty()) return {};
  const fs::path bin(dir);
  if (bin.filename() != "bin") return {};
  return bin.parent_path();
}

bool Exists(const std::string& path) {
  std::error_code ec;
  return !path.empty() && fs::is_regular_file(path, ec);
}

bool IsDirectory(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

}  // namespace

std::string ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return exe.parent_path().string();
}

std::string InstalledDataDir() {
  const fs::path prefix = InstallPrefix();
  if (prefix.empty()) return "";
  const fs::path dir = prefix / "share" / "firefleet";
  return IsDirectory(dir) ? dir.string() : "";
}

std::string ConfigDirOfPrefix(const std::string& prefix) {
  const fs::path p = fs::path(prefix).lexically_normal();
  const fs::path trimmed = p.has_filename() ? p : p.parent_path();  // "/usr/" as "/usr"
  // Debian (and the FHS) keep the configuration of /usr in /etc, i.e. ../etc of the prefix;
  // that also holds for a package tree unpacked under a scratch root.
  if (trimmed.filename() == "usr") return (trimmed.parent_path() / "etc" / "firefleet").string();
  return (trimmed / "etc" / "firefleet").string();
}

std::string InstalledConfigDir() {
  const fs::path prefix = InstallPrefix();
  if (prefix.empty()) return "";
  const std::string dir = ConfigDirOfPrefix(prefix.string());
  return IsDirectory(dir) ? dir : "";
}

bool SourceTreeFallbackAllowed() {
  const char* env = std::getenv("FIREFLEET_NO_SOURCE_TREE");
  return env == nullptr || *env == '\0' || std::string(env) == "0";
}

std::string FindDataFile(const std::vector<std::string>& installed,
                         const std::string& source_relative) {
  for (const std::string& path : installed) {
    if (Exists(path)) return path;
  }
  if (SourceTreeFallbackAllowed()) return std::string(FIREFLEET_SOURCE_ROOT) + "/" + source_relative;
  // Installed but missing (an operator removed it): the caller's "cannot open" names it.
  for (const std::string& path : installed) {
    if (!path.empty()) return path;
  }
  FIREFLEET_THROW("no installed ", source_relative, " beside ", ExecutableDir(),
                  " (nothing under ../share/firefleet or ../etc) and FIREFLEET_NO_SOURCE_TREE "
                  "forbids the source tree");
}

std::string FindSharedFile(const std::string& share_relative, const std::string& source_relative) {
  const std::string share = InstalledDataDir();
  return FindDataFile({share.empty() ? "" : share + "/" + share_relative}, source_relative);
}

}  // namespace firefleet::core
