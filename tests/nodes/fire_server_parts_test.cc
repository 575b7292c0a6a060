// fire_server's DDS-free parts: the agent roster (one admission rule) and the beacon relay's
// state machine.
#include <gtest/gtest.h>

#include <chrono>

#include "fire_server/beacon_relay.h"
#include "fire_server/roster.h"
#include "runtime/dds/stall_watch.h"

namespace firefleet::fire_server {
namespace {

using Clock = AgentRoster::Clock;
using std::chrono::milliseconds;
const Clock::time_point t0 = Clock::time_point{} + std::chrono::hours(1);

AgentRoster::ParticipantId P(std::uint8_t n) {
  AgentRoster::ParticipantId p{};
  p[0] = n;
  return p;
}

TEST(AgentRoster, TheFirstAnnouncerOwnsTheIdAndOthersAreRefused) {
  AgentRoster r(3, milliseconds(3000));
  EXPECT_FALSE(r.IsOwner(0, P(1)));  // nobody owns an unannounced id
  const auto a = r.OnStatus(0, P(1), true, t0);
  EXPECT_TRUE(a.accepted);
  EXPECT_FALSE(a.rejoined);
  EXPECT_TRUE(r.IsOwner(0, P(1)));
  EXPECT_TRUE(r.alive(0));
  const auto forged = r.OnStatus(0, P(2), true, t0);
  EXPECT_FALSE(forged.accepted);
  EXPECT_TRUE(r.IsOwner(0, P(1)));
  EXPECT_FALSE(r.IsOwner(0, P(2)));
}

TEST(AgentRoster, ASilentOwnerIsGivenUpAndARestartedAgentTakesTheIdOver) {
  AgentRoster r(2, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  r.OnStatus(1, P(5), true, t0);
  r.StartStep();
  ASSERT_TRUE(r.SetCommand(1, core::Decision{}));
  EXPECT_EQ(r.MissingCommands(), 1);
  // Agent 0 is silent past the timeout; agent 1 answered this step, so it is kept.
  const std::vector<int> gone = r.GiveUpSilent(t0 + milliseconds(3001), milliseconds(3000));
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0], 0);
  EXPECT_FALSE(r.alive(0));
  EXPECT_EQ(r.MissingCommands(), 0);  // no longer waited for
  // A new participant announces id 0: it takes it over and is waited for again.
  const auto back = r.OnStatus(0, P(9), true, t0 + milliseconds(3100));
  EXPECT_TRUE(back.accepted);
  EXPECT_TRUE(back.rejoined);
  EXPECT_TRUE(back.taken_back);
  EXPECT_TRUE(r.IsOwner(0, P(9)));
  EXPECT_FALSE(r.IsOwner(0, P(1)));
  EXPECT_TRUE(r.alive(0));
}

// The server stopped for 5 s (SIGSTOP) heard nobody meanwhile: that time is not the agents'
// silence, so on waking nobody is given up; silence after the pause still counts.
TEST(AgentRoster, TheServersOwnPauseIsNotTheAgentsSilence) {
  AgentRoster r(1, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  r.StartStep();
  r.Pause(milliseconds(5000));
  EXPECT_TRUE(r.GiveUpSilent(t0 + milliseconds(5100), milliseconds(3000)).empty());
  EXPECT_TRUE(r.alive(0));
  EXPECT_EQ(r.GiveUpSilent(t0 + milliseconds(8100), milliseconds(3000)), std::vector<int>{0});
}

TEST(StallWatch, OnlyTheTimeBeyondTheLoopsPeriodIsAGap) {
  dds::StallWatch w(milliseconds(300));
  EXPECT_EQ(w.Gap(t0), dds::StallWatch::Clock::duration::zero());  // the first call
  EXPECT_EQ(w.Gap(t0 + milliseconds(100)), dds::StallWatch::Clock::duration::zero());
  EXPECT_EQ(w.Gap(t0 + milliseconds(3400)), milliseconds(3000));  // stopped for about 3 s
  EXPECT_EQ(w.Gap(t0 + milliseconds(3500)), dds::StallWatch::Clock::duration::zero());
}

TEST(AgentRoster, TheOwnerHeardAgainIsTakenBackOnce) {
  AgentRoster r(1, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  r.GiveUpSilent(t0 + milliseconds(10), milliseconds(5));
  EXPECT_FALSE(r.alive(0));
  EXPECT_TRUE(r.TakeBack(0, t0 + milliseconds(20)));
  EXPECT_FALSE(r.TakeBack(0, t0 + milliseconds(21)));  // already waited for
  EXPECT_TRUE(r.alive(0));
}

TEST(AgentRoster, AnAgentThatTalksButNeverAnswersIsGivenUpAndItsStatusDoesNotBringItBack) {
  AgentRoster r(2, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  r.OnStatus(1, P(2), true, t0);
  // Agent 0 keeps sending its status (it hears nothing, so it says "ready" every second) but
  // answers no step; agent 1 answers every step.
  Clock::time_point now = t0;
  for (int step = 0; step < 5; ++step) {
    now += milliseconds(1000);
    r.StartStep();
    r.OnStatus(0, P(1), true, now);
    ASSERT_TRUE(r.SetCommand(1, core::Decision{}));
    r.TakeBack(1, now);
    const std::vector<int> gone = r.GiveUpSilent(now, milliseconds(3000));
    if (step < 3) {
      EXPECT_TRUE(gone.empty()) << step;
    } else if (step == 3) {
      EXPECT_EQ(gone, std::vector<int>{0});
    }
  }
  EXPECT_FALSE(r.alive(0));
  EXPECT_TRUE(r.alive(1));
  EXPECT_TRUE(r.IsOwner(0, P(1)));  // still its owner: a command brings it back
  r.StartStep();
  EXPECT_EQ(r.MissingCommands(), 1);
  EXPECT_TRUE(r.TakeBack(0, now));
  EXPECT_EQ(r.MissingCommands(), 2);
}

TEST(AgentRoster, AForgerCannotTakeTheIdOfAGivenUpOwnerThatStillTalks) {
  AgentRoster r(1, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  // The owner falls behind (a loaded machine): given up, but its beacons still come.
  ASSERT_EQ(r.GiveUpSilent(t0 + milliseconds(3500), milliseconds(3000)).size(), 1u);
  r.Heard(0, t0 + milliseconds(3600));
  EXPECT_FALSE(r.OnStatus(0, P(66), true, t0 + milliseconds(5000)).accepted);
  EXPECT_TRUE(r.IsOwner(0, P(1)));
  // Only after the owner has sent nothing for the silence may a new participant take over.
  EXPECT_TRUE(r.OnStatus(0, P(66), true, t0 + milliseconds(6700)).accepted);
  EXPECT_TRUE(r.IsOwner(0, P(66)));
}

TEST(AgentRoster, ReadinessCountsAndNotReadyIsNotWaitedFor) {
  AgentRoster r(3, milliseconds(3000));
  r.OnStatus(0, P(1), false, t0);
  EXPECT_EQ(r.ready_count(), 0);
  EXPECT_FALSE(r.alive(0));
  r.OnStatus(0, P(1), true, t0);
  r.OnStatus(2, P(3), true, t0);
  EXPECT_EQ(r.ready_count(), 2);
  EXPECT_EQ(r.MissingCommands(), 2);
}

TEST(AgentRoster, ASecondCommandInAStepIsADuplicate) {
  AgentRoster r(1, milliseconds(3000));
  r.OnStatus(0, P(1), true, t0);
  r.StartStep();
  core::Decision first;
  first.move = core::Move::kUp;
  EXPECT_TRUE(r.SetCommand(0, first));
  EXPECT_FALSE(r.SetCommand(0, core::Decision{}));
  EXPECT_EQ(r.command(0).move, core::Move::kUp);
  r.StartStep();
  EXPECT_FALSE(r.has_command(0));
}

TEST(BeaconRelay, BroadcastsOnceEveryLiveBeaconIsInOrTheWaitEnds) {
  BeaconRelay relay(3, milliseconds(400));
  relay.StartStep(t0);
  EXPECT_FALSE(relay.Due(t0, 3));
  EXPECT_EQ(relay.NextWake(), t0 + milliseconds(400));
  EXPECT_TRUE(relay.OnBeacon(2, {5, 5}, false));
  EXPECT_TRUE(relay.OnBeacon(0, {1, 1}, false));
  EXPECT_FALSE(relay.Due(t0 + milliseconds(10), 1));
  EXPECT_TRUE(relay.Due(t0 + milliseconds(400), 1));  // the radio wait is over
  EXPECT_TRUE(relay.Due(t0 + milliseconds(10), 0));   // or every live one is in
  const std::vector<core::Beacon>& f = relay.Frame();
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].id, 0);  // id order
  EXPECT_EQ(f[1].id, 2);
  relay.Sent(t0 + milliseconds(10));
  EXPECT_EQ(relay.state(), BeaconRelay::State::kSent);
  EXPECT_FALSE(relay.Due(t0 + milliseconds(500), 0));
  EXPECT_EQ(relay.NextWake(), Clock::time_point::max());
}

TEST(BeaconRelay, ALateOrRepeatedBeaconMakesTheFrameGoOutAgain) {
  BeaconRelay relay(3, milliseconds(400));
  relay.StartStep(t0);
  relay.OnBeacon(0, {1, 1}, false);
  relay.Sent(t0 + milliseconds(400));
  // A late beacon: the frame goes out again with it, 10 ms after the last one at the earliest.
  EXPECT_TRUE(relay.OnBeacon(1, {2, 2}, false));
  EXPECT_EQ(relay.state(), BeaconRelay::State::kStale);
  EXPECT_FALSE(relay.Due(t0 + milliseconds(405), 0));
  EXPECT_TRUE(relay.Due(t0 + milliseconds(410), 0));
  EXPECT_EQ(relay.NextWake(), t0 + milliseconds(410));
  EXPECT_EQ(relay.Frame().size(), 2u);
  relay.Sent(t0 + milliseconds(410));
  // A repeat from an agent that already answered the step does not; one still waiting does.
  EXPECT_FALSE(relay.OnBeacon(1, {2, 2}, /*answered=*/true));
  EXPECT_EQ(relay.state(), BeaconRelay::State::kSent);
  EXPECT_FALSE(relay.OnBeacon(0, {1, 1}, /*answered=*/false));
  EXPECT_EQ(relay.state(), BeaconRelay::State::kStale);
  // A new step starts clean.
  relay.StartStep(t0 + milliseconds(500));
  EXPECT_EQ(relay.state(), BeaconRelay::State::kCollecting);
  EXPECT_FALSE(relay.has_beacon(0));
  EXPECT_TRUE(relay.Frame().empty());
}

TEST(BeaconRelay, ARepeatBeforeTheFrameChangesNothing) {
  BeaconRelay relay(2, milliseconds(400));
  relay.StartStep(t0);
  EXPECT_TRUE(relay.OnBeacon(1, {3, 3}, false));
  EXPECT_FALSE(relay.OnBeacon(1, {9, 9}, false));  // the first one of the step counts
  EXPECT_EQ(relay.state(), BeaconRelay::State::kCollecting);
  EXPECT_EQ(relay.Frame()[0].p, (core::Vec2i{3, 3}));
}

}  // namespace
}  // namespace firefleet::fire_server
