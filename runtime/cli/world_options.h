// The world options shared by every firefleet command and node (the outside contract), parsed with
// Boost.Program_options into a core::WorldConfig and written back as argv (ToArgs), plus small
// helpers for JSON output and progress lines. Part of firefleet_cli: the nodes and the tools
// define and build their command lines here (runtime/cli/node_command_lines.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "runtime/core/evaluator.h"
#include "runtime/core/robots/fleet.h"
#include "runtime/core/simulator.h"
#include "runtime/cli/world_option_table.h"
#include "runtime/core/world.h"

namespace firefleet::cli {

namespace po = boost::program_options;

// Adds every world option of fire_server and the in-process commands (the table's kServer
// rows: --forest --fires --agents --policy --model --capacity --refill --p-spread --beta
// --delta-beta --u-limit --station-x --station-y --t-limit --starts --bounds --seed --json),
// bound to `out`.
void AddWorldOptions(po::options_description& desc, CommonOptions& out);

// The options of AddWorldOptions as argv words (every option written out, doubles exactly;
// --model and --json only when set), so that parsing them gives back `o` (operator==).
std::vector<std::string> ToArgs(const CommonOptions& o);

// Parses argv into `vm` (unknown options are errors). Every command and node also gets:
//   --help          prints `usage` and the option descriptions;
//   --version       prints "firefleet VERSION" (a node: "NODE (firefleet) VERSION");
//   --config FILE   reads options from an INI file whose keys are the long option names
//                   (`forest = 10`, `[section]`-free; repeatable keys for repeatable options);
//                   the command line wins over the file;
//                   A file whose first character is '{' is JSON instead: a JSON result's
//                   `config` block (or the whole result, or an object of the same keys), keys
//                   with '_' for '-', `station: [x, y]` for --station-x/-y (ConfigTextOfJson);
//   --dump-config   prints the effective configuration in that format and stops.
// Returns false (the caller exits 0) when --help, --version or --dump-config was handled.
bool ParseCommandLine(int argc, char** argv, const po::options_description& desc,
                      const std::string& usage, po::variables_map& vm);

// The effective configuration of `vm` for the options of `desc` as INI text (`key = value` per
// line, doubles exactly, switches as true/false) that --config reads back.
std::string DumpConfig(const po::options_description& desc, const po::variables_map& vm);

// The INI text of a JSON configuration: `document["config"]` when it has one, else `document`;
// keys with '_' become '-', arrays repeat the key, `station: [x, y]` gives station-x and
// station-y, doubles are written exactly. Throws firefleet::Error for a value that is no scalar.
std::string ConfigTextOfJson(const nlohmann::json& document);

// "firefleet 0.1.0".
const char* VersionText();
// What `program --version` prints: VersionText() for firefleet and its commands ("firefleet
// sim"), "uav_agent (firefleet) 0.1.0" for a node (argv[0] with its directory dropped), the
// GNU form from which help2man takes the man page's name and version.
std::string VersionText(const std::string& program);

// Parses `args` (argv without argv[0]) against `desc` and stores them into the variables
// `desc` binds. Throws po::error for an unknown option or a bad value.
void ParseArgs(const std::vector<std::string>& args, const po::options_description& desc);

// Completes and validates `out` after parsing (refill mode, station, policy "none" means no
// agents). Throws firefleet::Error naming the bad value.
void FinishWorldOptions(CommonOptions& out);

// Keeps stdout for the JSON document alone (`--json -`): moves the process's stdout to a
// private descriptor and points descriptor 1 at stderr, so every text line goes to stderr.
void ReserveStdoutForJson();

// Writes `j` (pretty-printed) to `path`; "-" writes to stdout; empty does nothing.
void WriteJson(const nlohmann::json& j, const std::string& path);

nlohmann::json ToJson(const core::EpisodeResult& r);
// The robots' validity counters of a tracked episode (min_separation_m null when no pair was
// measured, collisions, boundary, actuator and body-outside violations), added to `j`: the same
// fields in `sim --arena` and fire_server --poses tracked.
void AddValidityJson(const core::robots::Validity& v, nlohmann::json& j);
// The world options as the `config` block of a JSON result (the table's kResult rows, the
// station as [x, y]); `--config RESULT.json` reads it back (`model` only when --model was given).
nlohmann::json WorldToJson(const CommonOptions& o);

// --quiet of the commands that show a Progress line, bound to `quiet`.
void AddQuietOption(po::options_description& desc, bool& quiet);

// A progress line on stderr for long work: rewritten in place on a terminal, one line per
// ~10% otherwise.
class Progress {
 public:
  // quiet: Update and Finish print nothing (--quiet, AddQuietOption).
  Progress(std::string label, int total, bool quiet = false);
  void Update(int done, const std::string& detail = "");
  void Finish(const std::string& detail = "");

 private:
  std::string label_;
  int total_;
  bool tty_;
  bool quiet_;
  int last_decile_ = -1;
  double start_s_;
};

// Seconds on a monotonic clock.
double NowSeconds();

}  // namespace firefleet::cli
