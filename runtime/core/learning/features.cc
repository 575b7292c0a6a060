#include "runtime/core/learning/features.h"

#include <algorithm>
#include <cmath>

#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"

namespace firefleet::learning {

namespace {
constexpr core::EnumName<FeatureLayout> kLayouts[] = {{FeatureLayout::kPaper, "paper"},
                                                      {FeatureLayout::kExtended, "extended"},
                                                      {FeatureLayout::kExtendedTank, "extended-tank"},
                                                      {FeatureLayout::kExtendedWind, "extended-wind"}};
}  // namespace

const char* FeatureLayoutName(FeatureLayout layout) {
  return core::NameOf<FeatureLayout>(kLayouts, layout);
}

FeatureLayout ParseFeatureLayout(const std::string& name) {
  return core::ParseName<FeatureLayout>(kLayouts, name, "feature layout");
}

bool IsKnownFeatureLayout(std::uint32_t id) {
  return id == static_cast<std::uint32_t>(FeatureLayout::kPaper) ||
         id == static_cast<std::uint32_t>(FeatureLayout::kExtended) ||
         id == static_cast<std::uint32_t>(FeatureLayout::kExtendedTank) ||
         id == static_cast<std::uint32_t>(FeatureLayout::kExtendedWind);
}

int FeatureSize(FeatureLayout layout, int camera_h, int camera_w) {
  switch (layout) {
    case FeatureLayout::kPaper: return core::FeatureSize(camera_h, camera_w);
    case FeatureLayout::kExtended: return 2 * camera_h * camera_w + 17;
    case FeatureLayout::kExtendedTank: return 2 * camera_h * camera_w + 19;
    case FeatureLayout::kExtendedWind: return 2 * camera_h * camera_w + 19;
  }
  return 0;
}

void WriteFeatures(FeatureLayout layout, const core::Observation& obs, std::span<float> out) {
  const int h = obs.image.h;
  const int w = obs.image.w;
  FIREFLEET_THROW_UNLESS(static_cast<int>(out.size()) == FeatureSize(layout, h, w),
                         "feature buffer has ", out.size(), " floats, layout ",
                         FeatureLayoutName(layout), " needs ", FeatureSize(layout, h, w));
  if (layout == FeatureLayout::kPaper) {
    core::MakeFeatures(obs, out);
    return;
  }
  const int n = h * w;
  for (int i = 0; i < n; ++i) {
    out[i] = obs.image.pixels[i] == core::Tree::kOnFire ? 1.0f : 0.0f;
    out[n + i] = obs.image.pixels[i] == core::Tree::kBurnt ? 1.0f : 0.0f;
  }
  int k = 2 * n;
  const core::Vec2d v = core::RotationVector(obs.p, obs.q_fire);
  out[k++] = static_cast<float>(v.x);
  out[k++] = static_cast<float>(v.y);
  out[k++] = core::MustYield(obs) ? 1.0f : 0.0f;
  core::Vec2d u{0.0, 0.0};
  float djx = 0.0f;
  float djy = 0.0f;
  if (obs.nearest) {
    u = core::Unit(obs.p.x - obs.nearest->p.x, obs.p.y - obs.nearest->p.y);
    djx = std::clamp((obs.nearest->p.x - obs.p.x) / 2.0f, -1.0f, 1.0f);
    djy = std::clamp((obs.nearest->p.y - obs.p.y) / 2.0f, -1.0f, 1.0f);
  }
  out[k++] = static_cast<float>(u.x);
  out[k++] = static_cast<float>(u.y);
  out[k++] = djx;
  out[k++] = djy;
  out[k++] = static_cast<float>(std::hypot(obs.p.x - obs.q_fire.x, obs.p.y - obs.q_fire.y) / 25.0);
  const int heuristic = core::Index(core::HeuristicMove(obs));
  for (int m = 0; m < core::kNumMoves; ++m) out[k++] = m == heuristic ? 1.0f : 0.0f;
  if (layout == FeatureLayout::kExtendedTank) {
    const bool limited = obs.capacity > 0 && obs.tank >= 0;
    out[k++] = limited ? 1.0f : 0.0f;
    out[k++] = limited ? static_cast<float>(obs.tank) / static_cast<float>(obs.capacity) : 1.0f;
  }
  if (layout == FeatureLayout::kExtendedWind) {
    out[k++] = static_cast<float>(obs.wind.x / 10.0);
    out[k++] = static_cast<float>(obs.wind.y / 10.0);
  }
}

}  // namespace firefleet::learning
