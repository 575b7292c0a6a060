#include "fire_server/fire_server.h"
#include "runtime/cli/log.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "runtime/core/check.h"
#include "runtime/core/checkpoint.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/source_binding.h"
#include "runtime/dds/stall_watch.h"
#include "runtime/dds/topics.h"
#include "runtime/events/event_log.h"
#include "fire_server/beacon_relay.h"
#include "fire_server/roster.h"

namespace firefleet::fire_server {

namespace {

using dds::Clock;
using Participant12 = std::array<std::uint8_t, 12>;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The QoS of a writer whose step samples AwaitViewerAcks waits for (the forest frame and the
// cameras): with --wait-for-viewers in lock-step, a 5 ms heartbeat, so that the viewers'
// acknowledgements come within milliseconds rather than at the next 100 ms heartbeat (a 546-step
// launch took 57 s instead of 4.4 s).
dds::TopicQos ViewerQos(dds::TopicQos q, const FireServerOptions& o) {
  q.prompt_acks = o.wait_viewers > 0 && o.tau_period_ms == 0;
  return q;
}

// Tracked mode: when each agent's robot pose last arrived.
struct PoseWatch {
  Clock::time_point last_pose{};
  bool warned_no_pose = false;
};

}  // namespace

struct FireServer::Impl {
  FireServerOptions options;
  dds::Participant participant;
  dds::Writer<msg::WorldTick> tick_writer;
  // Per agent. Fused radio: written only while a tool (monitor, recorder) reads them; the agents
  // get their image in their step input.
  std::vector<std::unique_ptr<dds::Writer<msg::CameraImage>>> camera_writers;
  std::vector<std::unique_ptr<dds::Writer<msg::StepInput>>> step_writers;  // fused, per agent
  msg::StepInput step_input;  // fused: the step's frame, and one agent's image at a time
  // The current step's image of each agent (the same as written), to send again to an agent
  // that joined after it went out (ResendStep), and when it went out.
  std::vector<msg::CameraImage> step_images;
  Clock::time_point step_sent{};
  std::vector<Clock::time_point> resent;  // per agent: when ResendStep last sent it its image
  dds::Writer<msg::ForestFrame> forest_writer;
  dds::Writer<msg::FireAlert> alert_writer;
  dds::Writer<msg::EpisodeResult> result_writer;
  dds::Reader<msg::AgentCommand> command_reader;
  dds::Reader<msg::AgentStatus> status_reader;
  std::unique_ptr<dds::Reader<msg::Beacon>> beacon_reader;      // relay only
  // Relay; fused: for tools only (written while one reads it).
  std::unique_ptr<dds::Writer<msg::RadioFrame>> frame_writer;
  std::unique_ptr<BeaconRelay> relay;  // relay only: the step's beacons and frames
  AgentRoster roster;
  dds::ClaimTable claims;  // a participant speaking for two agent ids is a forger
  dds::RejectLog rejects{"fire_server"};
  events::EventLog events;
  // Tracked mode: the robots' poses and the tracking system.
  std::unique_ptr<dds::Reader<msg::RobotPose>> pose_reader;
  std::unique_ptr<Tracker> tracker;
  std::vector<bool> live;  // scratch: agents waited for
  std::vector<PoseWatch> pose_watch;
  std::uint32_t episode = 0;
  std::int64_t tau = 0;
  msg::WorldTick tick;          // the newest tick (re-sent by KeepAlive)
  Clock::time_point tick_sent{};
  bool ticking = false;         // the episode's first step was published
  msg::FireAlert alert;         // the episode's fire alert (re-sent by KeepAlive before that)
  Clock::time_point alert_sent{};
  bool limited = false;
  // The current episode's deviations (ServerEpisode::deviations), each also an event.
  std::map<std::string, int> deviations;
  // Lock-step: the server's own stops (SIGSTOP, starvation) do not count as the agents' silence.
  dds::StallWatch stall_watch{std::chrono::milliseconds(300)};
  bool trace = std::getenv("FIREFLEET_TRACE") != nullptr;  // debugging: poses and moves

  explicit Impl(const FireServerOptions& o)
      : options(o),
        participant(dds::Named(o.dds, "fire_server")),
        tick_writer(participant, dds::kTickTopic, dds::kTickQos),
        forest_writer(participant, dds::kForestTopic, ViewerQos(dds::kForestQos, o)),
        alert_writer(participant, dds::kFireAlertTopic, dds::kFireAlertQos),
        result_writer(participant, dds::kResultTopic, dds::kResultQos),
        command_reader(participant, dds::kCommandTopic, dds::kCommandReaderQos),
        status_reader(participant, dds::kStatusTopic, dds::Guarded(dds::kStatusQos)),
        roster(o.world.agents, std::chrono::milliseconds(o.agent_timeout_ms)),
        events(o.events, "fire_server"),
        pose_watch(o.world.agents),
        limited(o.world.capacity > 0) {
    for (int k = 0; k < o.world.agents; ++k) {
      camera_writers.push_back(std::make_unique<dds::Writer<msg::CameraImage>>(
          participant, dds::kCameraTopic, ViewerQos(dds::kCameraQos, o), dds::CameraPartition(k)));
    }
    if (o.tracked) {
      pose_reader = std::make_unique<dds::Reader<msg::RobotPose>>(
          participant, dds::kPoseTopic, dds::Guarded(dds::kPoseQos));
      tracker = std::make_unique<Tracker>(o.arena, o.world.forest.height, o.world.agents);
    }
    if (o.radio == dds::Radio::kFused) {
      for (int k = 0; k < o.world.agents; ++k) {
        step_writers.push_back(std::make_unique<dds::Writer<msg::StepInput>>(
            participant, dds::kStepInputTopic, dds::kStepInputQos, dds::CameraPartition(k)));
      }
      frame_writer = std::make_unique<dds::Writer<msg::RadioFrame>>(
          participant, dds::kRadioFrameTopic, dds::kRadioFrameQos);
    }
    if (o.radio == dds::Radio::kRelay) {
      beacon_reader = std::make_unique<dds::Reader<msg::Beacon>>(
          participant, dds::kBeaconTopic, dds::Guarded(dds::kBeaconQos));
      frame_writer = std::make_unique<dds::Writer<msg::RadioFrame>>(
          participant, dds::kRadioFrameTopic, dds::kRadioFrameQos);
      relay = std::make_unique<BeaconRelay>(o.world.agents,
                                            std::chrono::milliseconds(o.radio_wait_ms));
    }
  }

  int agents() const { return roster.agents(); }
  using Participant = AgentRoster::ParticipantId;

  // A fallback that can change the episode: counted in the episode's result and as an event.
  void Deviate(std::string_view kind, int count, nlohmann::json fields = nlohmann::json::object()) {
    if (count <= 0) return;
    deviations[std::string(kind)] += count;
    fields["tau"] = tau;
    events::EmitDeviation(events, kind, episode, count, std::move(fields));
  }

  // Gives up the agents that have not answered a step for the agent timeout.
  void GiveUpSilent() {
    for (const int k : roster.GiveUpSilent(Clock::now(),
                                           std::chrono::milliseconds(options.agent_timeout_ms))) {
      cli::Log(cli::LogLevel::kWarn,
               "fire_server: agent %d silent for %d ms: no longer waited for (tau %lld)\n", k,
               options.agent_timeout_ms, static_cast<long long>(tau));
      events.Emit("given_up", {{"agent", k}, {"episode", episode}, {"tau", tau}});
      Deviate(events::kAgentGivenUp, 1, {{"agent", k}});
    }
  }

  // The roster's verdict on an agent heard from its owner (events and the log line).
  void TakeBack(int id, const char* how) {
    if (!roster.TakeBack(id, Clock::now())) return;
    cli::Log(cli::LogLevel::kInfo, "fire_server: agent %d is back (tau %lld, %s)\n", id,
                 static_cast<long long>(tau), how);
    events.Emit("taken_back", {{"agent", id}, {"episode", episode}, {"tau", tau}, {"how", how}});
  }

  // False (and the sample counted) when `meta`'s participant is a caught forger: it has spoken
  // for another agent id than `id` (dds::ClaimTable). Logs the catch once.
  bool Claimed(int id, const dds::SampleMeta& meta, const char* topic) {
    switch (claims.Claim(meta.participant(), id)) {
      case dds::ClaimTable::Verdict::kOk:
        return true;
      case dds::ClaimTable::Verdict::kCaught:
        cli::Log(cli::LogLevel::kWarn, "%s", dds::ForgerBannedLine("fire_server", id).c_str());
        events.Emit("banned", {{"agent", id}, {"topic", topic}, {"tau", tau}});
        [[fallthrough]];
      case dds::ClaimTable::Verdict::kBanned:
        break;
    }
    rejects.Count(dds::Reject::kNotOwner, topic, "a banned participant");
    return false;
  }

  // Relay: reads the beacons; keeps each owner's beacon of the current step.
  void DrainBeacons() {
    if (!beacon_reader) return;
    msg::Beacon b;
    dds::SampleMeta meta;
    while (beacon_reader->Take(b, &meta)) {
      dds::Reject r = dds::CheckBeacon(b, episode, agents(), -1);
      if (r == dds::Reject::kNone && b.tau() > tau) r = dds::Reject::kFutureTau;
      if (r == dds::Reject::kNone && !dds::MaySpeakFor(meta, b.agent_id())) {
        r = dds::Reject::kNotAuthorized;  // secure runs: not agent K's partition
      }
      const int id = static_cast<int>(b.agent_id());
      if (r == dds::Reject::kNone && !Claimed(id, meta, dds::kBeaconTopic)) continue;
      if (r == dds::Reject::kNone && !roster.IsOwner(id, meta.participant())) {
        r = dds::Reject::kNotOwner;
      }
      if (r == dds::Reject::kNone) roster.Heard(id, Clock::now());
      if (r == dds::Reject::kNone && b.tau() < tau) continue;  // an older step's, re-sent late
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kBeaconTopic,
                      "agent " + std::to_string(b.agent_id()) + " episode " +
                          std::to_string(b.episode()) + " tau " + std::to_string(b.tau()));
        continue;
      }
      if (relay->OnBeacon(id, {b.x(), b.y()}, roster.has_command(id))) TakeBack(id, "its beacon");
    }
  }

  // Tracked: reads the robots' poses; keeps each owner's newest for the tracker.
  void DrainPoses() {
    if (!pose_reader) return;
    msg::RobotPose m;
    dds::SampleMeta meta;
    const Clock::time_point now = Clock::now();
    while (pose_reader->Take(m, &meta)) {
      dds::Reject r = dds::CheckPose(m, meta, agents(), options.arena);
      const int id = static_cast<int>(m.agent_id());
      if (r == dds::Reject::kNone && !Claimed(id, meta, dds::kPoseTopic)) continue;
      if (r == dds::Reject::kNone && !roster.IsOwner(id, meta.participant())) {
        r = dds::Reject::kNotOwner;
      }
      if (r == dds::Reject::kNone && m.episode() != episode) {
        if (m.episode() < episode) continue;  // the robot has not seen this episode's image yet
        r = dds::Reject::kWrongEpisode;
      }
      if (r == dds::Reject::kNone) roster.Heard(id, now);
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kPoseTopic,
                      "agent " + std::to_string(m.agent_id()) + " pose (" +
                          std::to_string(m.x()) + ", " + std::to_string(m.y()) + ")");
        continue;
      }
      pose_watch[static_cast<std::size_t>(id)].last_pose = now;
      tracker->Hear(id, TrackedPose{m.step(), {m.x(), m.y(), m.theta()}, {m.v(), m.omega()},
                                    m.odometry_m()});
    }
    live.resize(static_cast<std::size_t>(agents()));
    for (int k = 0; k < agents(); ++k) live[static_cast<std::size_t>(k)] = roster.alive(k);
    tracker->CheckComplete(live);
  }

  // Tracked: waits until every live robot is in its commanded cell, the simulated arrival
  // timeout passes, or (wall clock) a live robot's poses stop for the agent timeout. Returns
  // true when the step ended on a timeout.
  bool WaitForArrival(const std::atomic<bool>& stop) {
    dds::Waker& waker = participant.waker();
    const Clock::time_point start = Clock::now();
    const auto silent = std::chrono::milliseconds(options.agent_timeout_ms);
    std::vector<bool> waited(static_cast<std::size_t>(agents()));
    while (!stop.load()) {
      const std::uint64_t seen = waker.generation();
      DrainStatus();
      DrainBeacons();
      DrainPoses();
      const Clock::time_point now = Clock::now();
      bool stalled = false;
      for (int k = 0; k < agents(); ++k) {
        PoseWatch& w = pose_watch[static_cast<std::size_t>(k)];
        const Clock::time_point since = std::max(start, w.last_pose);
        waited[static_cast<std::size_t>(k)] = roster.alive(k) && now - since <= silent;
        if (roster.alive(k) && !waited[static_cast<std::size_t>(k)]) {
          stalled = true;
          if (!w.warned_no_pose) {
            w.warned_no_pose = true;
            cli::Log(cli::LogLevel::kWarn,
                         "fire_server: agent %d sent no robot pose for %d ms (tau %lld); not "
                         "waiting for its arrival (is it running --vehicle unicycle?)\n",
                         k, options.agent_timeout_ms, static_cast<long long>(tau));
          }
        }
      }
      if (tracker->AllArrived(waited)) return stalled;
      if (tracker->TimedOut()) return true;
      KeepAlive();
      waker.WaitUntil(seen, now + std::chrono::milliseconds(50));
    }
    return true;
  }

  // Relay: live agents whose beacon of the current step has not arrived.
  int MissingBeacons() const {
    int missing = 0;
    for (int k = 0; k < agents(); ++k) missing += roster.alive(k) && !relay->has_beacon(k) ? 1 : 0;
    return missing;
  }

  // Relay: broadcasts the step's frame when the relay says it is due.
  void MaybeBroadcast() {
    if (!relay) return;
    const Clock::time_point now = Clock::now();
    if (!relay->Due(now, MissingBeacons())) return;
    msg::RadioFrame f;
    f.episode(episode);
    f.tau(tau);
    for (const core::Beacon& b : relay->Frame()) {
      msg::BeaconPosition bp;
      bp.agent_id(static_cast<std::uint32_t>(b.id));
      bp.x(b.p.x);
      bp.y(b.p.y);
      f.beacons().push_back(bp);
    }
    frame_writer->Write(f);
    relay->Sent(now);
  }

  // Reads every status sample: binds agent ids to participants and tracks readiness.
  void DrainStatus() {
    msg::AgentStatus st;
    dds::SampleMeta meta;
    while (status_reader.Take(st, &meta)) {
      dds::Reject r = dds::Reject::kNone;
      if (st.agent_id() >= static_cast<std::uint32_t>(agents())) {
        r = dds::Reject::kUnknownAgent;
      } else if (!dds::MaySpeakFor(meta, st.agent_id())) {
        r = dds::Reject::kNotAuthorized;
      }
      const int id = static_cast<int>(st.agent_id());
      if (r == dds::Reject::kNone && !Claimed(id, meta, dds::kStatusTopic)) continue;
      AgentRoster::StatusOutcome out;
      if (r == dds::Reject::kNone) {
        out = roster.OnStatus(id, meta.participant(), st.ready(), Clock::now());
        if (!out.accepted) r = dds::Reject::kNotOwner;
      }
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kStatusTopic,
                      "agent_id " + std::to_string(st.agent_id()) +
                          (r == dds::Reject::kNotOwner ? " is owned by another participant"
                                                       : ""));
        continue;
      }
      if (out.rejoined) {
        cli::Log(cli::LogLevel::kInfo, "fire_server: agent %d rejoined from a new participant\n", id);
        events.Emit("rejoined", {{"agent", id}, {"episode", episode}, {"tau", tau}});
        // A new process: the old one's memory and tank are lost (unless it was given up, and
        // counted, before).
        if (!out.taken_back) Deviate(events::kAgentGivenUp, 1, {{"agent", id}, {"how", "rejoined"}});
      }
      if (out.taken_back) {
        cli::Log(cli::LogLevel::kInfo, "fire_server: agent %d is back (tau %lld, its status)\n", id,
                     static_cast<long long>(tau));
        events.Emit("taken_back",
                    {{"agent", id}, {"episode", episode}, {"tau", tau}, {"how", "its status"}});
      }
      // An agent at work on the current step (it has the step's image and waits, e.g. for the
      // station's answer) answers the step with its status: it is alive and hears the world.
      if (st.ready() && ticking && st.episode() == episode && st.tau() == tau) {
        TakeBack(id, "its status of this step");
      }
      if (st.ready() && ticking && options.tau_period_ms == 0 &&
          (st.episode() < episode || (st.episode() == episode && st.tau() <= tau))) {
        ResendStep(id);
      }
    }
  }

  // Reads every command; keeps the valid ones for the current step.
  void DrainCommands() {
    msg::AgentCommand c;
    dds::SampleMeta meta;
    while (command_reader.Take(c, &meta)) {
      // Content first (id, episode, step, move), then who sent it.
      dds::Reject r = dds::CheckCommand(c, episode, tau, agents(), limited);
      const int id = static_cast<int>(c.agent_id());
      const bool in_range = id >= 0 && id < agents();
      // Secure runs check the partition first (not_authorized); then the forger ban.
      if (in_range && dds::MaySpeakFor(meta, c.agent_id()) &&
          !Claimed(id, meta, dds::kCommandTopic)) {
        continue;
      }
      const bool owner = in_range && dds::MaySpeakFor(meta, c.agent_id()) &&
                         roster.IsOwner(id, meta.participant());
      if (owner) roster.Heard(id, Clock::now());
      if (r == dds::Reject::kStaleTau && owner) {
        // An agent the server gave up on that answers an older step lags behind (after a
        // partition, say): wait for it again, or it would never catch up with the lock-step.
        TakeBack(id, "a late command");
      }
      if (r == dds::Reject::kNone && !dds::MaySpeakFor(meta, c.agent_id())) {
        r = dds::Reject::kNotAuthorized;
      } else if (r == dds::Reject::kNone && !owner) {
        r = dds::Reject::kNotOwner;
      } else if (r == dds::Reject::kNone && !roster.SetCommand(id, dds::ToDecision(c))) {
        r = dds::Reject::kDuplicate;
      }
      if (r != dds::Reject::kNone) {
        rejects.Count(r, dds::kCommandTopic,
                      "agent " + std::to_string(c.agent_id()) + " episode " +
                          std::to_string(c.episode()) + " tau " + std::to_string(c.tau()) +
                          " move (" + std::to_string(c.dx()) + "," + std::to_string(c.dy()) +
                          ") at episode " + std::to_string(episode) + " tau " +
                          std::to_string(tau));
        continue;
      }
      TakeBack(id, "its command");
    }
  }

  // Waits for the agents to announce themselves ready (or the join timeout). Returns the number
  // of ready agents.
  int WaitForAgents(const std::atomic<bool>& stop) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::milliseconds(options.join_timeout_ms);
    dds::Waker& waker = participant.waker();
    while (!stop.load()) {
      const std::uint64_t seen = waker.generation();
      DrainStatus();
      const int ready = roster.ready_count();
      if (ready == agents() || Clock::now() >= deadline) return ready;
      KeepAlive();
      waker.WaitUntil(seen, std::min(deadline, Clock::now() + std::chrono::milliseconds(100)));
    }
    return 0;
  }

  // Waits (until `deadline`) for options.wait_viewers tools on the forest and on every camera.
  // A camera writer's readers include its agent's own (relay, direct) when that agent is ready.
  // Returns whether they all matched.
  bool WaitForViewers(Clock::time_point deadline, const std::atomic<bool>& stop) {
    const int n = options.wait_viewers;
    if (n <= 0) return true;
    dds::Waker& waker = participant.waker();
    while (!stop.load()) {
      const std::uint64_t seen = waker.generation();
      bool all = forest_writer.matched() >= n;
      for (int k = 0; all && k < agents(); ++k) {
        const int own = step_writers.empty() && roster.ready(k) ? 1 : 0;
        all = camera_writers[static_cast<std::size_t>(k)]->matched() >= n + own;
      }
      if (all) {
        // Matched is not delivered: the episode's first forest frame, written before the
        // wait, must reach them before the first model update replaces it (depth 1).
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        return forest_writer.WaitForAcks(static_cast<int>(std::max<std::int64_t>(1, left.count())));
      }
      if (Clock::now() >= deadline) return false;
      DrainStatus();
      KeepAlive();
      waker.WaitUntil(seen, std::min(deadline, Clock::now() + std::chrono::milliseconds(100)));
    }
    return false;
  }

  // Collects this step's commands until every live agent answered or `deadline`; relays the
  // step's beacons meanwhile (--radio relay).
  // Lock-step (`lock_step`): no deadline; waits until every agent still waited for answered,
  // giving up the silent ones (time the server did not run is not their silence).
  void CollectCommands(Clock::time_point deadline, bool wait_full, bool lock_step,
                       const std::atomic<bool>& stop) {
    dds::Waker& waker = participant.waker();
    const Clock::time_point warn_at =
        Clock::now() + std::chrono::milliseconds(options.command_timeout_ms);
    bool warned = false;
    if (lock_step) stall_watch.Gap(Clock::now());
    while (!stop.load()) {
      const std::uint64_t seen = waker.generation();
      command_reader.ResetArrivals();
      if (beacon_reader) beacon_reader->ResetArrivals();
      DrainStatus();
      DrainBeacons();
      MaybeBroadcast();
      DrainCommands();
      DrainPoses();
      const Clock::time_point now = Clock::now();
      if (lock_step) {
        const Clock::duration gap = stall_watch.Gap(now);
        if (gap > Clock::duration::zero()) roster.Pause(gap);
        GiveUpSilent();
        if (!warned && now >= warn_at && roster.MissingCommands() > 0) {
          warned = true;
          WarnWaiting();
        }
      } else if (now >= deadline) {
        return;
      }
      const int missing = roster.MissingCommands();
      if (!wait_full && missing == 0) return;
      // Wake once when the missing beacons (then commands) could all be here, not once per
      // sample.
      command_reader.NotifyAfter(missing);
      Clock::time_point wake = std::min(deadline, now + std::chrono::milliseconds(100));
      if (relay) {
        const bool collecting = relay->state() == BeaconRelay::State::kCollecting;
        beacon_reader->NotifyAfter(collecting ? MissingBeacons() : 1);
        wake = std::min(wake, relay->NextWake());
      }
      KeepAlive();
      waker.WaitUntil(seen, wake);
    }
  }

  void PublishStep(const core::World& world) {
    AwaitViewerAcks();
    step_images.resize(static_cast<std::size_t>(world.num_agents()));
    for (int k = 0; k < world.num_agents(); ++k) {
      step_images[k] = dds::ToCameraImage(k, episode, tau, world.pose(k), world.Camera(k));
    }
    if (!step_writers.empty()) {
      PublishFusedStep(world);
    } else {
      for (int k = 0; k < world.num_agents(); ++k) camera_writers[k]->Write(step_images[k]);
    }
    step_sent = Clock::now();
    PublishTick(world);
  }

  // Lock-step with --wait-for-viewers: a step's images and forest frame are written with keep
  // last 1, so a viewer that has not yet taken them when the next step overwrites them misses
  // them (a recording under load drew another picture). Before the next step, waits for every
  // matched reader to acknowledge them -- a recorder then sees every step -- and says so when
  // one does not within 5 s.
  void AwaitViewerAcks() {
    if (options.wait_viewers == 0 || options.tau_period_ms > 0 || !ticking) return;
    bool acked = forest_writer.WaitForAcks(5000);
    for (auto& w : camera_writers) {
      if (w->matched() > 0) acked = w->WaitForAcks(5000) && acked;
    }
    if (!acked) {
      cli::Log(cli::LogLevel::kWarn,
               "fire_server: a viewer did not acknowledge step %lld within 5 s: it may miss it\n",
               static_cast<long long>(tau));
    }
  }

  // Lock-step: agent `id` is alive (its ready status) but a second after the step went out its
  // command is not here -- a respawned agent that joined after the step was published, or whose
  // command was refused while its id was still bound to its dead predecessor. Sends it its image
  // (fused: with the step's frame) again, at most once a second; an agent that already took the
  // step answers with its command again. Otherwise the fleet would wait for it forever.
  void ResendStep(int id) {
    const auto k = static_cast<std::size_t>(id);
    if (k >= step_images.size() || roster.has_command(id)) return;
    const Clock::time_point now = Clock::now();
    const auto second = std::chrono::milliseconds(1000);
    resent.resize(step_images.size());
    if (now - step_sent < second || now - resent[k] < second) return;
    resent[k] = now;
    if (!step_writers.empty()) {
      dds::SetStepImage(step_images[k], &step_input);
      step_writers[k]->Write(step_input);
    } else {
      camera_writers[k]->Write(step_images[k]);
    }
  }

  // Fused radio: the channel is simulated from the true positions of the agents whose radio is
  // alive -- those waited for (a given-up agent is silent on the radio too, as its beacons would
  // be in relay, until it answers a step again). Each agent gets its image and that frame in one
  // sample; the image and frame topics are written only for tools that read them.
  void PublishFusedStep(const core::World& world) {
    std::vector<msg::BeaconPosition>& frame = step_input.beacons();
    frame.clear();
    for (int k = 0; k < world.num_agents(); ++k) {
      if (!roster.alive(k)) continue;
      msg::BeaconPosition bp;
      bp.agent_id(static_cast<std::uint32_t>(k));
      bp.x(world.pose(k).x);
      bp.y(world.pose(k).y);
      frame.push_back(bp);
    }
    for (int k = 0; k < world.num_agents(); ++k) {
      const msg::CameraImage& cam = step_images[k];
      dds::SetStepImage(cam, &step_input);
      step_writers[k]->Write(step_input);
      if (camera_writers[k]->matched() > 0) camera_writers[k]->Write(cam);
    }
    if (frame_writer->matched() > 0) {
      msg::RadioFrame f;
      f.episode(episode);
      f.tau(tau);
      f.beacons(frame);
      frame_writer->Write(f);
    }
  }

  void PublishTick(const core::World& world) {
    tick.episode(episode);
    tick.t(world.t());
    tick.tau(tau);
    tick.u_limit(world.config().u_limit);
    tick.agents(world.num_agents());
    tick.healthy(world.forest().healthy());
    tick.on_fire(world.forest().on_fire());
    tick.burnt(world.forest().burnt());
    tick_writer.Write(tick);
    tick_sent = Clock::now();
    ticking = true;
  }

  // While it waits, the server says again every kServerKeepAlive that it is there -- the
  // current tick, or before the episode's first step the fire alert: the agents bind fire_server's
  // topics to this participant and take another one only after a silence (dds::SourceBinding).
  void KeepAlive() {
    const Clock::time_point now = Clock::now();
    if (ticking) {
      if (now - tick_sent < dds::kServerKeepAlive) return;
      tick_writer.Write(tick);
      // Fused radio: the agents read no tick; the fire alert (which they take, and drop as
      // known) is what keeps them bound to this server while it waits.
      if (!step_writers.empty()) alert_writer.Write(alert);
      tick_sent = now;
    } else {
      if (now - alert_sent < dds::kServerKeepAlive) return;
      alert_writer.Write(alert);
      alert_sent = now;
    }
  }

  void SaveCheckpoint(const core::World& world, std::uint64_t seed) {
    if (options.checkpoint.empty()) return;
    core::SaveCheckpointFile(options.checkpoint, core::CaptureCheckpoint(world, episode, seed));
  }

  // The world of episode `index`, fresh or from `resume`; announces the fire and the forest and
  // waits for the agents.
  core::World BeginEpisode(int index, const std::optional<core::WorldCheckpoint>& resume,
                           const std::atomic<bool>& stop, ServerEpisode* out) {
    episode = static_cast<std::uint32_t>(index);
    deviations.clear();
    const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(index);
    core::World world(options.world, seed);
    tau = 0;
    if (resume) {
      core::RestoreCheckpoint(*resume, world);
      tau = world.tau();
      out->resumed_tau = tau;
      cli::Log(cli::LogLevel::kInfo, "fire_server: episode %u resumed from %s at t %d, tau %lld\n", episode,
                   options.checkpoint.c_str(), world.t(), static_cast<long long>(tau));
      events.Emit("resumed", {{"episode", episode}, {"t", world.t()}, {"tau", tau}});
    } else {
      SaveCheckpoint(world, seed);
    }
    alert.episode(episode);
    alert.qx(world.q_fire().x);
    alert.qy(world.q_fire().y);
    alert.world(options.world_match);
    alert_writer.Write(alert);
    forest_writer.Write(dds::ToForestFrame(episode, 0, world.forest()));
    alert_sent = Clock::now();
    ticking = false;  // no tick before the first step: the world has not started

    const Clock::time_point join_start = Clock::now();
    out->joined = WaitForAgents(stop);
    if (!WaitForViewers(join_start + std::chrono::milliseconds(options.join_timeout_ms), stop)) {
      cli::Log(cli::LogLevel::kWarn,
               "fire_server: episode %u: fewer than %d viewers matched within the join timeout; "
               "starting without them\n", episode, options.wait_viewers);
    }
    out->discovery_s = SecondsSince(join_start);
    if (options.progress || out->joined < world.num_agents()) {
      cli::Log(cli::LogLevel::kInfo, "fire_server: episode %u (seed %llu): %d/%d agents ready after %.2f s\n",
                   episode, static_cast<unsigned long long>(seed), out->joined, world.num_agents(),
                   out->discovery_s);
    }
    if (tracker) {
      tracker->StartEpisode();
      for (int k = 0; k < world.num_agents(); ++k) {
        FIREFLEET_THROW_UNLESS(options.arena.CellInside(options.world.forest.height, world.pose(k)),
                               "agent ", k, " starts at (", world.pose(k).x, ", ",
                               world.pose(k).y, "), outside the arena (use --starts uniform)");
      }
    }
    return world;
  }

  // The decisions of the current step: each agent's command, or hover for the agents whose
  // command did not come by `deadline` (counted in `missed`; the silent ones are given up).
  void CollectDecisions(Clock::time_point deadline, bool wait_full, bool lock_step,
                        const std::atomic<bool>& stop, std::vector<core::Decision>* decisions,
                        std::uint32_t* missed) {
    const Clock::time_point step_start = Clock::now();
    CollectCommands(deadline, wait_full, lock_step, stop);
    if (stop.load()) return;
    int missing = 0;
    for (int k = 0; k < agents(); ++k) {
      const bool have = roster.has_command(k);
      (*decisions)[static_cast<std::size_t>(k)] = have ? roster.command(k) : core::Decision{};
      if (!have && roster.bound(k)) ++missing;
    }
    *missed += static_cast<std::uint32_t>(missing);
    Deviate(events::kCommandTimeout, missing);
    if (!lock_step) GiveUpSilent();
    if (trace) Trace(step_start, *decisions);
  }

  // Lock-step, a step past the command timeout: whom it still waits for (alive, not answered).
  void WarnWaiting() const {
    std::string ids;
    for (int k = 0; k < agents(); ++k) {
      if (roster.alive(k) && !roster.has_command(k)) ids += " " + std::to_string(k);
    }
    cli::Log(cli::LogLevel::kInfo,
             "fire_server: step %lld waits %d ms for the commands of agents%s (not silent for "
             "%d ms, so still waited for)\n",
             static_cast<long long>(tau), options.command_timeout_ms, ids.c_str(),
             options.agent_timeout_ms);
  }

  // Debugging (FIREFLEET_TRACE): the step's timing, who answered, and every agent's move.
  void Trace(Clock::time_point step_start, const std::vector<core::Decision>& decisions) const {
    std::string cmds, beacons;
    for (int k = 0; k < agents(); ++k) {
      cmds += roster.alive(k) ? (roster.has_command(k) ? 'C' : '-') : 'x';
      beacons += relay && relay->has_beacon(k) ? 'B' : '-';
    }
    cli::Log(cli::LogLevel::kInfo, "tracestep %lld %.1f ms cmds %s beacons %s\n",
                 static_cast<long long>(tau), 1e3 * SecondsSince(step_start), cmds.c_str(),
                 beacons.c_str());
    for (int k = 0; k < agents(); ++k) {
      const core::Vec2i d = core::Delta(decisions[static_cast<std::size_t>(k)].move);
      cli::Log(cli::LogLevel::kInfo, "trace %lld %d %d %d %d\n", static_cast<long long>(tau), k, d.x, d.y,
                   decisions[static_cast<std::size_t>(k)].drop ? 1 : 0);
    }
  }

  // Tracked: the cells the robots reached for `decisions` (waiting for their arrival).
  std::optional<std::vector<core::Vec2i>> TrackedCells(const core::World& world,
                                                       const std::vector<core::Decision>& decisions,
                                                       const std::atomic<bool>& stop) {
    std::vector<core::Vec2i> targets(static_cast<std::size_t>(world.num_agents()));
    for (int k = 0; k < world.num_agents(); ++k) targets[k] = world.Target(k, decisions[k]);
    tracker->BeginStep(targets);
    const bool timed_out = WaitForArrival(stop);
    if (stop.load()) return std::nullopt;
    std::vector<core::Vec2i> cells = tracker->EndStep(world.poses(), timed_out);
    if (timed_out) {
      std::string line;
      for (int k = 0; k < world.num_agents(); ++k) {
        if (cells[k] == targets[k]) continue;
        const auto& p = tracker->latest(k);
        char part[160];
        std::snprintf(part, sizeof(part), " agent %d at (%.3f, %.3f) cell (%d, %d) not in (%d, %d);",
                      k, p ? p->pose.x : 0.0, p ? p->pose.y : 0.0, cells[k].x, cells[k].y,
                      targets[k].x, targets[k].y);
        line += part;
      }
      cli::Log(cli::LogLevel::kWarn, "fire_server: step %lld ended on the arrival timeout (%.1f s):%s",
               static_cast<long long>(tau), tracker->StepTime(), line.c_str());
      Deviate(events::kLatePose, 1);
    }
    return cells;
  }

  // The end of a finished episode: the final images and tick, and the result.
  void PublishResult(int index, const ServerEpisode& out) {
    msg::EpisodeResult r;
    r.episode(episode);
    r.seed(out.result.seed);
    r.f(out.result.f);
    r.healthy(out.result.healthy);
    r.on_fire(out.result.on_fire);
    r.burnt(out.result.burnt);
    r.t_final(out.result.t_final);
    r.tau_final(out.result.tau_final);
    r.drops(out.result.drops);
    r.truncated(out.result.truncated);
    r.forest_digest(out.result.forest_digest);
    r.rejected(out.rejected);
    r.missed_commands(out.missed_commands);
    r.last(index + 1 == options.episodes);
    result_writer.Write(r);
  }

  // `resume`: the checkpoint of this episode to continue from, if any.
  ServerEpisode RunEpisode(int index, const std::atomic<bool>& stop, bool* finished,
                           const std::optional<core::WorldCheckpoint>& resume) {
    *finished = false;
    ServerEpisode out;
    core::World world = BeginEpisode(index, resume, stop, &out);
    const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(index);
    const std::uint32_t rejected_before = rejects.total();
    std::vector<core::Decision> decisions(static_cast<std::size_t>(world.num_agents()));
    const Clock::time_point start = Clock::now();
    const std::int64_t first_tau = tau;  // a resumed episode's pace counts from here
    Clock::time_point pace_start = start;
    const bool paced = options.tau_period_ms > 0;
    while (!world.Done() && !stop.load()) {
      const Clock::time_point step_start = Clock::now();
      roster.StartStep();
      if (relay) relay->StartStep(step_start);
      PublishStep(world);
      if (trace) {
        cli::Log(cli::LogLevel::kInfo, "tracepublish %lld %.2f ms\n", static_cast<long long>(tau),
                 1e3 * SecondsSince(step_start));
      }
      // Paced: the clock starts once the first step's commands are in (that step runs as in
      // lock-step), so the first deliveries after discovery or a restart do not cost the whole
      // fleet a step; from then on step tau ends at pace_start + (tau - first_tau) periods.
      const bool paced_step = paced && tau > first_tau;
      const Clock::time_point deadline =
          paced_step
              ? pace_start + std::chrono::milliseconds(options.tau_period_ms) * (tau - first_tau)
              : step_start + std::chrono::milliseconds(options.command_timeout_ms);
      CollectDecisions(deadline, paced_step, /*lock_step=*/!paced, stop, &decisions,
                       &out.missed_commands);
      if (stop.load()) break;
      if (tau == first_tau) pace_start = Clock::now();
      bool updated = false;
      if (tracker) {
        const std::optional<std::vector<core::Vec2i>> cells = TrackedCells(world, decisions, stop);
        if (!cells) break;
        updated = world.Step(decisions, *cells);
      } else {
        updated = world.Step(decisions);
      }
      tau = world.tau();
      if (updated) {
        SaveCheckpoint(world, seed);  // a completed model update survives a server crash
        forest_writer.Write(dds::ToForestFrame(episode, tau, world.forest()));
        if (options.progress && (world.t() % 10 == 0 || world.Done())) {
          cli::Log(cli::LogLevel::kInfo,
                       "fire_server: episode %u  t %4d  tau %6lld  on fire %4d  healthy %.4f  "
                       "%.0f steps/s\n",
                       episode, world.t(), static_cast<long long>(tau), world.forest().on_fire(),
                       world.forest().HealthyFraction(),
                       (tau - first_tau) / std::max(1e-9, SecondsSince(start)));
        }
      }
    }
    out.wall_s = SecondsSince(start);
    out.deviations = deviations;
    out.result = core::ResultOf(world, seed);
    out.rejected = rejects.total() - rejected_before;
    if (tracker) out.tracked = tracker->stats();
    if (!world.Done()) return out;
    *finished = true;
    PublishStep(world);  // final tick and images, so that monitors see the end state
    PublishResult(index, out);
    return out;
  }
};

FireServer::FireServer(const FireServerOptions& options) {
  options.world.Validate();
  FIREFLEET_THROW_UNLESS(options.episodes >= 1, "--episodes must be >= 1, got ", options.episodes);
  FIREFLEET_THROW_UNLESS(options.tau_period_ms >= 0, "--tau-period must be >= 0, got ",
                         options.tau_period_ms);
  FIREFLEET_THROW_UNLESS(options.command_timeout_ms >= 1, "--command-timeout must be >= 1 ms, got ",
                         options.command_timeout_ms);
  FIREFLEET_THROW_UNLESS(options.agent_timeout_ms >= 1, "--agent-timeout must be >= 1 ms, got ",
                         options.agent_timeout_ms);
  FIREFLEET_THROW_UNLESS(options.radio_wait_ms >= 0, "--radio-wait must be >= 0 ms, got ",
                         options.radio_wait_ms);
  FIREFLEET_THROW_UNLESS(options.radio == dds::Radio::kDirect ||
                             options.world.agents <= dds::kMaxRadioBeacons,
                         "--radio relay and fused carry at most ", dds::kMaxRadioBeacons, " agents, got ",
                         options.world.agents);
  if (options.tracked) options.arena.Validate(options.world.forest.height);
  FIREFLEET_THROW_UNLESS(options.join_timeout_ms >= 0, "--join-timeout must be >= 0 ms, got ",
                         options.join_timeout_ms);
  FIREFLEET_THROW_UNLESS(options.wait_viewers >= 0 && options.wait_viewers <= 1000,
                         "--wait-for-viewers must be in [0, 1000], got ", options.wait_viewers);
  FIREFLEET_THROW_UNLESS(options.world.forest.height <= dds::kMaxForestSide &&
                             options.world.forest.width <= dds::kMaxForestSide,
                         "the DDS runtime carries forests up to ", dds::kMaxForestSide, " x ",
                         dds::kMaxForestSide, ", got ", options.world.forest.height);
  impl_ = std::make_unique<Impl>(options);
}

FireServer::~FireServer() = default;

std::vector<ServerEpisode> FireServer::Run(const std::atomic<bool>& stop) {
  std::vector<ServerEpisode> done;
  const FireServerOptions& o = impl_->options;
  std::optional<core::WorldCheckpoint> resume;
  if (!o.checkpoint.empty() && std::filesystem::exists(o.checkpoint)) {
    resume = core::LoadCheckpointFile(o.checkpoint);
    FIREFLEET_THROW_UNLESS(resume->episode < static_cast<std::uint32_t>(o.episodes) &&
                               resume->seed == o.seed + resume->episode,
                           "checkpoint ", o.checkpoint, " is for episode ", resume->episode,
                           " with seed ", resume->seed, ", not part of this run (seed ", o.seed,
                           ", ", o.episodes, " episodes)");
  }
  const int first = resume ? static_cast<int>(resume->episode) : 0;
  for (int i = first; i < o.episodes && !stop.load(); ++i) {
    bool finished = false;
    ServerEpisode e = impl_->RunEpisode(i, stop, &finished, i == first ? resume : std::nullopt);
    if (!finished) break;
    done.push_back(e);
    if (i + 1 == o.episodes && !o.checkpoint.empty()) std::filesystem::remove(o.checkpoint);
  }
  // Let every reader receive the results before the participant goes away.
  impl_->result_writer.WaitForAcks(2000);
  return done;
}

std::string FireServer::RejectSummary() const { return impl_->rejects.Summary(); }

}  // namespace firefleet::fire_server
