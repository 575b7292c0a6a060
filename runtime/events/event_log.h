// Structured events of a node, one JSON object per line (JSON Lines), for the tools and tests
// that count what happened in a run -- an agent given up and taken back, a refill, a world
// restart -- instead of matching free log text. DDS-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace firefleet::events {

class EventLog {
 public:
  EventLog() = default;  // disabled: Emit does nothing
  // Appends to `path` (a respawned node adds to what the dead one wrote); `node` names the
  // writer in every record. Empty path = disabled. Throws firefleet::Error when it cannot open.
  EventLog(const std::string& path, std::string node);

  bool enabled() const { return file_ != nullptr; }
  // Writes {"event": event, "node": node, "wall_s": <unix seconds>, ...fields} and flushes, so
  // that a node killed right after still leaves the line.
  void Emit(std::string_view event, const nlohmann::json& fields = nlohmann::json::object());

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  std::string node_;
};

// Every complete record in `path` (a missing file = none; a torn last line, from a node killed
// while writing, and lines that are not JSON objects are skipped).
std::vector<nlohmann::json> ReadEvents(const std::string& path);

// How many records of `events` have "event" == `event` (and, when `node` is not empty, "node"
// == `node`).
int CountEvents(const std::vector<nlohmann::json>& events, std::string_view event,
                std::string_view node = {});

// {"given_up": 2, "taken_back": 2, ...}: how many records of each event `events` holds.
nlohmann::json EventCounts(const std::vector<nlohmann::json>& events);

// Every complete record of the files `dir`/*.events.jsonl (file name order).
std::vector<nlohmann::json> ReadEventsInDir(const std::string& dir);

// Deviations: a fallback that can change a lock-step episode (so that it need not equal `sim`).
// Each is one "deviation" record {"kind": K, "episode": E, "count": N, ...}; a run is exact
// when it has none. The kinds:
inline constexpr std::string_view kRefillGivenUp = "refill_given_up";   // station gone: hovered
inline constexpr std::string_view kCommandTimeout = "command_timeout";  // a step without a command
inline constexpr std::string_view kAgentGivenUp = "agent_given_up";     // no longer waited for
inline constexpr std::string_view kMissingFrame = "missing_frame";      // acted without its frame
inline constexpr std::string_view kLatePose = "late_pose";              // a pose not there in time
inline constexpr std::string_view kStepWithoutPeer = "step_without_peer";  // a peer's old position
// An agent process whose first step of an episode is not the episode's first (a respawned or a
// late one): it acts with a fresh memory and tank, not those the episode gave it.
inline constexpr std::string_view kStateLost = "state_lost";

// Records `count` deviations of `kind` in `episode` (with `fields` added) in `log`.
void EmitDeviation(EventLog& log, std::string_view kind, std::uint32_t episode, int count = 1,
                   nlohmann::json fields = nlohmann::json::object());

// {episode: {kind: count}} over the deviation records of `events`.
std::map<std::uint32_t, nlohmann::json> DeviationsByEpisode(
    const std::vector<nlohmann::json>& events);

// The sum of several {kind: count} objects.
void AddDeviations(const nlohmann::json& from, nlohmann::json* into);

}  // namespace firefleet::events
