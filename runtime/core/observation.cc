#include "runtime/core/observation.h"

#include <cmath>
#include <numbers>

#include "runtime/core/check.h"

namespace firefleet::core {

Vec2d RotationVector(Vec2i p, Vec2d q_fire) {
  const Vec2d u = Unit(p.x - q_fire.x, p.y - q_fire.y);
  return {u.y, -u.x};
}

Vec2d WindVector(double speed, double direction_deg) {
  if (speed == 0.0) return {0.0, 0.0};
  const double theta = direction_deg * (std::numbers::pi / 180.0);
  return {speed * std::cos(theta), speed * std::sin(theta)};
}

bool MustYield(const Observation& obs) { return obs.nearest && obs.id > obs.nearest->id; }

void MakeFeatures(const Observation& obs, std::span<float> out) {
  const int n = obs.image.h * obs.image.w;
  FIREFLEET_THROW_UNLESS(static_cast<int>(out.size()) == FeatureSize(obs.image.h, obs.image.w),
                         "feature buffer has ", out.size(), " floats, expected ",
                         FeatureSize(obs.image.h, obs.image.w));
  for (int i = 0; i < n; ++i) out[i] = static_cast<float>(obs.image.pixels[i]);
  const Vec2d v = RotationVector(obs.p, obs.q_fire);
  out[n + 0] = static_cast<float>(v.x);
  out[n + 1] = static_cast<float>(v.y);
  out[n + 2] = MustYield(obs) ? 1.0f : 0.0f;
  Vec2d w{0.0, 0.0};
  if (obs.nearest) w = Unit(obs.p.x - obs.nearest->p.x, obs.p.y - obs.nearest->p.y);
  out[n + 3] = static_cast<float>(w.x);
  out[n + 4] = static_cast<float>(w.y);
}

}  // namespace firefleet::core
