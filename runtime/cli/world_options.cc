#include "runtime/cli/world_options.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <fstream>
#include <sstream>
#include <iostream>
#include <tuple>

#include "runtime/core/check.h"

namespace firefleet::cli {

void AddWorldOptions(po::options_description& desc, CommonOptions& o) {
  AddWorldOptions(desc, o, kServer);
}

std::vector<std::string> ToArgs(const CommonOptions& o) { return ToArgs(o, kServer); }

const char* VersionText() { return "firefleet " FIREFLEET_VERSION; }

std::string VersionText(const std::string& program) {
  const std::string name = program.substr(program.find_last_of('/') + 1);
  if (name.empty() || name == "firefleet" || name.rfind("firefleet ", 0) == 0) return VersionText();
  return name + " (firefleet) " FIREFLEET_VERSION;
}

namespace {
// One option value as INI text; false when the type is not one the commands use.
bool ValueText(const boost::any& v, std::vector<std::string>* out) {
  if (const auto* x = boost::any_cast<int>(&v)) {
    out->push_back(std::to_string(*x));
  } else if (const auto* x = boost::any_cast<long long>(&v)) {
    out->push_back(std::to_string(*x));
  } else if (const auto* x = boost::any_cast<long>(&v)) {
    out->push_back(std::to_string(*x));
  } else if (const auto* x = boost::any_cast<unsigned long>(&v)) {
    out->push_back(std::to_string(*x));
  } else if (const auto* x = boost::any_cast<unsigned>(&v)) {
    out->push_back(std::to_string(*x));
  } else if (const auto* x = boost::any_cast<double>(&v)) {
    out->push_back(ExactText(*x));
  } else if (const auto* x = boost::any_cast<bool>(&v)) {
    out->push_back(*x ? "true" : "false");
  } else if (const auto* x = boost::any_cast<std::string>(&v)) {
    out->push_back(*x);
  } else if (const auto* x = boost::any_cast<std::vector<std::string>>(&v)) {
    out->insert(out->end(), x->begin(), x->end());
  } else if (const auto* x = boost::any_cast<std::vector<int>>(&v)) {
    for (int i : *x) out->push_back(std::to_string(i));
  } else {
    return false;
  }
  return true;
}
}  // namespace

std::string DumpConfig(const po::options_description& desc, const po::variables_map& vm) {
  std::ostringstream out;
  out << "# " << VersionText() << ": effective configuration (read back with --config FILE)\n";
  for (const auto& option : desc.options()) {
    const std::string& name = option->long_name();
    if (name.empty() || name == "help" || name == "version" || name == "config" ||
        name == "dump-config") {
      continue;
    }
    const auto it = vm.find(name);
    if (it == vm.end() || it->second.empty()) continue;
    std::vector<std::string> values;
    if (!ValueText(it->second.value(), &values)) {
      out << "# " << name << ": value of a type --dump-config cannot print\n";
      continue;
    }
    for (const std::string& v : values) out << name << " = " << v << "\n";
  }
  return out.str();
}

std::string ConfigTextOfJson(const nlohmann::json& document) {
  const nlohmann::json& j =
      document.is_object() && document.contains("config") ? document["config"] : document;
  FIREFLEET_THROW_UNLESS(j.is_object(), "a JSON configuration must be an object (or a JSON result "
                         "with a 'config' object), got ", j.type_name());
  std::ostringstream out;
  auto scalar = [](const std::string& key, const nlohmann::json& v) -> std::string {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer()) return std::to_string(v.get<long long>());
    if (v.is_number_float()) return ExactText(v.get<double>());
    FIREFLEET_THROW("config key '", key, "': expected a string, number or boolean, got ",
                    v.type_name());
  };
  for (const auto& [key, value] : j.items()) {
    std::string name = key;
    std::replace(name.begin(), name.end(), '_', '-');
    if (name == "station" && value.is_array()) {
      FIREFLEET_THROW_UNLESS(value.size() == 2, "config key 'station': expected [x, y]");
      out << "station-x = " << scalar("station", value[0]) << "\n";
      out << "station-y = " << scalar("station", value[1]) << "\n";
    } else if (value.is_array()) {
      for (const nlohmann::json& v : value) out << name << " = " << scalar(key, v) << "\n";
    } else {
      out << name << " = " << scalar(key, value) << "\n";
    }
  }
  return out.str();
}

bool ParseCommandLine(int argc, char** argv, const po::options_description& desc,
                      const std::string& usage, po::variables_map& vm) {
  po::options_description all(desc);
  std::string config;
  all.add_options()("help,h", "show this help")("version", "print the version")(
      "config", po::value(&config), "read options from an INI FILE (keys = long option names; "
      "the command line wins)")("dump-config",
                                "print the effective configuration in --config format and stop");
  po::store(po::command_line_parser(argc, argv).options(all).run(), vm);
  if (vm.count("help")) {
    std::cout << usage << "\n\n" << all << "\n";
    return false;
  }
  if (vm.count("version")) {
    std::cout << VersionText(argc > 0 ? argv[0] : "") << "\n";
    return false;
  }
  if (vm.count("config")) {
    const std::string file = vm["config"].as<std::string>();
    std::ifstream in(file);
    FIREFLEET_THROW_UNLESS(in.good(), "--config: cannot read '", file, "'");
    std::stringstream text;
    text << in.rdbuf();
    std::string ini = text.str();
    const std::size_t first = ini.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && ini[first] == '{') {
      try {
        ini = ConfigTextOfJson(nlohmann::json::parse(ini));
      } catch (const nlohmann::json::exception& e) {
        FIREFLEET_THROW("--config ", file, ": not valid JSON: ", e.what());
      } catch (const Error& e) {
        FIREFLEET_THROW("--config ", file, ": ", e.what());
      }
    }
    std::istringstream ini_in(ini);
    try {
      po::store(po::parse_config_file(ini_in, desc, false), vm);
    } catch (const po::error& e) {
      FIREFLEET_THROW("--config ", file, ": ", e.what());
    }
  }
  // Before notify: a configuration is printed even when it still lacks a required option
  // (train's --out, uav_agent's --id), so that it can be completed and read back.
  if (vm.count("dump-config")) {
    std::cout << DumpConfig(desc, vm) << std::flush;
    return false;
  }
  po::notify(vm);
  return true;
}

void ParseArgs(const std::vector<std::string>& args, const po::options_description& desc) {
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(desc).run(), vm);
  po::notify(vm);
}

namespace {

// The files of the world options, read into the forest (paths made absolute, so that a child
// process or a --config RESULT.json elsewhere reads the same file).
void LoadWorldFiles(CommonOptions& o) {
  core::ForestParams& f = o.world.forest;
  FIREFLEET_THROW_UNLESS(o.terrain_cell_m >= 0.0 && o.terrain_level_m >= 0.0,
                         "--terrain-cell and --terrain-level must be >= 0 (0 = the file's)");
  f.terrain = nullptr;
  if (!o.terrain.empty()) {
    o.terrain = std::filesystem::absolute(o.terrain).lexically_normal().string();
    core::TerrainScale scale;
    if (o.terrain_cell_m > 0.0) scale.metres_per_cell = o.terrain_cell_m;
    if (o.terrain_level_m > 0.0) scale.metres_per_level = o.terrain_level_m;
    f.terrain = std::make_shared<const core::Terrain>(core::LoadTerrain(o.terrain, scale));
  }
  f.fuel = nullptr;
  if (!o.fuel.empty()) {
    o.fuel = std::filesystem::absolute(o.fuel).lexically_normal().string();
    f.fuel = std::make_shared<const core::FuelMap>(core::LoadFuelMap(o.fuel));
  }
}

}  // namespace

void FinishWorldOptions(CommonOptions& o) {
  core::WorldConfig& w = o.world;
  CheckChoices(o);
  FIREFLEET_THROW_UNLESS(w.forest.height > 0, "--forest must be positive, got ", w.forest.height);
  w.forest.width = w.forest.height;
  FIREFLEET_THROW_UNLESS(o.seed >= 0, "--seed must be >= 0, got ", o.seed);
  w.refill = core::ParseRefillMode(o.refill);
  w.bounds = core::ParseBounds(o.bounds);
  w.station = {o.station_x, o.station_y};
  LoadWorldFiles(o);
  if (o.policy == "none") w.agents = 0;
  if (o.starts == "reference" || o.starts == "uniform") {
    w.start_mode = core::ParseStartMode(o.starts);
  } else {
    std::ifstream in(o.starts);
    FIREFLEET_THROW_UNLESS(in.good(), "--starts: cannot read '", o.starts,
                           "' (expected reference, uniform or a file of 'x y' lines)");
    w.starts.clear();
    int x = 0;
    int y = 0;
    while (in >> x >> y) w.starts.push_back({x, y});
    FIREFLEET_THROW_UNLESS(in.eof(), "--starts ", o.starts, ": line ", w.starts.size() + 1,
                           " is not 'x y'");
    if (w.agents == 0) w.starts.clear();
  }
  w.Validate();
}

namespace {
int json_stdout_fd = -1;  // ReserveStdoutForJson: the real stdout
}  // namespace

void ReserveStdoutForJson() {
  if (json_stdout_fd >= 0) return;
  std::fflush(stdout);
  json_stdout_fd = fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 3);
  if (json_stdout_fd >= 0) dup2(STDERR_FILENO, STDOUT_FILENO);
}

void WriteJson(const nlohmann::json& j, const std::string& path) {
  if (path.empty()) return;
  if (path == "-") {
    const std::string text = j.dump(2) + "\n";
    if (json_stdout_fd < 0) {
      std::cout << text << std::flush;
      return;
    }
    std::cout.flush();
    std::fflush(stdout);
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = write(json_stdout_fd, text.data() + done, text.size() - done);
      FIREFLEET_THROW_UNLESS(n > 0, "failed writing JSON to stdout");
      done += static_cast<std::size_t>(n);
    }
    return;
  }
  std::ofstream out(path);
  FIREFLEET_THROW_UNLESS(out.good(), "cannot write JSON file '", path, "'");
  out << j.dump(2) << "\n";
  FIREFLEET_THROW_UNLESS(out.good(), "failed writing JSON file '", path, "'");
}

nlohmann::json ToJson(const core::EpisodeResult& r) {
  return {{"seed", r.seed},
          {"f", r.f},
          {"healthy", r.healthy},
          {"on_fire", r.on_fire},
          {"burnt", r.burnt},
          {"t_final", r.t_final},
          {"tau_final", r.tau_final},
          {"drops", r.drops},
          {"truncated", r.truncated},
          {"forest_digest", r.forest_digest},
          {"burnt_centroid", r.burnt_centroid ? nlohmann::json{r.burnt_centroid->x,
                                                               r.burnt_centroid->y}
                                              : nlohmann::json(nullptr)}};
}

void AddValidityJson(const core::robots::Validity& v, nlohmann::json& j) {
  j["min_separation_m"] =
      std::isfinite(v.min_separation_m) ? nlohmann::json(v.min_separation_m) : nlohmann::json();
  j["collisions"] = v.collisions;
  j["boundary_violations"] = v.boundary_violations;
  j["actuator_violations"] = v.actuator_violations;
  j["body_outside_violations"] = v.body_outside_violations;
}

nlohmann::json WorldToJson(const CommonOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  for (const WorldOption& row : WorldOptionTable()) {
    if ((row.needed_by & kResult) == 0) continue;
    if (row.optional && OptionText(row, o).empty()) continue;
    if (row.pair_index < 0) {
      j[row.key] = OptionJson(row, o);
    } else {
      if (!j.contains(row.key)) j[row.key] = {nullptr, nullptr};
      j[row.key][row.pair_index] = OptionJson(row, o);
    }
  }
  return j;
}

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void AddQuietOption(po::options_description& desc, bool& quiet) {
  desc.add_options()("quiet", po::bool_switch(&quiet), "no progress lines on stderr");
}

Progress::Progress(std::string label, int total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      tty_(isatty(STDERR_FILENO)),
      quiet_(quiet),
      start_s_(NowSeconds()) {}

void Progress::Update(int done, const std::string& detail) {
  if (quiet_) return;
  const double elapsed = NowSeconds() - start_s_;
  const int decile = total_ > 0 ? done * 10 / total_ : 10;
  if (!tty_ && decile == last_decile_) return;
  last_decile_ = decile;
  const double eta = done > 0 ? elapsed * (total_ - done) / done : 0.0;
  std::fprintf(stderr, "%s[%s] %d/%d (%3.0f%%)  %.1f s elapsed, ~%.0f s left %s%s",
               tty_ ? "\r" : "", label_.c_str(), done, total_,
               total_ > 0 ? 100.0 * done / total_ : 100.0, elapsed, eta, detail.c_str(),
               tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::Finish(const std::string& detail) {
  if (quiet_) return;
  std::fprintf(stderr, "%s[%s] done in %.2f s %s\n", tty_ ? "\r\033[K" : "", label_.c_str(),
               NowSeconds() - start_s_, detail.c_str());
}

}  // namespace firefleet::cli
