// Conversions between the IDL messages and core types, with the validation every received
// sample goes through before it is used: a sample from the wire is never trusted.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "runtime/core/brain.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/forest.h"
#include "runtime/core/nearest_agents.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/vehicle.h"
#include "runtime/dds/topics.h"

namespace firefleet::dds {

// Largest |x| or |y| accepted in a message (agents may leave the forest, but not this far).
inline constexpr int kMaxCoordinate = 1 << 20;
// Largest agent id accepted anywhere (WorldConfig allows at most 10000 agents).
inline constexpr int kMaxAgents = 10000;
// Largest forest side carried in a ForestFrame (IDL bound kMaxForestCells = 256 x 256).
inline constexpr int kMaxForestSide = 256;

// Why a received sample was rejected.
enum class Reject {
  kNone = 0,
  kWrongEpisode,   // not the current episode
  kUnknownAgent,   // agent id outside [0, agents) or the receiver's own id
  kStaleTau,       // older than the current step
  kFutureTau,      // newer than the current step
  kBadMove,        // dx or dy outside {-1, 0, 1}
  kBadSize,        // image / lattice size does not match
  kBadValue,       // a field out of range (cell code, coordinate, flag not allowed)
  kNotOwner,       // sent by a participant other than the one that owns this agent id
  kDuplicate,      // a second command for the same step
  kNotAuthorized,  // DDS Security on: the writer's partition is not agent_<id> (MaySpeakFor)
  kOutsideArena,   // a robot pose whose centre lies outside the arena bounds
  kCount,
};
const char* RejectName(Reject r);

// Counts rejected samples by reason and logs the first few of each reason on stderr.
class RejectLog {
 public:
  // `who` prefixes log lines, e.g. "fire_server".
  explicit RejectLog(std::string who) : who_(std::move(who)) {}
  // Records one rejection of a sample on `topic`; `detail` is logged for the first 5 per reason
  // and topic (so a flood on one topic does not hide the first rejections on another).
  void Count(Reject r, const char* topic, const std::string& detail);
  std::uint32_t total() const { return total_; }
  std::uint32_t count(Reject r) const { return counts_[static_cast<int>(r)]; }
  // "wrong_episode=3 bad_move=2" (only non-zero reasons); "none" when nothing was rejected.
  std::string Summary() const;

 private:
  std::string who_;
  std::array<std::uint32_t, static_cast<int>(Reject::kCount)> counts_{};
  std::map<std::pair<int, std::string>, std::uint32_t> logged_;  // (reason, topic) -> count
  std::uint32_t total_ = 0;
};

// ---- camera ------------------------------------------------------------------------------------
msg::CameraImage ToCameraImage(int agent_id, std::uint32_t episode, std::int64_t tau,
                               core::Vec2i p, const core::Image& image);
// Checks `m` for agent `agent_id` with an expected h x w camera; fills image and p when valid.
Reject FromCameraImage(const msg::CameraImage& m, int agent_id, int h, int w, core::Image* image,
                       core::Vec2i* p);

// ---- command -----------------------------------------------------------------------------------
msg::AgentCommand ToCommand(int agent_id, std::uint32_t episode, std::int64_t tau,
                            const core::Decision& d);
// Checks a command against the server's current (episode, tau) and world: id in [0, agents),
// move in range, `to_station` only with a limited tank.
Reject CheckCommand(const msg::AgentCommand& m, std::uint32_t episode, std::int64_t tau,
                    int agents, bool limited_capacity);
// The decision of a command that passed CheckCommand().
core::Decision ToDecision(const msg::AgentCommand& m);

// ---- beacon ------------------------------------------------------------------------------------
msg::Beacon ToBeacon(int agent_id, std::uint32_t episode, std::int64_t tau, core::Vec2i p);
// Checks a beacon heard by agent `self` (its own beacons are rejected as kUnknownAgent).
Reject CheckBeacon(const msg::Beacon& m, std::uint32_t episode, int agents, int self);

// How beacons travel. kDirect: every agent publishes its beacon to every other agent (C x C
// deliveries per step, the paper's broadcast taken literally). kRelay: agents publish their beacon
// to fire_server, which simulates the radio channel and broadcasts one RadioFrame per step.
// kFused: fire_server simulates the channel from the positions it already knows (the agents whose
// radio is alive: those it waits for) and sends each agent its camera image and the step's frame
// in one StepInput; agents send no beacon. One message in and one out per agent and step.
enum class Radio { kDirect, kRelay, kFused };
const char* RadioName(Radio r);
// "direct" | "relay" | "fused"; throws firefleet::Error otherwise.
Radio ParseRadio(const std::string& name);

// Largest fleet the relay carries (IDL bound kMaxRadioBeacons).
inline constexpr int kMaxRadioBeacons = 1024;
// Checks a frame's envelope for a fleet of `agents`: tau >= 0, at most `agents` entries.
// The entries are checked one by one with CheckBeacon() (see BeaconOf()).
Reject CheckRadioFrame(const msg::RadioFrame& m, int agents);
// Entry `i` of a frame as a Beacon of the frame's episode and step.
msg::Beacon BeaconOf(const msg::RadioFrame& m, std::size_t i);

// ---- fused step input (--radio fused) ----------------------------------------------------------
// An agent's input of a step: its camera sample (ToCameraImage) and the step's frame.
msg::StepInput ToStepInput(const msg::CameraImage& image,
                           const std::vector<msg::BeaconPosition>& frame);
// Replaces the image half of `m` (the frame stays): one frame, many agents' inputs.
void SetStepImage(const msg::CameraImage& image, msg::StepInput* m);
// The two halves of a step input (its beacons are moved out), each to be checked like the
// sample it stands for (FromCameraImage, CheckRadioFrame).
void SplitStepInput(msg::StepInput&& m, msg::CameraImage* image, msg::RadioFrame* frame);

// ---- forest ------------------------------------------------------------------------------------
msg::ForestFrame ToForestFrame(std::uint32_t episode, std::int64_t tau, const core::Forest& f);
// Checks a frame: sizes bounded and consistent, codes 0..2.
Reject CheckForestFrame(const msg::ForestFrame& m);

// ---- station -----------------------------------------------------------------------------------
Reject CheckRefillRequest(const msg::RefillRequest& m);
// Checks a grant addressed to agent `agent_id` in `episode`.
Reject CheckRefillGrant(const msg::RefillGrant& m, int agent_id, std::uint32_t episode);

// ---- world -------------------------------------------------------------------------------------
Reject CheckFireAlert(const msg::FireAlert& m);

// ---- robot pose --------------------------------------------------------------------------------
// Checks a pose for a fleet of `agents`: id in range, every number finite (NaN and infinity are
// kBadValue), |v| and |omega| and the odometry bounded, the goal cell a plausible coordinate, and
// the centre inside the arena's bounds (kOutsideArena). Episode and ownership are the caller's.
Reject CheckPose(const msg::RobotPose& m, int agents, const core::robots::Arena& arena);
// CheckPose plus the sender: under DDS Security only agent K's partition speaks for robot K
// (MaySpeakFor; kNotAuthorized otherwise).
Reject CheckPose(const msg::RobotPose& m, const SampleMeta& meta, int agents,
                 const core::robots::Arena& arena);
// What a robot hears of another from a checked pose.
core::robots::PeerPose ToPeerPose(const msg::RobotPose& m);

// Same position check everyone uses: |x|, |y| <= kMaxCoordinate.
inline bool PositionOk(std::int64_t x, std::int64_t y) {
  return x >= -kMaxCoordinate && x <= kMaxCoordinate && y >= -kMaxCoordinate &&
         y <= kMaxCoordinate;
}

}  // namespace firefleet::dds
