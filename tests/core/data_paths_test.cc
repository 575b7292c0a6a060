// runtime/core/data_paths: where an installed binary's configuration is, and that a binary run
// from its build tree (this test's) sees no installation around it and keeps the source tree.
#include "runtime/core/data_paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "runtime/core/check.h"

namespace firefleet::core {
namespace {

TEST(DataPaths, ConfigurationOfUsrIsEtc) {
  EXPECT_EQ(ConfigDirOfPrefix("/usr"), "/etc/firefleet");
  EXPECT_EQ(ConfigDirOfPrefix("/usr/"), "/etc/firefleet");
  EXPECT_EQ(ConfigDirOfPrefix("/tmp/root/usr"), "/tmp/root/etc/firefleet");  // a scratch root
  EXPECT_EQ(ConfigDirOfPrefix("/usr/local"), "/usr/local/etc/firefleet");
  EXPECT_EQ(ConfigDirOfPrefix("/opt/firefleet"), "/opt/firefleet/etc/firefleet");
}

TEST(DataPaths, ABuildTreeBinaryUsesTheSourceTree) {
  unsetenv("FIREFLEET_NO_SOURCE_TREE");
  ASSERT_NE(ExecutableDir(), "");
  EXPECT_EQ(InstalledDataDir(), "") << "build/bin/../share/firefleet should not exist";
  EXPECT_EQ(InstalledConfigDir(), "");
  EXPECT_EQ(FindSharedFile("models/madqn_default.ffm", "models/madqn_default.ffm"),
            std::string(FIREFLEET_SOURCE_ROOT) + "/models/madqn_default.ffm");
  // An existing installed candidate wins over the source tree.
  const std::string self = ExecutableDir() + "/core_tests";
  EXPECT_EQ(FindDataFile({"", "/nonexistent/x", self}, "models/madqn_default.ffm"), self);
}

TEST(DataPaths, WithoutTheFallbackNothingInstalledIsOneError) {
  setenv("FIREFLEET_NO_SOURCE_TREE", "1", 1);
  EXPECT_FALSE(SourceTreeFallbackAllowed());
  try {
    FindSharedFile("models/madqn_default.ffm", "models/madqn_default.ffm");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("FIREFLEET_NO_SOURCE_TREE"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // An installed directory whose file was removed: that path, for the caller's error.
  EXPECT_EQ(FindDataFile({"", "/nonexistent/x"}, "models/madqn_default.ffm"), "/nonexistent/x");
  setenv("FIREFLEET_NO_SOURCE_TREE", "0", 1);
  EXPECT_TRUE(SourceTreeFallbackAllowed());
  unsetenv("FIREFLEET_NO_SOURCE_TREE");
}

}  // namespace
}  // namespace firefleet::core
