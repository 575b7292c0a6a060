#include "uav_agent/uav_agent.h"
#include "runtime/cli/log.h"
#include "runtime/cli/world_option_table.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/simulator.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/source_binding.h"
#include "runtime/dds/stall_watch.h"
#include "runtime/dds/topics.h"
#include "runtime/events/event_log.h"
#include "uav_agent/peer_table.h"
#include "uav_agent/refill_client.h"
#include "uav_agent/rewind_buffer.h"
#include "uav_agent/status_throttle.h"
#include "uav_agent/vehicle_runner.h"

namespace firefleet::uav_agent {

namespace {

using dds::Clock;
using std::chrono::milliseconds;

// Whether the agent asks base_station for refills: a limited tank refilled by the station (an
// unlimited tank never asks; legacy and never refill without it).
bool UsesStation(const UavAgentOptions& o) {
  return o.world.capacity > 0 && o.world.refill == core::RefillMode::kStation;
}

// The agent's state at the start of one step, to go back to when the world replays that step.
struct StepSnapshot {
  core::AgentBrain brain{0, 0, core::RefillMode::kStation};
  RefillClient::State refill;
};

}  // namespace

struct UavAgent::Impl {
  UavAgentOptions options;
  dds::Participant participant;
  // The step's image: a camera reader (relay, direct), or a step input that also carries the
  // step's radio frame (fused).
  std::unique_ptr<dds::Reader<msg::CameraImage>> camera_reader;
  std::unique_ptr<dds::Reader<msg::StepInput>> step_reader;
  dds::Reader<msg::FireAlert> alert_reader;
  std::unique_ptr<dds::Reader<msg::Beacon>> beacon_reader;     // --radio direct
  std::unique_ptr<dds::Reader<msg::RadioFrame>> frame_reader;  // --radio relay
  dds::ReaderBase* radio_in = nullptr;  // whichever of the two exists (none: fused)
  // Relay: the newest frame heard. A frame is final for its step (the server already waited
  // for the step's beacons), so the agent stops waiting once it has the frame of its step.
  struct FrameSeen {
    bool heard = false;
    std::uint32_t episode = 0;
    std::int64_t tau = -1;
  } frame_seen;
  // The refill service's endpoints, only when the agent uses the station (UsesStation; every
  // endpoint is discovery traffic to all the fleet's participants).
  std::unique_ptr<dds::Reader<msg::RefillGrant>> grant_reader;
  dds::Reader<msg::EpisodeResult> result_reader;
  // fire_server's keep-alive (not fused: there the step inputs and the re-sent fire alert are).
  std::unique_ptr<dds::Reader<msg::WorldTick>> tick_reader;
  std::unique_ptr<dds::Reader<msg::StationInfo>> station_reader;  // base_station's keep-alive
  // Who may speak for what (dds::Binding).
  struct Owners {
    // fire_server's topics (camera, radio frame, fire alert, tick, result) are accepted only
    // from the participant they were first heard from, base_station's grants likewise; a new
    // participant only after the old one was silent (a restart).
    dds::SourceBinding server{dds::kServerSilence};
    dds::SourceBinding station{dds::kStationSilence};
    // The other agents' own topics (beacons with --radio direct, robot poses): agent K's
    // samples only from the participant first heard for K (re-bound after the peer timeout),
    // and nothing more from a participant caught speaking for two ids.
    dds::ClaimTable claims;
    std::map<std::uint32_t, dds::SourceBinding> beacons;
    // The participant each peer id's poses come from: the first one heard where that peer's
    // beacon says it is, re-bound only after it has been silent for the peer timeout.
    std::vector<dds::SourceBinding> poses;
  } owners;
  // The newest image refused because it came from a participant other than the bound server:
  // a restarted fire_server's first image, used once the old server has been silent long enough.
  struct Candidate {
    std::optional<msg::CameraImage> image;
    std::optional<msg::RadioFrame> frame;  // fused: the frame that came with it
    dds::SampleMeta meta;
  } candidate;
  std::unique_ptr<dds::Writer<msg::Beacon>> beacon_writer;  // not fused
  dds::Writer<msg::AgentCommand> command_writer;
  dds::Writer<msg::AgentStatus> status_writer;
  std::unique_ptr<dds::Writer<msg::RefillRequest>> request_writer;
  dds::RejectLog rejects;
  // Vehicle layer (--vehicle unicycle): poses out every control step, the peers' poses in.
  struct Robot {
    std::unique_ptr<VehicleRunner> runner;
    std::unique_ptr<dds::Writer<msg::RobotPose>> pose_writer;
    std::unique_ptr<dds::Reader<msg::RobotPose>> pose_reader;
    std::uint32_t episode = 0;        // the episode the vehicle was placed for
    std::int64_t late_reported = 0;   // the vehicle's late control steps already counted
  } robot;
  std::unique_ptr<core::Policy> policy;
  core::MoveChooser chooser;
  std::vector<core::Move> moves;

  std::optional<core::AgentBrain> brain;
  bool in_episode = false;
  std::uint32_t episode = 0;
  std::int64_t last_tau = -1;
  std::vector<std::pair<std::uint32_t, core::Vec2d>> alerts;  // (episode, q_fire)
  std::optional<msg::CameraImage> pending;                     // newest unprocessed image
  std::array<std::uint8_t, 16> camera_writer{};                // who sent the last image
  std::array<std::uint8_t, 16> pending_writer{};
  RewindBuffer<StepSnapshot> snapshots;                        // the recent steps' start states
  std::int64_t rewinds = 0;
  Clock::time_point last_camera{};
  PeerTable peers;
  // This agent's beacon of its current step, re-sent while it waits.
  struct OwnBeacon {
    msg::Beacon sample;
    bool have = false;
    Clock::time_point last_send{};
  } own_beacon;
  RefillClient refill;
  bool last_result = false;
  // The newest episode whose result arrived: the images fire_server sends after it (the end
  // state, for monitors) are no step of the episode, and nothing waits for their commands.
  std::int64_t finished_episode = -1;
  bool EpisodeOver() const { return in_episode && finished_episode >= episode; }
  int nearest_id = -1;
  std::optional<msg::AgentCommand> last_command;  // the newest command sent
  UavAgentStats stats;
  StatusThrottle status_throttle;
  PeerTable::Heard heard;  // scratch of HearPeers
  events::EventLog events;
  bool trace = std::getenv("FIREFLEET_TRACE") != nullptr;

  explicit Impl(const UavAgentOptions& o)
      : options(o),
        participant(dds::Named(o.dds, "uav_agent_" + std::to_string(o.id))),
        alert_reader(participant, dds::kFireAlertTopic, dds::Guarded(dds::kFireAlertQos)),
        result_reader(participant, dds::kResultTopic, dds::Guarded(dds::kResultQos)),
        command_writer(participant, dds::kCommandTopic, dds::kCommandWriterQos),
        status_writer(participant, dds::kStatusTopic, dds::kStatusQos),
        rejects("uav_agent " + std::to_string(o.id)),
        policy(core::MakeOnboardPolicy(o.policy, o.model)),
        peers(o.world.agents, o.id, milliseconds(o.peer_timeout_ms)),
        events(o.events, "uav_agent_" + std::to_string(o.id)) {
    // The keep-alives never wake the agent: they are taken whenever it wakes anyway (at least
    // every 100 ms), which is often enough for a silence of seconds.
    if (UsesStation(o)) {
      grant_reader = std::make_unique<dds::Reader<msg::RefillGrant>>(
          participant, dds::kRefillGrantTopic, dds::Guarded(dds::kRefillQos));
      station_reader = std::make_unique<dds::Reader<msg::StationInfo>>(
          participant, dds::kStationInfoTopic, dds::Guarded(dds::kStationInfoQos));
      station_reader->ResetArrivals();
      request_writer = std::make_unique<dds::Writer<msg::RefillRequest>>(
          participant, dds::kRefillRequestTopic, dds::kRefillQos);
    }
    if (o.radio == dds::Radio::kFused) {
      step_reader = std::make_unique<dds::Reader<msg::StepInput>>(
          participant, dds::kStepInputTopic, dds::Guarded(dds::kStepInputQos),
          dds::CameraPartition(o.id));
    } else {
      camera_reader = std::make_unique<dds::Reader<msg::CameraImage>>(
          participant, dds::kCameraTopic, dds::Guarded(dds::kCameraQos),
          dds::CameraPartition(o.id));
      tick_reader = std::make_unique<dds::Reader<msg::WorldTick>>(
          participant, dds::kTickTopic, dds::Guarded(dds::kTickQos));
      tick_reader->ResetArrivals();
      beacon_writer =
          std::make_unique<dds::Writer<msg::Beacon>>(participant, dds::kBeaconTopic, dds::kBeaconQos);
    }
    if (o.vehicle != core::robots::VehicleKind::kLattice) {
      VehicleRunnerOptions vo;
      vo.arena = o.arena;
      vo.forest_side = o.world.forest.height;
      vo.self_id = o.id;
      vo.agents = o.world.agents;
      vo.time_scale = o.time_scale;
      vo.pose_wait = milliseconds(o.pose_wait_ms);
      vo.peer_timeout = milliseconds(o.peer_timeout_ms);
      core::robots::VehicleNoise noise = o.noise;
      noise.seed = o.noise.seed + static_cast<std::uint64_t>(o.id);
      robot.runner = std::make_unique<VehicleRunner>(
          vo, core::robots::MakeVehicle(o.vehicle, o.arena, o.id, noise));
      robot.pose_writer = std::make_unique<dds::Writer<msg::RobotPose>>(
          participant, dds::kPoseTopic, dds::kPoseQos);
      robot.pose_reader = std::make_unique<dds::Reader<msg::RobotPose>>(
          participant, dds::kPoseTopic, dds::Guarded(dds::kPoseQos));
      owners.poses.assign(o.world.agents, dds::SourceBinding(milliseconds(o.peer_timeout_ms)));
    }
    if (o.radio == dds::Radio::kDirect) {
      beacon_reader = std::make_unique<dds::Reader<msg::Beacon>>(
          participant, dds::kBeaconTopic, dds::Guarded(dds::kBeaconQos));
      radio_in = beacon_reader.get();
    } else if (o.radio == dds::Radio::kRelay) {
      frame_reader = std::make_unique<dds::Reader<msg::RadioFrame>>(
          participant, dds::kRadioFrameTopic, dds::Guarded(dds::kRadioFrameQos));
      radio_in = frame_reader.get();
    }
  }

  // One peer beacon heard, directly or in a relayed frame.
  void Hear(const msg::Beacon& b) {
    dds::Reject r = dds::CheckBeacon(b, b.episode(), options.world.agents, options.id);
    if (r == dds::Reject::kNone && in_episode && b.episode() < episode) {
      r = dds::Reject::kWrongEpisode;
    }
    if (r != dds::Reject::kNone) {
      // Our own beacons come back on the same topic: not a rejection worth counting.
      if (b.agent_id() != static_cast<std::uint32_t>(options.id)) {
        rejects.Count(r, dds::kBeaconTopic, "agent_id " + std::to_string(b.agent_id()));
      }
      return;
    }
    peers.Hear(static_cast<int>(b.agent_id()), b.episode(), b.tau(), {b.x(), b.y()},
               Clock::now());
  }

  bool Newer(const msg::CameraImage& a, const msg::CameraImage& b) const {
    return a.episode() != b.episode() ? a.episode() > b.episode() : a.tau() > b.tau();
  }

  // Whether a sample of one of fire_server's topics comes from the bound fire_server (logs a
  // re-binding to a restarted one).
  bool FromServer(const dds::SampleMeta& meta, const char* topic) {
    return FromSource(owners.server, "fire_server", meta, topic);
  }
  bool FromSource(dds::SourceBinding& binding, const char* node, const dds::SampleMeta& meta,
                  const char* topic) {
    const dds::SourceBinding::Verdict v = binding.Hear(meta.participant(), Clock::now());
    if (v == dds::SourceBinding::Verdict::kRebound) NoteRebound(node, topic);
    if (v != dds::SourceBinding::Verdict::kRefused) return true;
    rejects.Count(dds::Reject::kNotOwner, topic,
                  std::string("from a participant other than the ") + node + "'s");
    return false;
  }

  // Whether a sample of agent `id`'s own topic may come from `meta`'s participant: not a caught
  // forger, and with `bind`, the participant `id` is bound to (poses have their own binding,
  // DrainPoses).
  bool FromPeer(std::uint32_t id, const dds::SampleMeta& meta, const char* topic, bool bind) {
    if (id >= static_cast<std::uint32_t>(dds::kMaxAgents)) return true;  // refused by its check
    const dds::ClaimTable::Verdict claim =
        owners.claims.Claim(meta.participant(), static_cast<int>(id));
    if (claim == dds::ClaimTable::Verdict::kCaught) {
      cli::Log(cli::LogLevel::kWarn, "%s",
               dds::ForgerBannedLine("uav_agent " + std::to_string(options.id), id).c_str());
      events.Emit("banned", {{"agent", options.id}, {"as", id}, {"topic", topic}});
    }
    bool ok = claim == dds::ClaimTable::Verdict::kOk;
    if (ok && bind) {
      auto it = owners.beacons.try_emplace(id, milliseconds(options.peer_timeout_ms)).first;
      ok = dds::SourceBinding::Accepted(it->second.Hear(meta.participant(), Clock::now()));
    }
    if (!ok) rejects.Count(dds::Reject::kNotOwner, topic, "agent_id " + std::to_string(id));
    return ok;
  }

  void NoteRebound(const char* node, const char* topic) {
    cli::Log(cli::LogLevel::kInfo, "uav_agent %d: %s is now another participant (the one before was "
                 "silent; a restart)\n", options.id, node);
    events.Emit("source_rebound", {{"agent", options.id}, {"node", node}, {"topic", topic}});
  }

  // A valid image from the bound server: the newest per writer is the one to act on.
  void Offer(const msg::CameraImage& cam, const dds::SampleMeta& meta) {
    if (!pending || Newer(cam, *pending) || meta.writer_guid != pending_writer) {
      pending = cam;
      pending_writer = meta.writer_guid;
    }
    last_camera = Clock::now();
  }

  // One received image (with `frame`, the radio frame of a fused step input): checked, then
  // offered when it comes from the bound server, or kept as a restarted server's candidate.
  void OnImage(const msg::CameraImage& cam, const dds::SampleMeta& cam_meta, const char* topic,
               const msg::RadioFrame* frame) {
    if (cam.agent_id() != static_cast<std::uint32_t>(options.id)) {  // not in our partition?
      rejects.Count(dds::Reject::kUnknownAgent, topic,
                    "image for agent " + std::to_string(cam.agent_id()));
      return;
    }
    core::Image image;
    core::Vec2i p;
    dds::Reject r =
        dds::FromCameraImage(cam, options.id, options.world.camera_h, options.world.camera_w, &image, &p);
    if (r == dds::Reject::kNone && in_episode && cam.episode() == episode &&
        cam.tau() == last_tau && cam_meta.writer_guid == camera_writer) {
      // The step already taken, sent again by fire_server (ResendStep): it has no command of
      // ours for it (refused while it still bound our id to a dead predecessor, say). Send the
      // command again; a step still being worked on needs nothing.
      if (last_command && last_command->episode() == episode && last_command->tau() == last_tau) {
        command_writer.Write(*last_command);
      }
      return;  // not a rejection
    }
    if (r == dds::Reject::kNone && in_episode) {
      if (cam.episode() < episode) r = dds::Reject::kWrongEpisode;
      else if (cam.episode() == episode && cam.tau() <= last_tau && !IsReplay(cam, cam_meta)) {
        r = dds::Reject::kStaleTau;
      }
    }
    if (r == dds::Reject::kNone && cam.tau() < 0) r = dds::Reject::kBadValue;
    if (r == dds::Reject::kNone && frame != nullptr) {
      r = dds::CheckRadioFrame(*frame, options.world.agents);
    }
    if (r != dds::Reject::kNone) {
      rejects.Count(r, topic,
                    "episode " + std::to_string(cam.episode()) + " tau " +
                        std::to_string(cam.tau()));
      return;
    }
    if (!FromServer(cam_meta, topic)) {
      candidate.image = cam;
      candidate.meta = cam_meta;
      if (frame != nullptr) candidate.frame = *frame;
      else candidate.frame.reset();
      return;
    }
    if (frame != nullptr) HearFrame(*frame);
    Offer(cam, cam_meta);
  }

  // A checked radio frame from the bound server: its beacons, and the step it is final for.
  void HearFrame(const msg::RadioFrame& f) {
    for (std::size_t i = 0; i < f.beacons().size(); ++i) Hear(dds::BeaconOf(f, i));
    if (!frame_seen.heard || f.episode() > frame_seen.episode ||
        (f.episode() == frame_seen.episode && f.tau() > frame_seen.tau)) {
      frame_seen = {true, f.episode(), f.tau()};
    }
  }

  // Takes every sample that arrived, reader by reader: the images (with fused radio frames),
  // fire alerts, direct beacons, relayed frames, the station's info and grants, the peers'
  // poses, the server's ticks and results; then adopts a restarted server's kept image.
  void Drain() {
    DrainImages();
    DrainAlerts();
    DrainBeacons();
    DrainFrames();
    DrainStation();
    DrainPoses();
    DrainTicksAndResults();
    AdoptCandidate();
  }

  // Camera images (relay, direct) or step inputs (fused: an image and its step's radio frame).
  void DrainImages() {
    if (camera_reader) {
      msg::CameraImage cam;
      dds::SampleMeta cam_meta;
      while (camera_reader->Take(cam, &cam_meta)) OnImage(cam, cam_meta, dds::kCameraTopic, nullptr);
    }
    if (step_reader) {
      msg::StepInput in;
      dds::SampleMeta in_meta;
      msg::CameraImage cam;
      msg::RadioFrame f;
      while (step_reader->Take(in, &in_meta)) {
        dds::SplitStepInput(std::move(in), &cam, &f);
        OnImage(cam, in_meta, dds::kStepInputTopic, &f);
      }
    }
  }

  // The bound server's fire alerts: the newest few episodes' q_fire, each kept once.
  void DrainAlerts() {
    msg::FireAlert alert;
    dds::SampleMeta meta;
    while (alert_reader.Take(alert, &meta)) {
      if (!FromServer(meta, dds::kFireAlertTopic)) continue;
      const dds::Reject r = dds::CheckFireAlert(alert);
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kFireAlertTopic, "episode " + std::to_string(alert.episode()));
        continue;
      }
      const std::string mismatch =
          options.world_match.empty() ? "" : cli::FirstMismatch(alert.world().to_string(), options.world_match);
      FIREFLEET_THROW_UNLESS(mismatch.empty(), mismatch,
                             " (give both the same world options: firefleet launch does)");
      const std::pair<std::uint32_t, core::Vec2d> a{alert.episode(), {alert.qx(), alert.qy()}};
      const bool known = std::any_of(alerts.begin(), alerts.end(), [&](const auto& b) {
        return b.first == a.first && b.second.x == a.second.x && b.second.y == a.second.y;
      });
      if (known) continue;  // fire_server's keep-alive repeats it
      alerts.push_back(a);
      if (alerts.size() > 8) alerts.erase(alerts.begin());
    }
  }

  // --radio direct: the peers' own beacons, each from the participant bound to its id.
  void DrainBeacons() {
    if (!beacon_reader) return;
    msg::Beacon b;
    dds::SampleMeta beacon_meta;
    while (beacon_reader->Take(b, &beacon_meta)) {
      // Secure runs: only agent K's partition may speak for agent K. (Relayed beacons were
      // checked by fire_server; only fire_server may publish radio frames.)
      if (!dds::MaySpeakFor(beacon_meta, b.agent_id())) {
        rejects.Count(dds::Reject::kNotAuthorized, dds::kBeaconTopic,
                      "agent_id " + std::to_string(b.agent_id()));
        continue;
      }
      if (!FromPeer(b.agent_id(), beacon_meta, dds::kBeaconTopic, true)) continue;
      Hear(b);
    }
  }

  // --radio relay: the bound server's radio frames.
  void DrainFrames() {
    if (!frame_reader) return;
    msg::RadioFrame f;
    dds::SampleMeta meta;
    while (frame_reader->Take(f, &meta)) {
      if (!FromServer(meta, dds::kRadioFrameTopic)) continue;
      const dds::Reject r = dds::CheckRadioFrame(f, options.world.agents);
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kRadioFrameTopic,
                      "episode " + std::to_string(f.episode()) + " tau " +
                          std::to_string(f.tau()) + " with " +
                          std::to_string(f.beacons().size()) + " beacons");
        continue;
      }
      HearFrame(f);
    }
  }

  // The station's keep-alive (it binds the station) and its grants of our requests.
  void DrainStation() {
    dds::SampleMeta meta;
    msg::StationInfo info;
    while (station_reader && station_reader->Take(info, &meta)) {
      FromSource(owners.station, "base_station", meta, dds::kStationInfoTopic);
    }
    msg::RefillGrant g;
    while (grant_reader && grant_reader->Take(g, &meta)) {
      if (g.agent_id() != static_cast<std::uint32_t>(options.id)) continue;  // someone else's
      if (!FromSource(owners.station, "base_station", meta, dds::kRefillGrantTopic)) continue;
      const dds::Reject r = dds::CheckRefillGrant(g, options.id, episode);
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kRefillGrantTopic, "seq " + std::to_string(g.request_seq()));
        continue;
      }
      refill.OnGrant(g.request_seq(), g.granted());
    }
  }

  // The server's keep-alive (it keeps the server bound) and its episode results.
  void DrainTicksAndResults() {
    dds::SampleMeta meta;
    msg::WorldTick tick;
    while (tick_reader && tick_reader->Take(tick, &meta)) FromServer(meta, dds::kTickTopic);
    msg::EpisodeResult res;
    while (result_reader.Take(res, &meta)) {
      if (!FromServer(meta, dds::kResultTopic)) continue;
      finished_episode = std::max<std::int64_t>(finished_episode, res.episode());
      if (res.last() && (!in_episode || res.episode() >= episode)) last_result = true;
    }
  }

  // A restarted fire_server's image, once the old server has been silent long enough.
  // (Re-checked for staleness: the agent may have moved on since it was kept.)
  void AdoptCandidate() {
    const auto v = candidate.image ? owners.server.Hear(candidate.meta.participant(), Clock::now())
                                   : dds::SourceBinding::Verdict::kRefused;
    if (v == dds::SourceBinding::Verdict::kRefused) return;
    if (v == dds::SourceBinding::Verdict::kRebound) NoteRebound("fire_server", dds::kCameraTopic);
    const msg::CameraImage cam = *candidate.image;
    candidate.image.reset();
    if (!in_episode || cam.episode() > episode ||
        (cam.episode() == episode && (cam.tau() > last_tau || IsReplay(cam, candidate.meta)))) {
      if (candidate.frame) HearFrame(*candidate.frame);
      Offer(cam, candidate.meta);
    }
    candidate.frame.reset();
  }

  // The other robots' poses, for the barrier certificate and the shared-cell slots. Each id is
  // bound to the first participant whose pose stands where that robot's relayed beacon says
  // (until it is silent for the peer timeout).
  void DrainPoses() {
    if (!robot.pose_reader) return;
    msg::RobotPose m;
    dds::SampleMeta meta;
    const Clock::time_point now = Clock::now();
    while (robot.pose_reader->Take(m, &meta)) {
      // Our own poses come back on the same topic (and nobody else speaks for our robot).
      if (m.agent_id() == static_cast<std::uint32_t>(options.id)) continue;
      if (!FromPeer(m.agent_id(), meta, dds::kPoseTopic, false)) continue;
      dds::Reject r = dds::CheckPose(m, meta, options.world.agents, options.arena);
      if (r == dds::Reject::kNone && in_episode && m.episode() != episode) r = dds::Reject::kWrongEpisode;
      if (r == dds::Reject::kNone) {
        dds::SourceBinding& owner = owners.poses[m.agent_id()];
        if (owner.Open(now)) {
          // Bind the id only to a pose where the radio says that robot is: within one cell of
          // its beacon relayed this episode (fire_server checked that beacon's owner). A forger
          // that is not standing there cannot take the id.
          core::Vec2i beacon_cell;
          if (!peers.Position(static_cast<int>(m.agent_id()), m.episode(), &beacon_cell)) {
            continue;  // not verifiable yet
          }
          const core::Vec2i cell =
              options.arena.CellOf(options.world.forest.height, {m.x(), m.y()});
          if (std::abs(cell.x - beacon_cell.x) > 1 || std::abs(cell.y - beacon_cell.y) > 1) {
            rejects.Count(dds::Reject::kNotOwner, dds::kPoseTopic,
                          "agent_id " + std::to_string(m.agent_id()) +
                              " pose far from its beacon");
            continue;
          }
        }
        if (!dds::SourceBinding::Accepted(owner.Hear(meta.participant(), now))) {
          r = dds::Reject::kNotOwner;
        }
      }
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kPoseTopic, "agent_id " + std::to_string(m.agent_id()));
        continue;
      }
      robot.runner->Hear(dds::ToPeerPose(m), m.episode(), m.step(), m.arrived(), now);
      // A robot that drives is alive: its beacon may be a whole drive old.
      peers.Touch(static_cast<int>(m.agent_id()), m.episode(), now);
    }
  }

  // Runs the vehicle's control step when it is due and publishes the pose.
  void ServiceVehicle() {
    if (!robot.runner) return;
    PoseSample ps;
    if (!robot.runner->MaybeTick(Clock::now(), &ps)) return;
    msg::RobotPose m;
    m.agent_id(options.id);
    m.episode(ps.episode);
    m.tau(ps.tau);
    m.step(ps.step);
    m.stamp_s(ps.stamp_s);
    m.x(ps.pose.x);
    m.y(ps.pose.y);
    m.theta(ps.pose.theta);
    m.v(ps.command.v);
    m.omega(ps.command.omega);
    m.odometry_m(ps.odometry_m);
    m.goal_x(ps.goal_cell.x);
    m.goal_y(ps.goal_cell.y);
    m.has_goal(ps.has_goal);
    m.arrived(ps.arrived);
    m.from_x(ps.from.x);
    m.from_y(ps.from.y);
    m.has_from(ps.has_from);
    robot.pose_writer->Write(m);
    ++stats.control_steps;
  }

  // The latest wall time to wake up at for the vehicle's next control step.
  Clock::time_point VehicleDue(Clock::time_point now) const {
    if (!robot.runner) return Clock::time_point::max();
    return robot.runner->NextDue(now);
  }

  // A restarted fire_server (a new camera writer) resuming from its checkpoint sends a step this
  // agent already took: replay it from the snapshot of that step.
  bool IsReplay(const msg::CameraImage& cam, const dds::SampleMeta& meta) const {
    return meta.writer_guid != camera_writer && snapshots.At(cam.tau(), last_tau) != nullptr;
  }

  void SendBeaconIfDue(bool force) {
    if (!own_beacon.have || !beacon_writer) return;
    const Clock::time_point now = Clock::now();
    if (force || now - own_beacon.last_send >= milliseconds(options.resend_ms)) {
      beacon_writer->Write(own_beacon.sample);
      own_beacon.last_send = now;
    }
  }

  // Waits until `missing()` (what is still awaited: 0 = done) is 0 or `deadline`, draining
  // readers and re-sending the beacon. With a `batch` reader, that reader wakes this thread only
  // once `missing()` of its samples have arrived, not once per sample (ReaderBase::NotifyAfter).
  template <typename Missing>
  void WaitFor(Missing missing, Clock::time_point deadline, const std::atomic<bool>& stop,
               dds::ReaderBase* batch = nullptr) {
    dds::Waker& waker = participant.waker();
    while (!stop.load()) {
      const std::uint64_t seen = waker.generation();
      if (batch != nullptr) batch->ResetArrivals();
      Drain();
      ServiceVehicle();
      const int left = missing();
      if (left == 0) return;
      const Clock::time_point now = Clock::now();
      if (now >= deadline) return;
      // Direct radio: re-send so that peers that lost the beacon hear it. Relayed, re-send only
      // while this step's frame has not arrived: a repeat tells the server "no frame yet" (or
      // brings it a lost beacon) and makes it broadcast the frame again to everyone.
      if (beacon_reader || !HaveFrameFor(last_tau)) SendBeaconIfDue(false);
      if (batch != nullptr) batch->NotifyAfter(left);
      waker.WaitUntil(seen, std::min({deadline, now + milliseconds(options.resend_ms),
                                      now + milliseconds(100), VehicleDue(now)}));
    }
  }

  // Relay: the frame of step `tau` of the current episode has arrived.
  bool HaveFrameFor(std::int64_t tau) const {
    return frame_seen.heard && frame_seen.episode == episode && frame_seen.tau >= tau;
  }

  // Live peers whose beacon of step `tau` has not arrived.
  int MissingBeacons(std::int64_t tau) const { return peers.Missing(tau, Clock::now()); }

  // Waits (bounded) for the beacons of step `tau` from every peer believed alive. Direct radio:
  // the beacon reader wakes this thread only when as many beacons as are missing have arrived
  // (with C agents that saves C - 2 wake-ups per agent and step). Relay: the step's frame
  // carries them all and is final, so one frame is what is awaited.
  void WaitForBeacons(std::int64_t tau, Clock::time_point deadline, const std::atomic<bool>& stop) {
    WaitFor(
        [&] {
          if (EpisodeOver()) return 0;
          if (beacon_reader) return MissingBeacons(tau);
          return HaveFrameFor(tau) || MissingBeacons(tau) == 0 ? 0 : 1;
        },
        deadline, stop, radio_in);
  }

  void PublishStatus(bool ready, std::int64_t tau) {
    msg::AgentStatus st;
    st.agent_id(options.id);
    st.episode(episode);
    st.tau(tau);
    st.tank(brain ? (brain->unlimited() ? -1 : brain->tank()) : options.world.capacity);
    st.memory(brain ? brain->memory() : false);
    st.needs_refill(brain ? brain->needs_refill() : false);
    st.nearest_id(nearest_id);
    st.policy(policy->name());
    st.ready(ready);
    st.rejected(rejects.total());
    status_writer.Write(st);
  }

  void SendRefillRequest(std::int64_t tau) {
    msg::RefillRequest req;
    req.agent_id(options.id);
    req.episode(episode);
    req.request_seq(refill.seq());
    req.tau(tau);
    if (request_writer) request_writer->Write(req);
  }

  // The world went back to its checkpoint (a restarted fire_server sends a step this agent
  // already took; IsReplay checked the snapshot), or a new episode began.
  void EnterStep(const msg::CameraImage& cam, Clock::time_point now) {
    if (in_episode && cam.episode() == episode && cam.tau() <= last_tau) {
      const StepSnapshot& snap = *snapshots.At(cam.tau(), last_tau);
      brain = snap.brain;
      refill.Restore(snap.refill);
      ++rewinds;
      cli::Log(cli::LogLevel::kInfo, "uav_agent %d: world restarted; replaying from tau %lld (was %lld)\n",
                   options.id, static_cast<long long>(cam.tau()), static_cast<long long>(last_tau));
      events.Emit("replayed", {{"agent", options.id},
                               {"episode", episode},
                               {"tau", cam.tau()},
                               {"was_tau", last_tau}});
    }
    if (!in_episode || cam.episode() != episode) {
      in_episode = true;
      episode = cam.episode();
      brain.emplace(options.id, options.world.capacity, options.world.refill, options.world.u_limit,
                    options.world.AllowedFrame());
      refill.Reset();
      peers.StartEpisode(episode, now);
      snapshots.Clear();
      cli::Log(cli::LogLevel::kDebug, "uav_agent %d: episode %u\n", options.id, episode);
      // Joined the episode after its first step: a respawned process (whose predecessor's
      // memory and tank died with it) or a late one. Nobody else can tell: a restarted
      // fire_server that resumes from its checkpoint binds such an agent as a new one.
      if (cam.tau() > 0 && !EpisodeOver()) {
        cli::Log(cli::LogLevel::kWarn,
                 "uav_agent %d: joined episode %u at tau %lld with a fresh memory and tank\n",
                 options.id, episode, static_cast<long long>(cam.tau()));
        Deviate(events::kStateLost, 1, cam.tau());
      }
    }
  }

  // A fallback that can change the episode: counted, and an event for launch and the campaign.
  void Deviate(std::string_view kind, int count, std::int64_t tau) {
    if (count <= 0 || EpisodeOver()) return;
    stats.deviations += count;
    events::EmitDeviation(events, kind, episode, count, {{"agent", options.id}, {"tau", tau}});
  }

  // A pending refill: waits for the station's answer; hovers while there is none.
  void AwaitRefill(std::int64_t tau, const std::atomic<bool>& stop) {
    if (!brain->needs_refill()) return;
    if (refill.OpenIfNeeded(true)) SendRefillRequest(tau);  // a refused request: ask again
    const auto unanswered = [&] { return refill.answered() ? 0 : 1; };
    if (options.lock_step) {
      WaitForLiveStation(tau, stop);
    } else {
      // Paced: a robot's wait. The request went out with the command that emptied the tank; its
      // answer is usually here already. Ask again only if half the wait passes without one.
      WaitFor(unanswered, Clock::now() + milliseconds(options.refill_wait_ms / 2), stop);
      if (unanswered() != 0) {
        SendRefillRequest(tau);
        WaitFor(unanswered, Clock::now() + milliseconds(options.refill_wait_ms / 2), stop);
      }
    }
    if (refill.Resolve()) {
      brain->Refill();
      ++stats.refills;
      events.Emit("refilled", {{"agent", options.id}, {"episode", episode}, {"tau", tau}});
    } else {
      ++stats.hover_steps;
      // In-process the station grants at once; a hover is where the run leaves `sim`.
      if (!stop.load()) Deviate(events::kRefillGivenUp, 1, tau);
    }
  }

  // Lock-step: waits for the answer to the open refill request for as long as the station is
  // alive -- heard within the station timeout, not counting the time this agent itself did not
  // run (a SIGSTOP, a starved CPU). Meanwhile it asks again every refill wait (the station
  // answers a repeated request with the same answer) and tells fire_server twice a second, by
  // its status of step `tau`, that it is at work on the step (so it is not given up).
  void WaitForLiveStation(std::int64_t tau, const std::atomic<bool>& stop) {
    const auto gone_after = milliseconds(options.station_timeout_ms);
    dds::StallWatch self{milliseconds(300)};
    Clock::time_point alive = owners.station.last_heard();  // shifted by this agent's own stops
    Clock::time_point asked = Clock::now();
    Clock::time_point told = Clock::now();
    WaitFor(
        [&] {
          if (refill.answered()) return 0;
          const Clock::time_point now = Clock::now();
          alive = std::max(alive, owners.station.last_heard()) + self.Gap(now);
          if (!owners.station.bound() || now - alive > gone_after) {
            cli::Log(cli::LogLevel::kWarn,
                     "uav_agent %d: base station silent for %d ms: hovering without a refill "
                     "(tau %lld)\n",
                     options.id, options.station_timeout_ms, static_cast<long long>(tau));
            return 0;
          }
          if (now - asked >= milliseconds(std::max(options.refill_wait_ms, 100))) {
            SendRefillRequest(tau);
            asked = now;
          }
          if (now - told >= milliseconds(500)) {
            PublishStatus(true, tau);
            told = now;
          }
          return 1;
        },
        Clock::time_point::max(), stop);
  }

  // Lock-step relay: the step's radio frame is final and fire_server sends it; a frame later
  // than the beacon wait (a stopped or starved server) is waited for as long as the server is
  // heard within the station timeout (not counting this agent's own stops), or until a newer
  // image (a restarted server's) arrives. Only then does the agent act without it (counted).
  void WaitForLiveServerFrame(std::int64_t tau, const std::atomic<bool>& stop) {
    const auto gone_after = milliseconds(options.station_timeout_ms);
    dds::StallWatch self{milliseconds(300)};
    Clock::time_point alive = owners.server.last_heard();
    WaitFor(
        [&] {
          if (EpisodeOver() || HaveFrameFor(tau) || pending || candidate.image) return 0;
          const Clock::time_point now = Clock::now();
          alive = std::max(alive, owners.server.last_heard()) + self.Gap(now);
          return now - alive > gone_after ? 0 : 1;
        },
        Clock::time_point::max(), stop, radio_in);
  }

  // The peers' beacons to act on at step `tau` (waited for, bounded), self included last.
  std::vector<core::Beacon> HearPeers(std::int64_t tau, const std::atomic<bool>& stop) {
    const Clock::time_point wait_start = Clock::now();
    WaitForBeacons(tau, wait_start + milliseconds(options.beacon_wait_ms), stop);
    if (options.lock_step && frame_reader && !HaveFrameFor(tau)) WaitForLiveServerFrame(tau, stop);
    if (trace) {
      cli::Log(cli::LogLevel::kInfo, "agenttrace %d tau %lld beacons %.1f ms frame %d missing %d\n",
                   options.id, static_cast<long long>(tau),
                   1e3 * std::chrono::duration<double>(Clock::now() - wait_start).count(),
                   HaveFrameFor(tau) ? 1 : 0, MissingBeacons(tau));
    }
    // Relay: a step acted on without its frame; otherwise a peer's old position, or a peer
    // dropped: the nearest-agent choice may differ from `sim`'s.
    const bool frame_missing = frame_reader && !HaveFrameFor(tau);
    peers.Collect(tau, Clock::now(), &heard);
    stats.stale_beacons += heard.stale;
    if (frame_missing) {
      Deviate(events::kMissingFrame, 1, tau);
    } else {
      Deviate(events::kStepWithoutPeer,
              heard.stale + static_cast<int>(heard.dropped.size()), tau);
    }
    for (const int j : heard.dropped) {
      cli::Log(cli::LogLevel::kWarn, "uav_agent %d: dropped agent %d (no beacon for %d ms, tau %lld)\n",
                   options.id, j, options.peer_timeout_ms, static_cast<long long>(tau));
      events.Emit("peer_dropped", {{"agent", options.id},
                                   {"peer", j},
                                   {"episode", episode},
                                   {"tau", tau}});
    }
    return heard.beacons;
  }

  // The robot is placed in its start cell (a respawned agent: in the cell the tracker saw), at
  // the slot every robot computes alike from the first step's beacons.
  void PlaceVehicle(core::Vec2i p, std::span<const core::Beacon> beacons) {
    std::vector<core::robots::PeerPose> starts;
    for (const core::Beacon& b : beacons) {
      core::robots::PeerPose s;
      s.id = b.id;
      const core::Vec2d c = options.arena.CellCentre(options.world.forest.height, b.p);
      s.pose = {c.x, c.y, options.arena.rotation_rad};
      s.goal_cell = b.p;
      s.has_goal = true;
      s.from = c;
      s.has_from = true;
      starts.push_back(s);
    }
    robot.runner->StartEpisode(episode, p, starts, Clock::now());
    robot.episode = episode;
  }

  // One step: the image of step tau in, the command out.
  void Step(const msg::CameraImage& cam, const std::array<std::uint8_t, 16>& writer,
            const std::atomic<bool>& stop) {
    EnterStep(cam, Clock::now());
    camera_writer = writer;
    const std::int64_t tau = cam.tau();
    const bool place_vehicle =
        robot.runner && (!robot.runner->active() || cam.episode() != robot.episode);
    last_tau = tau;
    snapshots.Save(tau, {*brain, refill.state()});

    core::Observation obs;
    obs.id = options.id;
    obs.tau = tau;
    dds::FromCameraImage(cam, options.id, options.world.camera_h, options.world.camera_w, &obs.image, &obs.p);
    for (const auto& [e, q] : alerts) {
      if (e == episode) obs.q_fire = q;
    }
    // The wind this agent was told with its world options (--wind-speed, --wind-direction).
    obs.wind = core::WindVector(options.world.forest.wind_speed, options.world.forest.wind_direction);
    own_beacon.sample = dds::ToBeacon(options.id, episode, tau, obs.p);
    own_beacon.have = true;
    SendBeaconIfDue(true);

    // The step's peers first: judged by their liveness now, not after a long refill wait.
    std::vector<core::Beacon> beacons = HearPeers(tau, stop);
    AwaitRefill(tau, stop);
    if (place_vehicle) PlaceVehicle(obs.p, beacons);
    beacons.push_back({options.id, obs.p});  // NearestAgent skips self_id
    obs.nearest = core::NearestAgent(options.id, obs.p, beacons);
    nearest_id = obs.nearest ? obs.nearest->id : -1;

    // The heard beacons feed the brain's memory of the trees treated in this model-update
    // interval (the beacon-economy action rule).
    obs = policy->needs_interval_memory() ? brain->Sense(obs, beacons) : brain->Sense(obs);
    chooser.Choose(std::span<const core::Observation>(&obs, 1), *policy, moves);
    const core::Decision d = brain->Commit(obs, moves[0]);
    last_command = dds::ToCommand(options.id, episode, tau, d);
    command_writer.Write(*last_command);
    ++stats.steps;
    // The vehicle drives where the world will expect the robot (World::Target).
    if (robot.runner) {
      robot.runner->Command(tau,
                            d.to_station ? options.world.station : obs.p + core::Delta(d.move));
    }
    if (refill.OpenIfNeeded(brain->needs_refill())) SendRefillRequest(tau);
    if (robot.runner) {  // control steps run without a peer's pose (a pose late past --pose-wait)
      Deviate(events::kLatePose,
              static_cast<int>(robot.runner->late_steps() - robot.late_reported), tau);
      robot.late_reported = robot.runner->late_steps();
    }
    if (status_throttle.Due(tau, brain->memory(), brain->needs_refill(), brain->tank())) {
      PublishStatus(true, tau);
    }
  }
};

UavAgent::UavAgent(const UavAgentOptions& options) {
  FIREFLEET_THROW_UNLESS(options.world.agents >= 1 && options.world.agents <= dds::kMaxAgents,
                         "--agents must be in [1, ", dds::kMaxAgents, "], got ", options.world.agents);
  FIREFLEET_THROW_UNLESS(options.id >= 0 && options.id < options.world.agents, "--id must be in [0, ",
                         options.world.agents, "), got ", options.id);
  FIREFLEET_THROW_UNLESS(options.world.capacity >= 0, "--capacity must be >= 0, got ", options.world.capacity);
  FIREFLEET_THROW_UNLESS(options.world.u_limit >= 1, "--u-limit must be >= 1, got ", options.world.u_limit);
  FIREFLEET_THROW_UNLESS(options.world.bounds == core::Bounds::kNone || options.world.forest.height >= 1,
                         "--bounds ", core::BoundsName(options.world.bounds),
                         " needs the world's --forest (>= 1), got ", options.world.forest.height);
  FIREFLEET_THROW_UNLESS(options.beacon_wait_ms >= 0 && options.peer_timeout_ms >= 0 &&
                             options.refill_wait_ms >= 0 && options.resend_ms >= 1 &&
                             options.join_timeout_ms >= 0 && options.idle_timeout_ms >= 0,
                         "agent timeouts must be >= 0 ms (resend >= 1)");
  if (options.vehicle != core::robots::VehicleKind::kLattice) {
    options.arena.Validate(options.world.forest.height);
    FIREFLEET_THROW_UNLESS(options.time_scale >= 0.0, "--time-scale must be >= 0, got ",
                           options.time_scale);
    FIREFLEET_THROW_UNLESS(options.pose_wait_ms >= 0, "--pose-wait must be >= 0 ms, got ",
                           options.pose_wait_ms);
  }
  FIREFLEET_THROW_UNLESS(options.world.camera_h >= 1 && options.world.camera_h <= core::kMaxCameraSide &&
                             options.world.camera_w >= 1 && options.world.camera_w <= core::kMaxCameraSide,
                         "camera must be at most ", core::kMaxCameraSide, " x ",
                         core::kMaxCameraSide);
  impl_ = std::make_unique<Impl>(options);
}

UavAgent::~UavAgent() = default;

std::string UavAgent::RejectSummary() const { return impl_->rejects.Summary(); }

UavAgentStats UavAgent::Run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  const UavAgentOptions& o = m.options;
  const Clock::time_point start = Clock::now();
  // Discovery: the server's camera writer and command reader, every peer's beacon endpoints,
  // and with limited tanks base_station's info heard (which binds its grants: an agent that
  // discovers the station only after the fleet started would bind whoever it heard first).
  const bool needs_station = UsesStation(o);
  m.PublishStatus(false, -1);
  m.WaitFor(
      [&] {
        const bool ready = [&] {
          if (m.command_writer.matched() < 1) return false;
          if (needs_station && !m.owners.station.bound()) return false;
          // Fused: the step inputs are the radio; nothing else to match.
          if (m.step_reader) return m.step_reader->matched() >= 1;
          if (m.camera_reader->matched() < 1) return false;
          if (m.frame_reader) {  // relay: the server's beacon reader and frame writer
            return m.beacon_writer->matched() >= 1 && m.frame_reader->matched() >= 1;
          }
          const int peers = o.world.agents;  // a reader also matches its own participant's writer
          return m.beacon_reader->matched() >= peers && m.beacon_writer->matched() >= peers;
        }();
        return ready ? 0 : 1;
      },
      start + milliseconds(o.join_timeout_ms), stop);
  m.stats.discovery_s = std::chrono::duration<double>(Clock::now() - start).count();
  cli::Log(cli::LogLevel::kDebug, "uav_agent %d: ready after %.2f s (radio endpoints matched %d)\n",
           o.id, m.stats.discovery_s, m.radio_in ? m.radio_in->matched() : m.step_reader->matched());
  m.PublishStatus(true, -1);
  m.last_camera = Clock::now();

  dds::Waker& waker = m.participant.waker();
  Clock::time_point last_announce = Clock::now();
  while (!stop.load()) {
    const std::uint64_t seen = waker.generation();
    // Waiting for the next image: the next step's beacons of faster peers need not wake us
    // (they are taken by this Drain or by the step's beacon wait).
    if (m.radio_in) m.radio_in->ResetArrivals();
    m.Drain();
    m.ServiceVehicle();
    if (m.last_result) {
      m.stats.finished = true;
      break;
    }
    if (m.pending) {
      bool have_alert = false;
      for (const auto& a : m.alerts) have_alert = have_alert || a.first == m.pending->episode();
      if (have_alert) {
        const msg::CameraImage cam = *m.pending;
        m.pending.reset();
        m.Step(cam, m.pending_writer, stop);
        continue;
      }
    }
    const Clock::time_point now = Clock::now();
    if (o.idle_timeout_ms > 0 && now - m.last_camera > milliseconds(o.idle_timeout_ms)) {
      cli::Log(cli::LogLevel::kWarn, "uav_agent %d: no camera image for %d ms, exiting\n", o.id,
                   o.idle_timeout_ms);
      break;
    }
    // Idle (waiting for the next image), direct radio: re-broadcast rarely, just often enough
    // that a peer that lost our beacon hears it again before its --beacon-wait runs out.
    if (m.beacon_reader && m.own_beacon.have &&
        now - m.own_beacon.last_send >= milliseconds(std::max(o.resend_ms, o.beacon_wait_ms / 2))) {
      m.SendBeaconIfDue(true);
    }
    // The world is gone (fire_server restarting): hover, and say "ready" again every second, so
    // that a new server binds this agent even if the transient-local status did not reach it.
    if (now - m.last_camera > milliseconds(1000) && now - last_announce > milliseconds(1000)) {
      last_announce = now;
      m.PublishStatus(true, m.last_tau);
    }
    waker.WaitUntil(seen, std::min(now + milliseconds(std::min(o.resend_ms, 100)),
                                   m.VehicleDue(now)));
  }
  m.command_writer.WaitForAcks(500);
  if (m.robot.runner) m.stats.late_control_steps = m.robot.runner->late_steps();
  m.stats.rejected = m.rejects.total();
  return m.stats;
}

}  // namespace firefleet::uav_agent
