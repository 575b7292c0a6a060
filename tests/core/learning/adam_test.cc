// Adam on a convex problem, and its first step against the closed form.
#include "runtime/core/learning/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace firefleet::learning {
namespace {

// The first Adam step moves every parameter by exactly lr * sign(g) (bias-corrected moments).
TEST(Adam, FirstStepIsLearningRateTimesSign) {
  Adam adam(3, AdamOptions{.learning_rate = 0.1f});
  std::vector<float> p = {1.0f, 1.0f, 1.0f};
  const std::vector<float> g = {2.0f, -0.5f, 1e-3f};
  adam.Step(p, g);
  EXPECT_NEAR(p[0], 0.9f, 1e-5);
  EXPECT_NEAR(p[1], 1.1f, 1e-5);
  EXPECT_NEAR(p[2], 0.9f, 1e-4);
  EXPECT_EQ(adam.steps(), 1);
}

// f(x) = sum_i c_i (x_i - t_i)^2 with condition number 100: Adam reaches the minimum.
TEST(Adam, MinimisesAnIllConditionedQuadratic) {
  const std::vector<float> c = {1.0f, 10.0f, 100.0f, 0.5f};
  const std::vector<float> t = {3.0f, -2.0f, 0.5f, 1.0f};
  std::vector<float> x(4, 0.0f);
  std::vector<float> g(4);
  Adam adam(4, AdamOptions{.learning_rate = 0.05f});
  for (int it = 0; it < 3000; ++it) {
    for (int i = 0; i < 4; ++i) g[i] = 2.0f * c[i] * (x[i] - t[i]);
    adam.Step(x, g);
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(x[i], t[i], 1e-2) << "coordinate " << i;
}

}  // namespace
}  // namespace firefleet::learning
