// firefleet robotarium export: writes a self-contained Robotarium experiment, the submission a
// Robotarium user makes. DIR/main.py (tools/robotarium/main.py, compiled into this binary) needs
// only numpy and rps; DIR/experiment.json holds the world options, the arena, the policy, the
// seed and the start cells this build draws; DIR/model.ffm is the MADQN model, byte for byte.
// `cd DIR && python3 main.py` replays the episode of `firefleet sim` with the same options.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "runtime/core/check.h"
#include "runtime/core/learning/model_file.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/simulator.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {
extern const char kRobotariumMainPy[];  // generated from tools/robotarium/main.py

namespace {

namespace fs = std::filesystem;

// The arena as {"section.key": value}: the INI text of ArenaToIni read back line by line, so
// the keys are the file's own (bools as JSON booleans, every other value a number).
nlohmann::json ArenaToJson(const core::robots::Arena& arena) {
  nlohmann::json out = nlohmann::json::object();
  std::istringstream in(core::robots::ArenaToIni(arena));
  std::string line;
  std::string section;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    FIREFLEET_THROW_UNLESS(eq != std::string::npos, "arena text: unexpected line '", line, "'");
    const std::string key = section + "." + line.substr(0, eq);
    const std::string value = line.substr(eq + 3);
    if (value == "true" || value == "false") {
      out[key] = value == "true";
    } else {
      out[key] = std::stod(value);
    }
  }
  return out;
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  FIREFLEET_THROW_UNLESS(out.good(), path.string(), ": cannot write it");
}

int RunExport(int argc, char** argv) {
  CommonOptions o;
  std::string out_dir;
  std::string arena_file;
  po::options_description desc("robotarium export options");
  AddWorldOptions(desc, o);
  desc.add_options()
      ("out", po::value(&out_dir), "the experiment's folder (created; files in it are replaced)")
      ("arena", po::value(&arena_file),
       "arena INI file (default: the Robotarium, deploy/arenas/robotarium.ini)");
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet robotarium export --out DIR [world options]\n"
                        "Writes DIR/main.py (numpy + rps only), DIR/experiment.json and, for madqn,\n"
                        "DIR/model.ffm: the episode of `firefleet sim` with these options as a\n"
                        "Robotarium experiment (docs/robots.md). Run: cd DIR && python3 main.py",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(!out_dir.empty(), "--out DIR is required");
  FinishWorldOptions(o);
  FIREFLEET_THROW_UNLESS(o.world.agents > 0, "a Robotarium experiment needs agents");
  // main.py ports the paper's world: no wind, flat ground, one ignition.
  FIREFLEET_THROW_UNLESS(o.world.forest.Isotropic() && !o.world.forest.fuel &&
                             o.world.ignitions == 1,
                         "the exported main.py plays calm, flat, one-ignition worlds: --wind-speed, "
                         "--terrain, --fuel and --ignitions are not supported by the export");
  FIREFLEET_THROW_UNLESS(o.world.agents <= 50, "the Robotarium takes at most 50 robots, got --agents ",
                         o.world.agents);
  const core::robots::Arena arena =
      arena_file.empty() ? core::robots::Arena{} : core::robots::LoadArenaFile(arena_file);
  arena.Validate(o.world.forest.height);
  // The policy is built here so that a bad model fails now, with the line `sim` gives.
  const std::unique_ptr<core::Policy> policy = core::MakePolicy(o.policy, o.model);
  const core::Simulation sim(o.world, static_cast<std::uint64_t>(o.seed));
  nlohmann::json starts = nlohmann::json::array();
  for (int k = 0; k < o.world.agents; ++k) {
    const core::Vec2i p = sim.world().pose(k);
    FIREFLEET_THROW_UNLESS(arena.CellInside(o.world.forest.height, p), "agent ", k,
                           " starts in cell (", p.x, ", ", p.y,
                           "), outside the arena (use --starts uniform)");
    starts.push_back({p.x, p.y});
  }

  const fs::path dir(out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  FIREFLEET_THROW_UNLESS(!ec && fs::is_directory(dir), out_dir, ": cannot create the folder (",
                         ec.message(), ")");
  nlohmann::json model = nullptr;
  if (o.policy == "madqn") {
    const std::string source = o.model.empty() ? learning::DefaultModelPath() : o.model;
    fs::copy_file(source, dir / "model.ffm", fs::copy_options::overwrite_existing, ec);
    FIREFLEET_THROW_UNLESS(!ec, source, ": cannot copy the model (", ec.message(), ")");
    model = "model.ffm";
  } else {
    fs::remove(dir / "model.ffm", ec);
  }
  const nlohmann::json experiment = {{"format", 1},
                                     {"world", WorldToJson(o)},
                                     {"arena", ArenaToJson(arena)},
                                     {"policy", o.policy},
                                     {"model", model},
                                     {"seed", o.seed},
                                     {"starts", starts}};
  WriteFile(dir / "experiment.json", experiment.dump(2) + "\n");
  WriteFile(dir / "main.py", kRobotariumMainPy);
  std::printf("wrote %s: main.py, experiment.json%s\nrun: cd %s && PYTHONPATH=<rps> python3 main.py\n",
              out_dir.c_str(), o.policy == "madqn" ? ", model.ffm" : "", out_dir.c_str());
  return 0;
}

}  // namespace

int RunRobotarium(int argc, char** argv) {
  const std::string sub = argc >= 2 ? argv[1] : "";
  if (sub == "export") {
    std::string name = std::string(argv[0]) + " export";
    argv[1] = name.data();
    return RunExport(argc - 1, argv + 1);
  }
  if (sub == "--help" || sub == "-h") {
    std::printf(
        "usage: firefleet robotarium export --out DIR [world options]\n"
        "  export  write the episode as a self-contained Robotarium experiment (main.py)\n"
        "The driver over this build's core: python3 -m firefleet.robotarium (docs/robots.md)\n");
    return 0;
  }
  throw Error(sub.empty() ? "firefleet robotarium: a sub-command is required (export)"
                          : "firefleet robotarium: unknown sub-command '" + sub +
                                "' (expected export)");
}

}  // namespace firefleet::tools
