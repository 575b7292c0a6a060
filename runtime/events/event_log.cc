#include "runtime/events/event_log.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include "runtime/core/check.h"

namespace firefleet::events {

EventLog::EventLog(const std::string& path, std::string node) : node_(std::move(node)) {
  if (path.empty()) return;
  file_.reset(std::fopen(path.c_str(), "a"));
  FIREFLEET_THROW_UNLESS(file_ != nullptr, "cannot open the event file '", path, "'");
}

void EventLog::Emit(std::string_view event, const nlohmann::json& fields) {
  if (!file_) return;
  nlohmann::json j = nlohmann::json::object();
  j["event"] = event;
  j["node"] = node_;
  j["wall_s"] =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  if (fields.is_object()) {
    for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
  }
  const std::string line = j.dump() + "\n";
  std::fwrite(line.data(), 1, line.size(), file_.get());
  std::fflush(file_.get());
}

std::vector<nlohmann::json> ReadEvents(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline: a line cut off by a kill
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("event")) out.push_back(std::move(j));
  }
  return out;
}

int CountEvents(const std::vector<nlohmann::json>& events, std::string_view event,
                std::string_view node) {
  int n = 0;
  for (const nlohmann::json& j : events) {
    if (j.value("event", "") != event) continue;
    if (!node.empty() && j.value("node", "") != node) continue;
    ++n;
  }
  return n;
}

nlohmann::json EventCounts(const std::vector<nlohmann::json>& events) {
  std::map<std::string, int> counts;
  for (const nlohmann::json& j : events) ++counts[j.value("event", "")];
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [event, n] : counts) out[event] = n;
  return out;
}

std::vector<nlohmann::json> ReadEventsInDir(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".events.jsonl";
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<nlohmann::json> out;
  for (const std::string& f : files) {
    std::vector<nlohmann::json> ev = ReadEvents(f);
    out.insert(out.end(), ev.begin(), ev.end());
  }
  return out;
}

void EmitDeviation(EventLog& log, std::string_view kind, std::uint32_t episode, int count,
                   nlohmann::json fields) {
  if (count <= 0) return;
  fields["kind"] = kind;
  fields["episode"] = episode;
  fields["count"] = count;
  log.Emit("deviation", fields);
}

std::map<std::uint32_t, nlohmann::json> DeviationsByEpisode(
    const std::vector<nlohmann::json>& events) {
  std::map<std::uint32_t, nlohmann::json> out;
  for (const nlohmann::json& j : events) {
    if (j.value("event", "") != "deviation") continue;
    const auto episode = j.value("episode", std::uint32_t{0});
    const std::string kind = j.value("kind", "?");
    nlohmann::json& counts = out[episode];
    if (!counts.is_object()) counts = nlohmann::json::object();
    counts[kind] = counts.value(kind, 0) + j.value("count", 1);
  }
  return out;
}

void AddDeviations(const nlohmann::json& from, nlohmann::json* into) {
  if (!into->is_object()) *into = nlohmann::json::object();
  for (const auto& [kind, n] : from.items()) (*into)[kind] = into->value(kind, 0) + n.get<int>();
}

}  // namespace firefleet::events
