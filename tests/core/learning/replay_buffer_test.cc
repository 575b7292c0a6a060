// The replay ring buffer: overwrite order and uniform sampling.
#include "runtime/core/learning/replay_buffer.h"

#include <gtest/gtest.h>

#include <vector>

#include "runtime/core/check.h"

namespace firefleet::learning {
namespace {

void AddNumbered(ReplayBuffer& r, int k) {
  const std::vector<float> s = {static_cast<float>(k), 0.0f};
  const std::vector<float> n = {static_cast<float>(k) + 0.5f, 1.0f};
  r.Add(s, k % 9, static_cast<float>(k), n, 0.95f);
}

TEST(ReplayBuffer, RingOverwritesTheOldest) {
  ReplayBuffer r(4, 2);
  for (int k = 0; k < 6; ++k) AddNumbered(r, k);
  EXPECT_EQ(r.size(), 4);
  EXPECT_EQ(r.added(), 6);
  EXPECT_EQ(r.head(), 2);
  // Slots 0 and 1 were overwritten by transitions 4 and 5.
  EXPECT_EQ(r.state(0)(0), 4.0f);
  EXPECT_EQ(r.state(1)(0), 5.0f);
  EXPECT_EQ(r.state(2)(0), 2.0f);
  EXPECT_EQ(r.next_state(3)(0), 3.5f);
  EXPECT_EQ(r.action(3), 3);
}

TEST(ReplayBuffer, RejectsBadInput) {
  ReplayBuffer r(4, 2);
  core::Rng rng(1);
  MatrixXf s(2, 1), n(2, 1);
  std::vector<int> a(1);
  std::vector<float> rw(1), d(1);
  EXPECT_THROW(r.Sample(rng, 1, s, n, a, rw, d), Error);
  const std::vector<float> three = {1, 2, 3};
  const std::vector<float> two = {1, 2};
  EXPECT_THROW(r.Add(three, 0, 0.0f, two, 1.0f), Error);
  EXPECT_THROW(r.Add(two, 9, 0.0f, two, 1.0f), Error);
}

// 10 stored transitions, 100,000 draws: every slot's frequency within 5% of 1/10 (the standard
// error is about 1%), and every sampled column is a consistent (s, a, r, s', d) tuple.
TEST(ReplayBuffer, SamplesUniformlyAndConsistently) {
  ReplayBuffer r(16, 2);
  for (int k = 0; k < 10; ++k) AddNumbered(r, k);
  core::Rng rng(42);
  const int batch = 100;
  MatrixXf s(2, batch), n(2, batch);
  std::vector<int> a(batch);
  std::vector<float> rw(batch), d(batch);
  std::vector<int> count(10, 0);
  for (int it = 0; it < 1000; ++it) {
    r.Sample(rng, batch, s, n, a, rw, d);
    for (int b = 0; b < batch; ++b) {
      const int k = static_cast<int>(s(0, b));
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 10);
      ASSERT_EQ(n(0, b), k + 0.5f);
      ASSERT_EQ(a[b], k % 9);
      ASSERT_EQ(rw[b], static_cast<float>(k));
      ASSERT_EQ(d[b], 0.95f);
      ++count[k];
    }
  }
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(count[k] / 100000.0, 0.1, 0.005) << "slot " << k;
}

}  // namespace
}  // namespace firefleet::learning
