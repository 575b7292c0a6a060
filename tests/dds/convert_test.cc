// Validation of received samples (runtime/dds/convert.h): what the nodes accept and reject.
#include "runtime/dds/convert.h"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <vector>

#include "runtime/core/check.h"

namespace firefleet::dds {
namespace {

msg::AgentCommand Command(std::uint32_t id, std::uint32_t episode, std::int64_t tau, int dx,
                          int dy) {
  msg::AgentCommand c;
  c.agent_id(id);
  c.episode(episode);
  c.tau(tau);
  c.dx(static_cast<std::int16_t>(dx));
  c.dy(static_cast<std::int16_t>(dy));
  return c;
}

TEST(CheckCommand, AcceptsAValidCommand) {
  EXPECT_EQ(CheckCommand(Command(3, 0, 7, -1, 1), 0, 7, 10, false), Reject::kNone);
}

TEST(CheckCommand, RejectsUnknownAgentIds) {
  EXPECT_EQ(CheckCommand(Command(10, 0, 7, 0, 0), 0, 7, 10, false), Reject::kUnknownAgent);
  EXPECT_EQ(CheckCommand(Command(0xffffffffu, 0, 7, 0, 0), 0, 7, 10, false),
            Reject::kUnknownAgent);
}

TEST(CheckCommand, RejectsOtherStepsAndEpisodes) {
  EXPECT_EQ(CheckCommand(Command(1, 0, 6, 0, 0), 0, 7, 10, false), Reject::kStaleTau);
  EXPECT_EQ(CheckCommand(Command(1, 0, 8, 0, 0), 0, 7, 10, false), Reject::kFutureTau);
  EXPECT_EQ(CheckCommand(Command(1, 1, 7, 0, 0), 0, 7, 10, false), Reject::kWrongEpisode);
}

TEST(CheckCommand, RejectsMovesOutOfRange) {
  EXPECT_EQ(CheckCommand(Command(1, 0, 7, 2, 0), 0, 7, 10, false), Reject::kBadMove);
  EXPECT_EQ(CheckCommand(Command(1, 0, 7, 0, -30000), 0, 7, 10, false), Reject::kBadMove);
}

TEST(CheckCommand, FlyingToTheStationNeedsALimitedTank) {
  msg::AgentCommand c = Command(1, 0, 7, 0, 0);
  c.to_station(true);
  EXPECT_EQ(CheckCommand(c, 0, 7, 10, false), Reject::kBadValue);
  EXPECT_EQ(CheckCommand(c, 0, 7, 10, true), Reject::kNone);
}

TEST(Command, RoundTripsEveryMove) {
  for (int i = 0; i < core::kNumMoves; ++i) {
    core::Decision d;
    d.move = static_cast<core::Move>(i);
    d.drop = i % 2 == 0;
    d.to_station = i == 3;
    const msg::AgentCommand m = ToCommand(2, 0, 5, d);
    ASSERT_EQ(CheckCommand(m, 0, 5, 4, true), Reject::kNone);
    const core::Decision back = ToDecision(m);
    EXPECT_EQ(back.move, d.move);
    EXPECT_EQ(back.drop, d.drop);
    EXPECT_EQ(back.to_station, d.to_station);
  }
}

TEST(CameraImage, RoundTripsAndRejectsBadImages) {
  core::Image image;
  for (int i = 0; i < 9; ++i) image.pixels[i] = static_cast<core::Tree>(i % 3);
  msg::CameraImage m = ToCameraImage(4, 1, 9, {12, -3}, image);
  core::Image back;
  core::Vec2i p;
  ASSERT_EQ(FromCameraImage(m, 4, 3, 3, &back, &p), Reject::kNone);
  EXPECT_EQ(p, (core::Vec2i{12, -3}));
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back.pixels[i], image.pixels[i]);

  EXPECT_EQ(FromCameraImage(m, 5, 3, 3, &back, &p), Reject::kUnknownAgent);
  EXPECT_EQ(FromCameraImage(m, 4, 5, 5, &back, &p), Reject::kBadSize);
  msg::CameraImage bad = m;
  bad.pixels()[4] = 7;
  EXPECT_EQ(FromCameraImage(bad, 4, 3, 3, &back, &p), Reject::kBadValue);
  bad = m;
  bad.pixels().resize(4);
  EXPECT_EQ(FromCameraImage(bad, 4, 3, 3, &back, &p), Reject::kBadSize);
  bad = m;
  bad.x(kMaxCoordinate + 1);
  EXPECT_EQ(FromCameraImage(bad, 4, 3, 3, &back, &p), Reject::kBadValue);
}

TEST(CheckBeacon, RejectsOwnUnknownAndFarAwayBeacons) {
  EXPECT_EQ(CheckBeacon(ToBeacon(2, 0, 3, {1, 1}), 0, 4, 1), Reject::kNone);
  EXPECT_EQ(CheckBeacon(ToBeacon(1, 0, 3, {1, 1}), 0, 4, 1), Reject::kUnknownAgent);
  EXPECT_EQ(CheckBeacon(ToBeacon(4, 0, 3, {1, 1}), 0, 4, 1), Reject::kUnknownAgent);
  EXPECT_EQ(CheckBeacon(ToBeacon(2, 1, 3, {1, 1}), 0, 4, 1), Reject::kWrongEpisode);
  EXPECT_EQ(CheckBeacon(ToBeacon(2, 0, 3, {kMaxCoordinate + 1, 1}), 0, 4, 1), Reject::kBadValue);
}

TEST(RadioFrame, EntriesBecomeBeaconsAndOversizedFramesAreRejected) {
  msg::RadioFrame f;
  f.episode(3);
  f.tau(17);
  for (std::uint32_t k : {0u, 2u, 5u}) {
    msg::BeaconPosition e;
    e.agent_id(k);
    e.x(static_cast<std::int32_t>(10 + k));
    e.y(-static_cast<std::int32_t>(k));
    f.beacons().push_back(e);
  }
  EXPECT_EQ(CheckRadioFrame(f, 6), Reject::kNone);
  const msg::Beacon b = BeaconOf(f, 1);
  EXPECT_EQ(b.agent_id(), 2u);
  EXPECT_EQ(b.episode(), 3u);
  EXPECT_EQ(b.tau(), 17);
  EXPECT_EQ(b.x(), 12);
  EXPECT_EQ(b.y(), -2);
  // Each entry still goes through CheckBeacon: agent 5 is unknown in a fleet of 4.
  EXPECT_EQ(CheckBeacon(BeaconOf(f, 2), 3, 4, 0), Reject::kUnknownAgent);
  EXPECT_EQ(CheckRadioFrame(f, 2), Reject::kBadSize);  // more beacons than agents
  f.tau(-1);
  EXPECT_EQ(CheckRadioFrame(f, 6), Reject::kBadValue);
  EXPECT_EQ(ParseRadio("relay"), Radio::kRelay);
  EXPECT_EQ(ParseRadio("direct"), Radio::kDirect);
  EXPECT_EQ(ParseRadio("fused"), Radio::kFused);
  for (const Radio r : {Radio::kDirect, Radio::kRelay, Radio::kFused}) {
    EXPECT_EQ(ParseRadio(RadioName(r)), r);
  }
  EXPECT_THROW(ParseRadio("mesh"), firefleet::Error);
}

// --radio fused: a step input splits into the image and the frame it stands for, and each half
// is checked like the sample it replaces.
TEST(StepInput, SplitsIntoTheImageAndTheFrameItCarries) {
  core::Image image;
  for (int i = 0; i < 9; ++i) image.pixels[i] = static_cast<core::Tree>((i * 2) % 3);
  std::vector<msg::BeaconPosition> frame;
  for (const auto& [id, x, y] : std::vector<std::array<int, 3>>{{0, 4, 5}, {1, 7, 2}, {3, 1, 1}}) {
    msg::BeaconPosition b;
    b.agent_id(id);
    b.x(x);
    b.y(y);
    frame.push_back(b);
  }
  const msg::CameraImage want = ToCameraImage(1, 2, 40, {7, 2}, image);
  const msg::StepInput in = ToStepInput(want, frame);
  msg::CameraImage cam;
  msg::RadioFrame f;
  SplitStepInput(msg::StepInput(in), &cam, &f);
  // The image half is exactly the camera sample the other radios send.
  EXPECT_EQ(cam.agent_id(), want.agent_id());
  EXPECT_EQ(cam.episode(), want.episode());
  EXPECT_EQ(cam.tau(), want.tau());
  EXPECT_EQ(cam.x(), want.x());
  EXPECT_EQ(cam.y(), want.y());
  EXPECT_EQ(cam.h(), want.h());
  EXPECT_EQ(cam.w(), want.w());
  EXPECT_EQ(cam.pixels(), want.pixels());
  core::Image back;
  core::Vec2i p;
  ASSERT_EQ(FromCameraImage(cam, 1, 3, 3, &back, &p), Reject::kNone);
  EXPECT_EQ(p, (core::Vec2i{7, 2}));
  EXPECT_EQ(back.pixels, image.pixels);
  // The frame half carries the step and every entry.
  EXPECT_EQ(f.episode(), 2u);
  EXPECT_EQ(f.tau(), 40);
  ASSERT_EQ(f.beacons().size(), 3u);
  EXPECT_EQ(CheckRadioFrame(f, 4), Reject::kNone);
  EXPECT_EQ(BeaconOf(f, 2).agent_id(), 3u);
  EXPECT_EQ(BeaconOf(f, 2).tau(), 40);
  EXPECT_EQ(BeaconOf(f, 1).x(), 7);
  // fire_server reuses one input for every agent of a step: a new image, the same frame.
  msg::StepInput next = in;
  SetStepImage(ToCameraImage(2, 2, 40, {4, 5}, image), &next);
  EXPECT_EQ(next.agent_id(), 2u);
  EXPECT_EQ(next.x(), 4);
  EXPECT_EQ(next.y(), 5);
  ASSERT_EQ(next.beacons().size(), 3u);
  EXPECT_EQ(next.beacons()[1].x(), 7);
  // A hostile step input: more beacons than agents, or a bad image, is refused like the
  // separate samples would be.
  EXPECT_EQ(CheckRadioFrame(f, 2), Reject::kBadSize);
  msg::StepInput bad = in;
  bad.pixels().push_back(0);
  SplitStepInput(std::move(bad), &cam, &f);
  EXPECT_NE(FromCameraImage(cam, 1, 3, 3, &back, &p), Reject::kNone);
}

TEST(CheckForestFrame, AcceptsARealFrameAndRejectsInconsistentOnes) {
  core::ForestParams params;
  params.height = 6;
  params.width = 5;
  const core::Forest forest(params, std::vector<core::Cell>{{2, 2}});
  msg::ForestFrame m = ToForestFrame(0, 0, forest);
  EXPECT_EQ(CheckForestFrame(m), Reject::kNone);
  m.width(6);
  EXPECT_EQ(CheckForestFrame(m), Reject::kBadSize);
  m = ToForestFrame(0, 0, forest);
  m.cells()[0] = 3;
  EXPECT_EQ(CheckForestFrame(m), Reject::kBadValue);
}

TEST(CheckRefill, RejectsMalformedRequestsAndOthersGrants) {
  msg::RefillRequest req;
  req.agent_id(3);
  req.request_seq(1);
  EXPECT_EQ(CheckRefillRequest(req), Reject::kNone);
  req.request_seq(0);
  EXPECT_EQ(CheckRefillRequest(req), Reject::kBadValue);
  req.request_seq(1);
  req.agent_id(kMaxAgents);
  EXPECT_EQ(CheckRefillRequest(req), Reject::kUnknownAgent);

  msg::RefillGrant g;
  g.agent_id(3);
  g.episode(0);
  g.granted(true);
  g.amount(10);
  EXPECT_EQ(CheckRefillGrant(g, 3, 0), Reject::kNone);
  EXPECT_EQ(CheckRefillGrant(g, 2, 0), Reject::kUnknownAgent);
  EXPECT_EQ(CheckRefillGrant(g, 3, 1), Reject::kWrongEpisode);
  g.amount(0);
  EXPECT_EQ(CheckRefillGrant(g, 3, 0), Reject::kBadValue);
}

TEST(RejectLog, CountsByReason) {
  RejectLog log("test");
  log.Count(Reject::kBadMove, "t", "x");
  log.Count(Reject::kBadMove, "t", "x");
  log.Count(Reject::kStaleTau, "t", "x");
  log.Count(Reject::kNone, "t", "ignored");
  EXPECT_EQ(log.total(), 3u);
  EXPECT_EQ(log.count(Reject::kBadMove), 2u);
  EXPECT_EQ(log.Summary(), "stale_tau=1 bad_move=2");
}

TEST(RejectLog, AFloodOnOneTopicDoesNotHideTheFirstRejectionsOnAnother) {
  RejectLog log("test");
  testing::internal::CaptureStderr();
  for (int i = 0; i < 20; ++i) log.Count(Reject::kNotAuthorized, "topic/a", "a");
  log.Count(Reject::kNotAuthorized, "topic/b", "b");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(log.count(Reject::kNotAuthorized), 21u);
  EXPECT_NE(err.find("rejected topic/b sample (not_authorized): b"), std::string::npos) << err;
  std::size_t a_lines = 0;
  for (std::size_t at = err.find("topic/a"); at != std::string::npos; at = err.find("topic/a", at + 1)) {
    ++a_lines;
  }
  EXPECT_EQ(a_lines, 5u);  // the first five on topic/a, then silence
}

msg::RobotPose Pose(std::uint32_t id, double x, double y) {
  msg::RobotPose m;
  m.agent_id(id);
  m.step(10);
  m.stamp_s(0.33);
  m.x(x);
  m.y(y);
  m.theta(0.5);
  m.v(0.1);
  m.omega(-1.0);
  m.odometry_m(1.5);
  m.goal_x(3);
  m.goal_y(4);
  m.has_goal(true);
  return m;
}

TEST(CheckPose, AcceptsAPoseOnTheFloor) {
  const core::robots::Arena arena;  // the Robotarium's bounds by default
  EXPECT_EQ(CheckPose(Pose(3, 0.5, -0.9), 4, arena), Reject::kNone);
  const core::robots::PeerPose p = ToPeerPose(Pose(3, 0.5, -0.9));
  EXPECT_EQ(p.id, 3);
  EXPECT_DOUBLE_EQ(p.pose.x, 0.5);
  EXPECT_EQ(p.goal_cell, (core::Vec2i{3, 4}));
  EXPECT_TRUE(p.has_goal);
}

TEST(CheckPose, RejectsPosesOutsideTheArena) {
  const core::robots::Arena arena;
  EXPECT_EQ(CheckPose(Pose(1, 1.7, 0.0), 4, arena), Reject::kOutsideArena);
  EXPECT_EQ(CheckPose(Pose(1, 0.0, -1.01), 4, arena), Reject::kOutsideArena);
  EXPECT_EQ(CheckPose(Pose(1, -1e9, 1e9), 4, arena), Reject::kOutsideArena);
}

TEST(CheckPose, RejectsNanInfinityAndImpossibleValues) {
  const core::robots::Arena arena;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  msg::RobotPose m = Pose(1, nan, 0.0);
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
  m = Pose(1, 0.0, 0.0);
  m.theta(inf);
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
  m = Pose(1, 0.0, 0.0);
  m.v(50.0);  // 250x the Robotarium's limit
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
  m = Pose(1, 0.0, 0.0);
  m.step(-3);
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
  m = Pose(1, 0.0, 0.0);
  m.odometry_m(-1.0);
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
  m = Pose(1, 0.0, 0.0);
  m.goal_x(1 << 30);
  EXPECT_EQ(CheckPose(m, 4, arena), Reject::kBadValue);
}

TEST(CheckPose, RejectsUnknownAgentIds) {
  const core::robots::Arena arena;
  EXPECT_EQ(CheckPose(Pose(4, 0.0, 0.0), 4, arena), Reject::kUnknownAgent);
  EXPECT_EQ(CheckPose(Pose(0xffffffffu, 0.0, 0.0), 4, arena), Reject::kUnknownAgent);
}

}  // namespace
}  // namespace firefleet::dds
