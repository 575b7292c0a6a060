// A per-process scratch directory for the viz tests, removed when the test process exits.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace firefleet::viz::testing {

// Returns a path `name` inside /tmp/firefleet_viz_<suite>_<pid>/ (created on first use).
inline std::string TempPath(const std::string& suite, const std::string& name) {
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      std::error_code ec;
      if (!path.empty()) std::filesystem::remove_all(path, ec);
    }
  };
  static Dir dir;
  if (dir.path.empty()) {
    dir.path = std::filesystem::temp_directory_path() /
               ("firefleet_viz_" + suite + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir.path);
  }
  return (dir.path / name).string();
}

}  // namespace firefleet::viz::testing
