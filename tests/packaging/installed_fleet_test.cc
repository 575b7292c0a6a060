// A fleet run from the installed packages only: the .deb files that packages_test.sh built and
// unpacked into a scratch root (FIREFLEET_PKG_ROOT, outside the source tree), started by hand as
// an operator would (fire_server, base_station and the uav_agent processes of the scratch root,
// command lines from runtime/cli through the campaign's MakeCellCommandLines, no --profile and
// no --model: the installed defaults), with a working directory outside the source tree. Every
// installed process runs under strace, which lists every file it touches: none may be under the
// source tree (which holds the build tree), and the profile and the model must come from the
// scratch root. The outcome must equal the build tree's `firefleet sim` with the same options.
// Runs inside tests/dds/in_netns.sh on DDS domain 231 (232 leaves too few UDP ports for the
// default profile's participant ids), one test at a time (RESOURCE_LOCK).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/cli/node_command_lines.h"
#include "runtime/cli/world_options.h"
#include "tests/dds/process_test_util.h"
#include "tools/campaign_command_lines.h"

namespace firefleet {
namespace {

using testing::Process;
using testing::ReadFile;

const std::string kSource = FIREFLEET_SOURCE_ROOT;  // the build tree is inside it
const std::string kBuildBin = FIREFLEET_TEST_BIN_DIR;

std::string Root() {
  const char* root = std::getenv("FIREFLEET_PKG_ROOT");
  return root == nullptr ? "" : root;
}

// The test's working directory (outside the source tree); removed when the test passed.
std::string g_work_dir;

std::string WorkDir(const std::string& name) {
  g_work_dir = testing::TestDir("installed-" + name);
  std::filesystem::current_path(g_work_dir);
  setenv("PWD", g_work_dir.c_str(), 1);
  return g_work_dir;
}

// `argv` under strace, every file-related system call of it and its children into `trace`.
std::vector<std::string> Traced(const std::string& trace, const std::vector<std::string>& argv) {
  std::vector<std::string> out = {"/usr/bin/strace", "-f", "--seccomp-bpf", "-qq",
                                  "-e",             "trace=%file", "-o", trace};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

// Lines of a trace that name a path under the source (and build) tree, except those of a
// process whose last successful execve was a program outside <root>/usr/bin: launch runs Fast
// DDS's Python `fastdds shm clean`, whose interpreter looks around on its own, and that is not
// one of the packages' binaries. Threads and forked children (no execve of their own) count.
std::vector<std::string> SourceTreeLines(const std::string& trace) {
  std::vector<std::string> hits;
  std::map<std::string, bool> installed;  // pid -> its last execve was an installed binary
  // strace pads the pid to 5 columns: "6020  execve(" with a 4-digit pid.
  const std::regex exec("^([0-9]+) +execve\\(\"([^\"]*)\".* = 0$");
  std::istringstream in(ReadFile(trace));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, exec)) {
      installed[m[1]] = m[2].str().rfind(Root() + "/usr/bin/", 0) == 0;
    }
    const std::string pid = line.substr(0, line.find(' '));
    if (const auto it = installed.find(pid); it != installed.end() && !it->second) continue;
    if (line.find("\"" + kSource + "/") != std::string::npos ||
        line.find("\"" + kSource + "\"") != std::string::npos) {
      hits.push_back(line);
    }
  }
  return hits;
}

// A successful open of `path` in a trace.
bool Opened(const std::string& trace, const std::string& path) {
  const std::string text = ReadFile(trace);
  const std::regex re("open(at)?\\([^\"]*\"" + std::regex_replace(path, std::regex("[.+]"), "\\$&") +
                      "\"[^)]*\\) = [0-9]+");
  return std::regex_search(text, re);
}

void ExpectNoSourceTree(const std::string& trace) {
  const std::vector<std::string> hits = SourceTreeLines(trace);
  EXPECT_TRUE(hits.empty()) << trace << " touches the source tree, e.g. " << hits.front();
  EXPECT_FALSE(ReadFile(trace).empty()) << trace << " is empty (strace did not run?)";
}

// The build tree's `firefleet sim` with `world`: the reference outcome.
nlohmann::json Sim(const std::string& dir, const std::vector<std::string>& world) {
  std::vector<std::string> argv = {kBuildBin + "/firefleet", "sim", "--json", dir + "/sim.json"};
  argv.insert(argv.end(), world.begin(), world.end());
  Process sim(argv, dir + "/sim.log");
  EXPECT_TRUE(sim.Wait(60000) && sim.exited_ok()) << sim.log();
  return nlohmann::json::parse(ReadFile(dir + "/sim.json"));
}

class InstalledFleet : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(Root().empty()) << "FIREFLEET_PKG_ROOT is not set";
    ASSERT_TRUE(std::filesystem::exists(Root() + "/usr/bin/uav_agent"))
        << "no installed packages in " << Root() << " (the packaging.packages test makes them)";
    ASSERT_NE(Root().rfind(kSource + "/", 0), 0u) << "the scratch root must be outside the tree";
    // The installed defaults, not an override from the environment.
    unsetenv("FIREFLEET_DDS_PROFILE");
    unsetenv("FIREFLEET_NO_SOURCE_TREE");
  }
  void TearDown() override {
    if (g_work_dir.empty() || HasFailure()) return;  // kept for a look at the logs
    std::filesystem::current_path("/");
    std::filesystem::remove_all(g_work_dir);
  }
};

TEST_F(InstalledFleet, HandStartedNodesReproduceSimFromInstalledFilesOnly) {
  const std::string dir = WorkDir("nodes");
  const std::vector<std::string> world = {"--forest", "20", "--fires", "2",  "--agents",
                                          "3",        "--policy", "madqn", "--seed", "5"};
  const nlohmann::json ref = Sim(dir, world);

  cli::CommonOptions options;
  cli::po::options_description desc;
  cli::AddWorldOptions(desc, options);
  cli::ParseArgs(world, desc);
  cli::FinishWorldOptions(options);
  const tools::CellCommandLines lines =
      tools::MakeCellCommandLines(options, {.seed = 5, .domain = 231, .json = dir + "/server.json"});
  ASSERT_TRUE(lines.agents.at(0).world.model.empty()) << "the agents must fly the installed default";
  ASSERT_TRUE(lines.server.dds.profile_file.empty());

  const std::string bin = Root() + "/usr/bin";
  Process station(Traced(dir + "/station.strace", cli::Argv(bin + "/base_station", lines.station)),
                  dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (const cli::UavAgentCommandLine& a : lines.agents) {
    const std::string name = dir + "/agent" + std::to_string(a.id);
    agents.push_back(std::make_unique<Process>(
        Traced(name + ".strace", cli::Argv(bin + "/uav_agent", a)), name + ".log"));
  }
  Process server(Traced(dir + "/server.strace", cli::Argv(bin + "/fire_server", lines.server)),
                 dir + "/server.log");
  ASSERT_TRUE(server.Wait(120000)) << "fire_server did not finish";
  ASSERT_TRUE(server.exited_ok()) << server.log();
  for (auto& a : agents) {
    ASSERT_TRUE(a->Wait(30000)) << "an agent did not leave after the result";
    EXPECT_TRUE(a->exited_ok()) << a->log();
  }
  station.Signal(SIGTERM);
  ASSERT_TRUE(station.Wait(10000));

  const nlohmann::json e = nlohmann::json::parse(ReadFile(dir + "/server.json")).at("episodes").at(0);
  EXPECT_EQ(e.at("forest_digest"), ref.at("forest_digest"));
  EXPECT_EQ(e.at("tau_final"), ref.at("tau_final"));
  EXPECT_EQ(e.at("t_final"), ref.at("t_final"));

  for (const std::string trace : {"/station.strace", "/server.strace", "/agent0.strace",
                                  "/agent1.strace", "/agent2.strace"}) {
    ExpectNoSourceTree(dir + trace);
    // The default profile: the operator's copy in <root>/etc/firefleet.
    EXPECT_TRUE(Opened(dir + trace, Root() + "/etc/firefleet/firefleet_local.xml")) << trace;
  }
  for (const std::string trace : {"/agent0.strace", "/agent1.strace", "/agent2.strace"}) {
    EXPECT_TRUE(Opened(dir + trace, Root() + "/usr/share/firefleet/models/madqn_default.ffm"))
        << trace;
  }
}

TEST_F(InstalledFleet, InstalledLaunchStartsTheInstalledNodes) {
  const std::string dir = WorkDir("launch");
  const std::vector<std::string> world = {"--forest", "20", "--fires", "2",  "--agents",
                                          "3",        "--policy", "madqn", "--seed", "6"};
  const nlohmann::json ref = Sim(dir, world);
  std::vector<std::string> argv = {Root() + "/usr/bin/firefleet", "launch", "--domain", "231",
                                   "--quiet", "--logs", dir + "/logs", "--json",
                                   dir + "/launch.json"};
  argv.insert(argv.end(), world.begin(), world.end());
  Process launch(Traced(dir + "/launch.strace", argv), dir + "/launch.log");
  ASSERT_TRUE(launch.Wait(120000)) << "launch did not finish";
  ASSERT_TRUE(launch.exited_ok()) << launch.log();
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/launch.json"));
  EXPECT_EQ(j.at("forest_digest"), ref.at("forest_digest"));
  EXPECT_EQ(j.at("tau_final"), ref.at("tau_final"));
  ExpectNoSourceTree(dir + "/launch.strace");
  // launch ran the node binaries beside it, not the build tree's.
  const std::string trace = ReadFile(dir + "/launch.strace");
  EXPECT_NE(trace.find("execve(\"" + Root() + "/usr/bin/uav_agent\""), std::string::npos);
  EXPECT_NE(trace.find("execve(\"" + Root() + "/usr/bin/fire_server\""), std::string::npos);
}

// FIREFLEET_NO_SOURCE_TREE=1 takes the source tree away: the build tree's binary then has no
// model and says so in one line, while the installed one still finds its own.
TEST_F(InstalledFleet, WithoutTheSourceTreeOnlyTheInstalledBinaryFindsTheModel) {
  const std::string dir = WorkDir("no-source");
  const std::vector<std::string> world = {"--forest", "20", "--fires", "2",  "--agents",
                                          "3",        "--policy", "madqn", "--seed", "7"};
  const auto run = [&](const std::string& firefleet, const std::string& name) {
    std::vector<std::string> argv = {"/usr/bin/env", "FIREFLEET_NO_SOURCE_TREE=1", firefleet,
                                     "sim", "--json", dir + "/" + name + ".json"};
    argv.insert(argv.end(), world.begin(), world.end());
    auto p = std::make_unique<Process>(argv, dir + "/" + name + ".log");
    EXPECT_TRUE(p->Wait(60000));
    return p;
  };
  const auto built = run(kBuildBin + "/firefleet", "built");
  EXPECT_FALSE(built->exited_ok());
  const std::string error = built->log();
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << error;
  EXPECT_NE(error.find("FIREFLEET_NO_SOURCE_TREE"), std::string::npos) << error;

  const auto installed = run(Root() + "/usr/bin/firefleet", "installed");
  ASSERT_TRUE(installed->exited_ok()) << installed->log();
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/installed.json"));
  EXPECT_EQ(j.at("forest_digest"), Sim(dir, world).at("forest_digest"));
}

}  // namespace
}  // namespace firefleet
