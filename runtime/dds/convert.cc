#include "runtime/dds/convert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "runtime/core/check.h"

namespace firefleet::dds {

const char* RejectName(Reject r) {
  switch (r) {
    case Reject::kNone: return "none";
    case Reject::kWrongEpisode: return "wrong_episode";
    case Reject::kUnknownAgent: return "unknown_agent";
    case Reject::kStaleTau: return "stale_tau";
    case Reject::kFutureTau: return "future_tau";
    case Reject::kBadMove: return "bad_move";
    case Reject::kBadSize: return "bad_size";
    case Reject::kBadValue: return "bad_value";
    case Reject::kNotOwner: return "not_owner";
    case Reject::kDuplicate: return "duplicate";
    case Reject::kNotAuthorized: return "not_authorized";
    case Reject::kOutsideArena: return "outside_arena";
    case Reject::kCount: break;
  }
  return "?";
}

void RejectLog::Count(Reject r, const char* topic, const std::string& detail) {
  const int i = static_cast<int>(r);
  if (i <= 0 || i >= static_cast<int>(Reject::kCount)) return;
  ++total_;
  ++counts_[i];
  std::uint32_t& logged = logged_[{i, topic}];
  if (++logged <= 5) {
    std::fprintf(stderr, "%s: rejected %s sample (%s): %s%s\n", who_.c_str(), topic,
                 RejectName(r), detail.c_str(), logged == 5 ? " (further ones not logged)" : "");
  }
}

std::string RejectLog::Summary() const {
  std::ostringstream out;
  for (int i = 1; i < static_cast<int>(Reject::kCount); ++i) {
    if (counts_[i] == 0) continue;
    if (out.tellp() > 0) out << ' ';
    out << RejectName(static_cast<Reject>(i)) << '=' << counts_[i];
  }
  return out.tellp() > 0 ? out.str() : "none";
}

msg::CameraImage ToCameraImage(int agent_id, std::uint32_t episode, std::int64_t tau,
                               core::Vec2i p, const core::Image& image) {
  msg::CameraImage m;
  m.agent_id(agent_id);
  m.episode(episode);
  m.tau(tau);
  m.x(p.x);
  m.y(p.y);
  m.h(image.h);
  m.w(image.w);
  m.pixels().resize(image.h * image.w);
  for (int i = 0; i < image.h * image.w; ++i) {
    m.pixels()[i] = static_cast<std::uint8_t>(image.pixels[i]);
  }
  return m;
}

Reject FromCameraImage(const msg::CameraImage& m, int agent_id, int h, int w, core::Image* image,
                       core::Vec2i* p) {
  if (static_cast<int>(m.agent_id()) != agent_id) return Reject::kUnknownAgent;
  if (m.h() != h || m.w() != w || static_cast<int>(m.pixels().size()) != h * w) {
    return Reject::kBadSize;
  }
  if (!PositionOk(m.x(), m.y())) return Reject::kBadValue;
  for (std::uint8_t code : m.pixels()) {
    if (code > 2) return Reject::kBadValue;
  }
  image->h = h;
  image->w = w;
  image->pixels.fill(core::Tree::kHealthy);
  for (int i = 0; i < h * w; ++i) image->pixels[i] = static_cast<core::Tree>(m.pixels()[i]);
  *p = {m.x(), m.y()};
  return Reject::kNone;
}

msg::AgentCommand ToCommand(int agent_id, std::uint32_t episode, std::int64_t tau,
                            const core::Decision& d) {
  msg::AgentCommand m;
  m.agent_id(agent_id);
  m.episode(episode);
  m.tau(tau);
  const core::Vec2i delta = core::Delta(d.move);
  m.dx(static_cast<std::int16_t>(delta.x));
  m.dy(static_cast<std::int16_t>(delta.y));
  m.drop(d.drop);
  m.to_station(d.to_station);
  return m;
}

Reject CheckCommand(const msg::AgentCommand& m, std::uint32_t episode, std::int64_t tau,
                    int agents, bool limited_capacity) {
  if (m.agent_id() >= static_cast<std::uint32_t>(agents)) return Reject::kUnknownAgent;
  if (m.episode() != episode) return Reject::kWrongEpisode;
  if (m.tau() < tau) return Reject::kStaleTau;
  if (m.tau() > tau) return Reject::kFutureTau;
  if (m.dx() < -1 || m.dx() > 1 || m.dy() < -1 || m.dy() > 1) return Reject::kBadMove;
  if (m.to_station() && !limited_capacity) return Reject::kBadValue;
  return Reject::kNone;
}

core::Decision ToDecision(const msg::AgentCommand& m) {
  core::Decision d;
  d.move = core::MoveFromDelta(m.dx(), m.dy());
  d.drop = m.drop();
  d.to_station = m.to_station();
  return d;
}

msg::Beacon ToBeacon(int agent_id, std::uint32_t episode, std::int64_t tau, core::Vec2i p) {
  msg::Beacon m;
  m.agent_id(agent_id);
  m.episode(episode);
  m.tau(tau);
  m.x(p.x);
  m.y(p.y);
  return m;
}

Reject CheckBeacon(const msg::Beacon& m, std::uint32_t episode, int agents, int self) {
  if (m.agent_id() >= static_cast<std::uint32_t>(agents) ||
      m.agent_id() == static_cast<std::uint32_t>(self)) {
    return Reject::kUnknownAgent;
  }
  if (m.episode() != episode) return Reject::kWrongEpisode;
  if (m.tau() < 0) return Reject::kBadValue;
  if (!PositionOk(m.x(), m.y())) return Reject::kBadValue;
  return Reject::kNone;
}

const char* RadioName(Radio r) {
  switch (r) {
    case Radio::kDirect: return "direct";
    case Radio::kRelay: return "relay";
    case Radio::kFused: return "fused";
  }
  return "?";
}

Radio ParseRadio(const std::string& name) {
  if (name == "direct") return Radio::kDirect;
  if (name == "relay") return Radio::kRelay;
  if (name == "fused") return Radio::kFused;
  FIREFLEET_THROW("--radio must be direct, relay or fused, got '", name, "'");
}

Reject CheckRadioFrame(const msg::RadioFrame& m, int agents) {
  if (m.tau() < 0) return Reject::kBadValue;
  if (m.beacons().size() > static_cast<std::size_t>(std::min(agents, kMaxRadioBeacons))) {
    return Reject::kBadSize;
  }
  return Reject::kNone;
}

msg::Beacon BeaconOf(const msg::RadioFrame& m, std::size_t i) {
  const msg::BeaconPosition& e = m.beacons()[i];
  msg::Beacon b;
  b.agent_id(e.agent_id());
  b.episode(m.episode());
  b.tau(m.tau());
  b.x(e.x());
  b.y(e.y());
  return b;
}

namespace {
// The camera fields, which CameraImage and StepInput share by name, from `a` to `b`.
template <typename From, typename To>
void CopyCameraFields(const From& a, To* b) {
  b->agent_id(a.agent_id());
  b->episode(a.episode());
  b->tau(a.tau());
  b->x(a.x());
  b->y(a.y());
  b->h(a.h());
  b->w(a.w());
  b->pixels(a.pixels());
}
}  // namespace

void SetStepImage(const msg::CameraImage& image, msg::StepInput* m) { CopyCameraFields(image, m); }

msg::StepInput ToStepInput(const msg::CameraImage& image,
                           const std::vector<msg::BeaconPosition>& frame) {
  msg::StepInput m;
  SetStepImage(image, &m);
  m.beacons(frame);
  return m;
}

void SplitStepInput(msg::StepInput&& m, msg::CameraImage* image, msg::RadioFrame* frame) {
  CopyCameraFields(m, image);
  frame->episode(m.episode());
  frame->tau(m.tau());
  frame->beacons(std::move(m.beacons()));
}

msg::ForestFrame ToForestFrame(std::uint32_t episode, std::int64_t tau, const core::Forest& f) {
  msg::ForestFrame m;
  m.episode(episode);
  m.t(f.t());
  m.tau(tau);
  m.height(static_cast<std::uint16_t>(f.height()));
  m.width(static_cast<std::uint16_t>(f.width()));
  m.cells().resize(f.size());
  for (int i = 0; i < f.size(); ++i) m.cells()[i] = static_cast<std::uint8_t>(f.cells()[i]);
  return m;
}

Reject CheckForestFrame(const msg::ForestFrame& m) {
  if (m.height() < 1 || m.height() > kMaxForestSide || m.width() < 1 ||
      m.width() > kMaxForestSide ||
      m.cells().size() != static_cast<size_t>(m.height()) * m.width()) {
    return Reject::kBadSize;
  }
  for (std::uint8_t code : m.cells()) {
    if (code > 2) return Reject::kBadValue;
  }
  return Reject::kNone;
}

Reject CheckRefillRequest(const msg::RefillRequest& m) {
  if (m.agent_id() >= static_cast<std::uint32_t>(kMaxAgents)) return Reject::kUnknownAgent;
  if (m.request_seq() == 0) return Reject::kBadValue;
  if (m.tau() < 0) return Reject::kBadValue;
  return Reject::kNone;
}

Reject CheckRefillGrant(const msg::RefillGrant& m, int agent_id, std::uint32_t episode) {
  if (m.agent_id() != static_cast<std::uint32_t>(agent_id)) return Reject::kUnknownAgent;
  if (m.episode() != episode) return Reject::kWrongEpisode;
  if (m.granted() && m.amount() <= 0) return Reject::kBadValue;
  if (!PositionOk(m.x(), m.y())) return Reject::kBadValue;
  return Reject::kNone;
}

Reject CheckFireAlert(const msg::FireAlert& m) {
  if (!std::isfinite(m.qx()) || !std::isfinite(m.qy()) || std::abs(m.qx()) > kMaxCoordinate ||
      std::abs(m.qy()) > kMaxCoordinate) {
    return Reject::kBadValue;
  }
  if (m.world().size() > 512) return Reject::kBadValue;  // the IDL bound
  return Reject::kNone;
}

Reject CheckPose(const msg::RobotPose& m, int agents, const core::robots::Arena& arena) {
  if (m.agent_id() >= static_cast<std::uint32_t>(agents)) return Reject::kUnknownAgent;
  for (const double d : {m.stamp_s(), m.x(), m.y(), m.theta(), m.v(), m.omega(), m.odometry_m(),
                         m.from_x(), m.from_y()}) {
    if (!std::isfinite(d)) return Reject::kBadValue;
  }
  if (m.has_from() && (m.from_x() < arena.x_min || m.from_x() > arena.x_max ||
                       m.from_y() < arena.y_min || m.from_y() > arena.y_max)) {
    return Reject::kOutsideArena;
  }
  // A robot cannot report more than 10x its limits (a broken driver or a forged sample).
  if (m.step() < 0 || m.stamp_s() < 0.0 || m.odometry_m() < 0.0 || m.odometry_m() > 1e7 ||
      std::abs(m.theta()) > 1e3 || std::abs(m.v()) > 10.0 * arena.vehicle.max_linear_mps ||
      std::abs(m.omega()) > 10.0 * arena.vehicle.max_angular_radps || m.tau() < -1) {
    return Reject::kBadValue;
  }
  if (m.has_goal() && !PositionOk(m.goal_x(), m.goal_y())) return Reject::kBadValue;
  if (m.x() < arena.x_min || m.x() > arena.x_max || m.y() < arena.y_min || m.y() > arena.y_max) {
    return Reject::kOutsideArena;
  }
  return Reject::kNone;
}

Reject CheckPose(const msg::RobotPose& m, const SampleMeta& meta, int agents,
                 const core::robots::Arena& arena) {
  const Reject r = CheckPose(m, agents, arena);
  if (r != Reject::kNone) return r;
  return MaySpeakFor(meta, m.agent_id()) ? Reject::kNone : Reject::kNotAuthorized;
}

core::robots::PeerPose ToPeerPose(const msg::RobotPose& m) {
  core::robots::PeerPose p;
  p.id = static_cast<int>(m.agent_id());
  p.pose = {m.x(), m.y(), m.theta()};
  p.goal_cell = {m.goal_x(), m.goal_y()};
  p.has_goal = m.has_goal();
  p.from = {m.from_x(), m.from_y()};
  p.has_from = m.has_from();
  return p;
}

}  // namespace firefleet::dds
