// dds::Binding and its uses, SourceBinding and ClaimTable: who may publish a topic one node
// writes, and who is a caught forger. Header-only and DDS-free.
#include <gtest/gtest.h>

#include <chrono>

#include "runtime/dds/source_binding.h"

namespace firefleet::dds {
namespace {

using Clock = SourceBinding::Clock;
using std::chrono::milliseconds;
using V = SourceBinding::Verdict;
const Clock::time_point t0 = Clock::time_point{} + std::chrono::hours(1);

SourceBinding::ParticipantId P(std::uint8_t n) {
  SourceBinding::ParticipantId p{};
  p[11] = n;
  return p;
}

TEST(SourceBinding, BindsTheFirstSpeakerAndRefusesOthersWhileItTalks) {
  SourceBinding b(milliseconds(3000));
  EXPECT_FALSE(b.bound());
  EXPECT_EQ(b.Hear(P(1), t0), V::kBound);
  EXPECT_EQ(b.Hear(P(2), t0 + milliseconds(100)), V::kRefused);
  // The owner keeps talking every 2.9 s: a rogue never gets in.
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(b.Hear(P(1), t0 + milliseconds(2900 * i)), V::kAccepted);
    EXPECT_EQ(b.Hear(P(2), t0 + milliseconds(2900 * i + 2000)), V::kRefused);
  }
  EXPECT_EQ(b.owner(), P(1));
}

TEST(SourceBinding, ARestartedNodeIsTakenAfterTheOldOnesSilence) {
  SourceBinding b(milliseconds(3000));
  b.Hear(P(1), t0);
  EXPECT_EQ(b.Hear(P(7), t0 + milliseconds(2999)), V::kRefused);
  EXPECT_EQ(b.Hear(P(7), t0 + milliseconds(3001)), V::kRebound);
  EXPECT_EQ(b.owner(), P(7));
  // Now the old participant is the stranger.
  EXPECT_EQ(b.Hear(P(1), t0 + milliseconds(3100)), V::kRefused);
  EXPECT_TRUE(SourceBinding::Accepted(V::kRebound));
  EXPECT_FALSE(SourceBinding::Accepted(V::kRefused));
}

TEST(Binding, OpenSaysWhenTheNextSpeakerWouldBeBound) {
  SourceBinding b(milliseconds(3000));
  EXPECT_TRUE(b.Open(t0));
  b.Hear(P(1), t0);
  EXPECT_FALSE(b.Open(t0 + milliseconds(3000)));
  EXPECT_TRUE(b.Open(t0 + milliseconds(3001)));
  // The owner itself heard after its silence: still the owner, and closed again.
  EXPECT_EQ(b.Hear(P(1), t0 + milliseconds(3001)), V::kAccepted);
  EXPECT_FALSE(b.Open(t0 + milliseconds(3002)));
}

TEST(Binding, AForeverBindingNeverPassesOn) {
  Binding<int> b = Binding<int>::Forever();
  EXPECT_EQ(b.Hear(4, t0), Binding<int>::Verdict::kBound);
  EXPECT_EQ(b.Hear(5, t0 + std::chrono::hours(1000)), Binding<int>::Verdict::kRefused);
  EXPECT_FALSE(b.Open(t0 + std::chrono::hours(1000)));
  EXPECT_EQ(b.owner(), 4);
}

TEST(ClaimTable, AParticipantSpeakingForASecondIdIsBannedForGood) {
  ClaimTable c;
  EXPECT_EQ(c.Claim(P(1), 3), ClaimTable::Verdict::kOk);
  EXPECT_EQ(c.Claim(P(1), 3), ClaimTable::Verdict::kOk);  // the same id again
  EXPECT_EQ(c.Claim(P(2), 0), ClaimTable::Verdict::kOk);
  EXPECT_EQ(c.Claim(P(1), 0), ClaimTable::Verdict::kCaught);
  EXPECT_EQ(c.Claim(P(1), 3), ClaimTable::Verdict::kBanned);  // even for its first id
  EXPECT_EQ(c.Claim(P(1), 0), ClaimTable::Verdict::kBanned);
  EXPECT_TRUE(c.banned(P(1)));
  EXPECT_FALSE(c.banned(P(2)));
  EXPECT_EQ(c.banned_count(), 1);
  // A restarted agent is a new participant with the old id: fine.
  EXPECT_EQ(c.Claim(P(9), 3), ClaimTable::Verdict::kOk);
}

TEST(ForgerBannedLine, IsTheOneWarningEveryNodeLogs) {
  EXPECT_EQ(ForgerBannedLine("uav_agent 3", 7),
            "uav_agent 3: a participant spoke for agent 7 after speaking for another agent: a "
            "forger; everything it sends is dropped from now on\n");
}

TEST(OwnerBindings, EachOwnerIsBoundApartAndAgentTopicsAreOpen) {
  using O = OwnerBindings::Owner;
  OwnerBindings o(milliseconds(1000), milliseconds(10000));
  EXPECT_FALSE(o.bound(O::kFireServer));
  // fire_server's participant is heard first on its topics, the station's on its own.
  EXPECT_TRUE(o.Accept(O::kFireServer, P(1), t0));
  EXPECT_TRUE(o.bound(O::kFireServer));
  EXPECT_FALSE(o.bound(O::kBaseStation));
  EXPECT_TRUE(o.Accept(O::kBaseStation, P(2), t0));
  // A rogue on either: refused; the station may not speak for fire_server either.
  EXPECT_FALSE(o.Accept(O::kFireServer, P(9), t0 + milliseconds(10)));
  EXPECT_FALSE(o.Accept(O::kBaseStation, P(9), t0 + milliseconds(10)));
  EXPECT_FALSE(o.Accept(O::kFireServer, P(2), t0 + milliseconds(20)));
  // Agents' topics are written by many participants: not bound here.
  EXPECT_TRUE(o.Accept(O::kNone, P(9), t0 + milliseconds(30)));
  EXPECT_EQ(o.refused(), 3);
  // fire_server silent for 1 s (a restart): its new participant takes the topics; the station,
  // with its 10 s silence, is still bound.
  EXPECT_TRUE(o.Accept(O::kFireServer, P(3), t0 + milliseconds(1100)));
  EXPECT_FALSE(o.Accept(O::kBaseStation, P(3), t0 + milliseconds(1100)));
  EXPECT_FALSE(o.Accept(O::kFireServer, P(1), t0 + milliseconds(1200)));
  EXPECT_EQ(o.refused(), 5);
}

}  // namespace
}  // namespace firefleet::dds
