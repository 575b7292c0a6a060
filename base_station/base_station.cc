#include "base_station/base_station.h"
#include "runtime/cli/log.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <tuple>
#include <utility>

#include "runtime/core/check.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/source_binding.h"
#include "runtime/dds/topics.h"
#include "runtime/events/event_log.h"

namespace firefleet::base_station {

namespace {
using dds::Clock;
using std::chrono::milliseconds;
}  // namespace

struct BaseStation::Impl {
  BaseStationOptions options;
  dds::Participant participant;
  dds::Reader<msg::RefillRequest> request_reader;
  dds::Reader<msg::EpisodeResult> result_reader;
  dds::Reader<msg::WorldTick> tick_reader;      // fire_server's keep-alive
  dds::Reader<msg::AgentStatus> status_reader;  // who speaks for each agent id
  dds::Reader<msg::Beacon> beacon_reader;       // (a live agent beacons at every step)
  // The result is accepted only from fire_server's participant (dds::SourceBinding). A
  // participant heard speaking for two agent ids (statuses, beacons, requests) is a forger, and
  // everything it sends is dropped from then on (dds::ClaimTable).
  dds::SourceBinding server{dds::kServerSilence};
  dds::ClaimTable claims;
  dds::Writer<msg::RefillGrant> grant_writer;
  dds::Writer<msg::StationInfo> info_writer;
  dds::RejectLog rejects{"base_station"};
  // Last answer per (agent, episode): repeated requests get the same answer.
  // Keyed by the requesting participant too: without DDS Security anyone can ask in agent K's
  // name, and a forger's request with a high sequence number must not make agent K's own
  // requests look stale.
  std::map<std::tuple<std::uint32_t, std::uint32_t, dds::SourceBinding::ParticipantId>,
           msg::RefillGrant>
      answered;
  int stock;
  BaseStationStats stats;
  events::EventLog events;

  explicit Impl(const BaseStationOptions& o)
      : options(o),
        participant(dds::Named(o.dds, "base_station")),
        request_reader(participant, dds::kRefillRequestTopic, dds::Guarded(dds::kRefillQos)),
        result_reader(participant, dds::kResultTopic, dds::Guarded(dds::kResultQos)),
        tick_reader(participant, dds::kTickTopic, dds::Guarded(dds::kTickQos)),
        status_reader(participant, dds::kStatusTopic, dds::Guarded(dds::kStatusQos)),
        beacon_reader(participant, dds::kBeaconTopic, dds::Guarded(dds::kBeaconQos)),
        grant_writer(participant, dds::kRefillGrantTopic, dds::kRefillQos),
        info_writer(participant, dds::kStationInfoTopic, dds::kStationInfoQos),
        stock(o.stock),
        events(o.events, "base_station") {
    // Ticks and statuses never wake the station: they are taken at its next wake-up (at least
    // every 100 ms), often enough for silences of seconds.
    tick_reader.ResetArrivals();
    status_reader.ResetArrivals();
    beacon_reader.ResetArrivals();
  }

  // Whether a sample for agent `id` (< kMaxAgents) comes from a participant that is not a
  // caught forger (one that spoke for another id).
  bool FromAgent(std::uint32_t id, const dds::SampleMeta& meta) {
    const dds::ClaimTable::Verdict claim = claims.Claim(meta.participant(), static_cast<int>(id));
    if (claim == dds::ClaimTable::Verdict::kCaught) {
      cli::Log(cli::LogLevel::kWarn, "%s", dds::ForgerBannedLine("base_station", id).c_str());
      events.Emit("banned", {{"agent", id}});
    }
    return claim == dds::ClaimTable::Verdict::kOk;
  }

  // Keep-alives, statuses and beacons: bind fire_server's participant and the agents'.
  void DrainBindings() {
    dds::SampleMeta meta;
    msg::WorldTick tick;
    while (tick_reader.Take(tick, &meta)) server.Hear(meta.participant(), Clock::now());
    msg::AgentStatus st;
    while (status_reader.Take(st, &meta)) {
      if (st.agent_id() >= static_cast<std::uint32_t>(dds::kMaxAgents)) continue;
      if (!FromAgent(st.agent_id(), meta)) {
        rejects.Count(dds::Reject::kNotOwner, dds::kStatusTopic,
                      "agent_id " + std::to_string(st.agent_id()) + " from a banned participant");
      }
    }
    msg::Beacon b;
    while (beacon_reader.Take(b, &meta)) {
      if (b.agent_id() >= static_cast<std::uint32_t>(dds::kMaxAgents)) continue;
      if (!FromAgent(b.agent_id(), meta)) {
        rejects.Count(dds::Reject::kNotOwner, dds::kBeaconTopic,
                      "agent_id " + std::to_string(b.agent_id()) + " from a banned participant");
      }
    }
  }

  void PublishInfo() {
    msg::StationInfo info;
    info.x(options.position.x);
    info.y(options.position.y);
    info.stock(stock);
    info.grants(stats.granted);
    info_writer.Write(info);
  }

  // Answers one valid request.
  void Serve(const msg::RefillRequest& req, const dds::SampleMeta& meta) {
    const auto key = std::make_tuple(req.agent_id(), req.episode(), meta.participant());
    auto it = answered.find(key);
    if (it != answered.end() && it->second.request_seq() == req.request_seq()) {
      ++stats.repeated;
      grant_writer.Write(it->second);
      return;
    }
    if (it != answered.end() && req.request_seq() < it->second.request_seq()) {
      rejects.Count(dds::Reject::kStaleTau, dds::kRefillRequestTopic,
                    "agent " + std::to_string(req.agent_id()) + " seq " +
                        std::to_string(req.request_seq()));
      return;
    }
    msg::RefillGrant g;
    g.agent_id(req.agent_id());
    g.episode(req.episode());
    g.request_seq(req.request_seq());
    g.x(options.position.x);
    g.y(options.position.y);
    if (stock != 0) {
      if (stock > 0) --stock;
      g.granted(true);
      g.amount(options.capacity);
      ++stats.granted;
    } else {
      g.granted(false);
      g.amount(0);
      ++stats.refused;
    }
    answered[key] = g;
    // The record goes first: a station killed between the two leaves a record of a grant no
    // agent received, never a grant an agent applied without a record.
    events.Emit(g.granted() ? "granted" : "refused", {{"agent", req.agent_id()},
                                                      {"episode", req.episode()},
                                                      {"seq", req.request_seq()},
                                                      {"tau", req.tau()}});
    grant_writer.Write(g);
    PublishInfo();
  }
};

BaseStation::BaseStation(const BaseStationOptions& options) {
  FIREFLEET_THROW_UNLESS(options.capacity >= 1, "--capacity must be >= 1, got ",
                         options.capacity);
  FIREFLEET_THROW_UNLESS(options.stock >= -1, "--stock must be >= -1 (-1 = unlimited), got ",
                         options.stock);
  FIREFLEET_THROW_UNLESS(dds::PositionOk(options.position.x, options.position.y),
                         "station position out of range: (", options.position.x, ", ",
                         options.position.y, ")");
  impl_ = std::make_unique<Impl>(options);
}

BaseStation::~BaseStation() = default;

std::string BaseStation::RejectSummary() const { return impl_->rejects.Summary(); }

BaseStationStats BaseStation::Run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  m.PublishInfo();
  Clock::time_point info_sent = Clock::now();
  dds::Waker& waker = m.participant.waker();
  Clock::time_point last_request = Clock::now();
  while (!stop.load()) {
    const std::uint64_t seen = waker.generation();
    m.DrainBindings();
    msg::RefillRequest req;
    dds::SampleMeta meta;
    while (m.request_reader.Take(req, &meta)) {
      dds::Reject r = dds::CheckRefillRequest(req);
      if (r == dds::Reject::kNone && !dds::MaySpeakFor(meta, req.agent_id())) {
        r = dds::Reject::kNotAuthorized;
      }
      if (r == dds::Reject::kNone && !m.FromAgent(req.agent_id(), meta)) {
        r = dds::Reject::kNotOwner;
      }
      if (r != dds::Reject::kNone) {
        m.rejects.Count(r, dds::kRefillRequestTopic, "agent " + std::to_string(req.agent_id()));
        continue;
      }
      last_request = Clock::now();
      m.Serve(req, meta);
    }
    bool last = false;
    msg::EpisodeResult res;
    while (m.result_reader.Take(res, &meta)) {
      if (m.server.Hear(meta.participant(), Clock::now()) ==
          dds::SourceBinding::Verdict::kRefused) {
        m.rejects.Count(dds::Reject::kNotOwner, dds::kResultTopic,
                        "from a participant other than fire_server's");
        continue;
      }
      last = last || res.last();
    }
    if (last) break;
    const Clock::time_point now = Clock::now();
    // The station's keep-alive: agents bind its grants to this participant.
    if (now - info_sent >= dds::kStationKeepAlive) {
      m.PublishInfo();
      info_sent = now;
    }
    if (m.options.idle_timeout_ms > 0 &&
        now - last_request > milliseconds(m.options.idle_timeout_ms)) {
      break;
    }
    waker.WaitUntil(seen, now + milliseconds(100));
  }
  m.grant_writer.WaitForAcks(500);
  m.stats.rejected = m.rejects.total();
  return m.stats;
}

}  // namespace firefleet::base_station
