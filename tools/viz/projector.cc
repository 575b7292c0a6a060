#include "tools/viz/projector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <cairo.h>

#include "runtime/core/check.h"
#include "tools/viz/cairo_util.h"
#include "tools/viz/episode_renderer.h"
#include "tools/viz/picture_key.h"

namespace firefleet::viz {
namespace {

// A path through the four corners of the square of side cell_size around agent-frame point c.
void CellSquare(cairo_t* cr, const ProjectorView& v, const ProjectorLayout& l, core::Vec2d c) {
  const double h = 0.5;
  const core::Vec2d corners[4] = {
      {c.x - h, c.y - h}, {c.x + h, c.y - h}, {c.x + h, c.y + h}, {c.x - h, c.y + h}};
  for (int i = 0; i < 4; ++i) {
    const core::Vec2d m = AgentPointToMetres(v.arena, v.side, corners[i]);
    if (i == 0) {
      cairo_move_to(cr, l.X(m.x), l.Y(m.y));
    } else {
      cairo_line_to(cr, l.X(m.x), l.Y(m.y));
    }
  }
  cairo_close_path(cr);
}

void CheckOptions(const ProjectorOptions& o) {
  FIREFLEET_THROW_UNLESS(std::isfinite(o.px_per_m) && o.px_per_m >= 20 && o.px_per_m <= 2000,
                         "--px-per-m must be 20..2000, got ", o.px_per_m);
  FIREFLEET_THROW_UNLESS(o.margin_px >= 0 && o.margin_px <= 500, "margin must be 0..500 px, got ",
                         o.margin_px);
  FIREFLEET_THROW_UNLESS(
      o.header_px >= 0 && o.header_px <= 200 && o.legend_px >= 0 && o.legend_px <= 200,
      "header and legend must be 0..200 px, got ", o.header_px, " and ", o.legend_px);
  FIREFLEET_THROW_UNLESS(std::isfinite(o.trail_s) && o.trail_s >= 0, "--trail-s must be >= 0, got ",
                         o.trail_s);
}

// The scale bar's length: the largest of 1, 0.5, 0.2, 0.1 m that is at most 40% of the width.
double ScaleBarMetres(double arena_width_m) {
  for (double m : {1.0, 0.5, 0.2, 0.1}) {
    if (m <= 0.4 * arena_width_m) return m;
  }
  return 0.05;
}

// The colour key below the arena: entries left to right, wrapping into rows of kKeyRowPx.
void DrawKey(cairo_t* cr, const ProjectorView& v, const ProjectorLayout& l,
             const ProjectorOptions& o) {
  const core::robots::Arena& a = v.arena;
  const double ppm = l.px_per_m();
  const double bar_m = ScaleBarMetres(a.x_max - a.x_min);
  std::vector<KeyEntry> keys = {
      {KeyEntry::kScaleBar, kBoundaryColour,
       bar_m >= 1 ? Format("%g m", bar_m) : Format("%g cm", 100 * bar_m), bar_m * ppm},
      {KeyEntry::kSquare, kHealthyColour, "healthy"},
      {KeyEntry::kSquare, kFireColour, "on fire"},
      {KeyEntry::kSquare, kBurntColour, "burnt"},
      {KeyEntry::kSquare, kFloorColour, "arena floor"},
      {KeyEntry::kDisc, kAgentColours[0],
       Format("robot (%.0f mm, id, heading)", 1000 * a.vehicle.diameter_m)},
  };
  if (o.safety_circles) {
    keys.push_back(
        {KeyEntry::kDashedCircle, kBoundaryColour,
         Format("safety circle (robots stay %.0f mm apart)", 1000 * a.safety.safety_distance_m)});
  }
  if (o.goals) keys.push_back({KeyEntry::kOutline, kAgentColours[0], "goal cell"});
  if (o.trail_s > 0)
    keys.push_back({KeyEntry::kLine, kAgentColours[0], Format("last %g s", o.trail_s)});

  DrawKeyEntries(cr, keys, 8, l.width_px() - 8, l.legend_top() + 4, false);
}

}  // namespace

core::Vec2d AgentPointToMetres(const core::robots::Arena& a, int forest_side, core::Vec2d p) {
  const double c = std::cos(a.rotation_rad), s = std::sin(a.rotation_rad);
  core::Vec2d origin{a.origin_x, a.origin_y};
  if (a.centred) {
    // The frame's cell centres run 0 .. N + 1; its middle, (N + 1) / 2, goes to the middle of
    // the bounds.
    const double mid = 0.5 * (forest_side + 1) * a.cell_size_m;
    origin = {0.5 * (a.x_min + a.x_max) - (c * mid - s * mid),
              0.5 * (a.y_min + a.y_max) - (s * mid + c * mid)};
  }
  const double x = a.cell_size_m * p.x, y = a.cell_size_m * p.y;
  return {origin.x + c * x - s * y, origin.y + s * x + c * y};
}

core::Vec2d CellCentreMetres(const core::robots::Arena& a, int forest_side, core::Cell cell) {
  const core::Vec2i p = core::CellToAgentFrame(forest_side, cell);
  return AgentPointToMetres(a, forest_side, {static_cast<double>(p.x), static_cast<double>(p.y)});
}

// ---- ProjectorView -----------------------------------------------------------------------------

void ProjectorView::Validate() const {
  FIREFLEET_THROW_UNLESS(side >= 1 && side <= 4096, "projector view: forest side ", side);
  FIREFLEET_THROW_UNLESS(!forests.empty(), "projector view: no forest snapshot");
  for (size_t i = 0; i < forests.size(); ++i) {
    FIREFLEET_THROW_UNLESS(forests[i].cells.size() == static_cast<size_t>(side) * side,
                           "projector view: snapshot ", i, " has ", forests[i].cells.size(),
                           " cells, want ", side, " x ", side);
    FIREFLEET_THROW_UNLESS(i == 0 || forests[i - 1].tau <= forests[i].tau,
                           "projector view: snapshots out of tau order at ", i);
  }
  bool any = false;
  for (size_t id = 0; id < robots.size(); ++id) {
    for (size_t i = 0; i < robots[id].size(); ++i) {
      const RobotSample& p = robots[id][i];
      FIREFLEET_THROW_UNLESS(std::isfinite(p.stamp_s) && std::isfinite(p.x) && std::isfinite(p.y) &&
                                 std::isfinite(p.theta) && std::isfinite(p.odometry_m),
                             "projector view: robot ", id, " pose ", i, " is not finite");
      FIREFLEET_THROW_UNLESS(i == 0 || robots[id][i - 1].stamp_s <= p.stamp_s,
                             "projector view: robot ", id, " poses out of time order at ", i);
      any = true;
    }
  }
  FIREFLEET_THROW_UNLESS(any, "projector view: no robot pose");
}

double ProjectorView::start_s() const {
  double t = INFINITY;
  for (const auto& r : robots) {
    if (!r.empty()) t = std::min(t, r.front().stamp_s);
  }
  return std::isfinite(t) ? t : 0.0;
}

double ProjectorView::end_s() const {
  double t = -INFINITY;
  for (const auto& r : robots) {
    if (!r.empty()) t = std::max(t, r.back().stamp_s);
  }
  return std::isfinite(t) ? t : 0.0;
}

int ProjectorView::PoseIndexAt(int id, double at_s) const {
  const std::vector<RobotSample>& r = robots.at(static_cast<size_t>(id));
  auto it = std::upper_bound(r.begin(), r.end(), at_s,
                             [](double t, const RobotSample& s) { return t < s.stamp_s; });
  return static_cast<int>(it - r.begin()) - 1;
}

std::int64_t ProjectorView::TauAt(double at_s) const {
  std::int64_t tau = -1;
  for (size_t id = 0; id < robots.size(); ++id) {
    const int i = PoseIndexAt(static_cast<int>(id), at_s);
    if (i >= 0) tau = std::max(tau, robots[id][i].tau);
  }
  return tau;
}

const ForestSnapshot& ProjectorView::ForestAt(double at_s) const {
  if (at_s >= end_s()) return forests.back();
  const std::int64_t tau = TauAt(at_s);
  auto it = std::upper_bound(forests.begin(), forests.end(), tau,
                             [](std::int64_t v, const ForestSnapshot& s) { return v < s.tau; });
  return it == forests.begin() ? forests.front() : *(it - 1);
}

// ---- drawing -----------------------------------------------------------------------------------

ProjectorLayout::ProjectorLayout(const ProjectorView& view, const ProjectorOptions& o)
    : px_per_m_(o.px_per_m),
      margin_px_(o.margin_px),
      header_px_(o.header_px),
      legend_px_(o.legend_px),
      x_min_(view.arena.x_min),
      y_max_(view.arena.y_max) {
  CheckOptions(o);
  const core::robots::Arena& a = view.arena;
  FIREFLEET_THROW_UNLESS(std::isfinite(a.x_min) && std::isfinite(a.x_max) && a.x_min < a.x_max &&
                             std::isfinite(a.y_min) && std::isfinite(a.y_max) && a.y_min < a.y_max,
                         "arena bounds x [", a.x_min, ", ", a.x_max, "] y [", a.y_min, ", ",
                         a.y_max, "] are not a rectangle");
  FIREFLEET_THROW_UNLESS(std::isfinite(a.cell_size_m) && a.cell_size_m > 0,
                         "arena cell size must be > 0, got ", a.cell_size_m);
  const double w = std::ceil((a.x_max - a.x_min) * px_per_m_) + 2 * margin_px_;
  const double h = std::ceil((a.y_max - a.y_min) * px_per_m_) + 2 * margin_px_;
  FIREFLEET_THROW_UNLESS(w <= 16384 && h + header_px_ + legend_px_ <= 16384, "picture of ", w,
                         " x ", h, " pixels is too large; lower --px-per-m");
  width_px_ = static_cast<int>(w);
  height_px_ = header_px_ + static_cast<int>(h) + legend_px_;
}

void DrawProjector(cairo_t* cr, const ProjectorView& view, const ProjectorLayout& layout,
                   double at_s, const ProjectorOptions& o) {
  SetAntialias(cr, o.antialias);
  const core::robots::Arena& a = view.arena;
  const double ppm = layout.px_per_m();
  SetColour(cr, kOffArenaColour);
  cairo_paint(cr);

  // The floor inside the bounds, the forest projected on it, then the boundary over both.
  const double bx = layout.X(a.x_min), by = layout.Y(a.y_max);
  const double bw = (a.x_max - a.x_min) * ppm, bh = (a.y_max - a.y_min) * ppm;
  cairo_rectangle(cr, bx, by, bw, bh);
  SetColour(cr, kFloorColour);
  cairo_fill(cr);
  cairo_save(cr);
  cairo_rectangle(cr, bx, by, bw, bh);
  cairo_clip(cr);
  const ForestSnapshot& forest = view.ForestAt(at_s);
  int counts[3] = {0, 0, 0};
  for (int row = 0; row < view.side; ++row) {
    for (int col = 0; col < view.side; ++col) {
      const core::Tree t = forest.cells[static_cast<size_t>(row) * view.side + col];
      ++counts[static_cast<int>(t)];
      const core::Vec2i p = core::CellToAgentFrame(view.side, {row, col});
      CellSquare(cr, view, layout, {static_cast<double>(p.x), static_cast<double>(p.y)});
      SetColour(cr, TreeColour(t));
      cairo_fill(cr);
    }
  }

  const int robots = static_cast<int>(view.robots.size());
  std::vector<int> now(robots);
  for (int k = 0; k < robots; ++k) now[k] = view.PoseIndexAt(k, at_s);
  // Goal cells: an outline in the robot's colour, under the robots.
  if (o.goals) {
    cairo_set_line_width(cr, std::max(1.0, 0.012 * ppm));
    for (int k = 0; k < robots; ++k) {
      if (now[k] < 0 || !view.robots[k][now[k]].has_goal) continue;
      const core::Vec2i g = view.robots[k][now[k]].goal;
      CellSquare(cr, view, layout, {static_cast<double>(g.x), static_cast<double>(g.y)});
      SetColour(cr, kAgentColours[k % kNumAgentColours]);
      cairo_stroke(cr);
    }
  }
  // Trails: each robot's path over the last trail_s simulated seconds.
  if (o.trail_s > 0) {
    cairo_set_line_width(cr, std::max(1.0, 0.01 * ppm));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (int k = 0; k < robots; ++k) {
      if (now[k] < 1) continue;
      const auto& track = view.robots[k];
      int i = now[k];
      cairo_move_to(cr, layout.X(track[i].x), layout.Y(track[i].y));
      while (i > 0 && track[i - 1].stamp_s >= at_s - o.trail_s) {
        --i;
        cairo_line_to(cr, layout.X(track[i].x), layout.Y(track[i].y));
      }
      SetColour(cr, kAgentColours[k % kNumAgentColours]);
      cairo_stroke(cr);
    }
  }
  // Safety circles: radius safety_distance / 2 around each centre, so two circles touch when
  // two robots are at the barrier certificate's distance.
  const double safety_r = 0.5 * a.safety.safety_distance_m * ppm;
  if (o.safety_circles) {
    const double dash[2] = {std::max(2.0, 0.02 * ppm), std::max(2.0, 0.015 * ppm)};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, std::max(1.0, 0.006 * ppm));
    for (int k = 0; k < robots; ++k) {
      if (now[k] < 0) continue;
      const RobotSample& p = view.robots[k][now[k]];
      cairo_new_path(cr);
      cairo_arc(cr, layout.X(p.x), layout.Y(p.y), safety_r, 0, 2 * M_PI);
      SetColour(cr, kBoundaryColour);
      cairo_stroke(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  // Robots: discs of the vehicle's diameter, a heading tick from 40% of the radius to the rim
  // (the centre keeps the robot's colour), the id beside the disc.
  const double r = 0.5 * a.vehicle.diameter_m * ppm;
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  for (int k = 0; k < robots; ++k) {
    if (now[k] < 0) continue;
    const RobotSample& p = view.robots[k][now[k]];
    const double x = layout.X(p.x), y = layout.Y(p.y);
    const Rgb colour = kAgentColours[k % kNumAgentColours];
    cairo_new_path(cr);
    cairo_arc(cr, x, y, r, 0, 2 * M_PI);
    SetColour(cr, colour);
    cairo_fill_preserve(cr);
    SetColour(cr, kTextColour);
    cairo_set_line_width(cr, std::max(1.0, 0.006 * ppm));
    cairo_stroke(cr);
    const double ux = std::cos(p.theta), uy = -std::sin(p.theta);  // canvas y points down
    cairo_move_to(cr, x + 0.4 * r * ux, y + 0.4 * r * uy);
    cairo_line_to(cr, x + r * ux, y + r * uy);
    SetColour(cr, TextOn(colour));
    cairo_set_line_width(cr, std::max(1.5, 0.015 * ppm));
    cairo_stroke(cr);
    const std::string id = std::to_string(k);
    cairo_set_font_size(cr, std::max(9.0, 0.9 * r));
    cairo_text_extents_t e;
    cairo_text_extents(cr, id.c_str(), &e);
    // Up and to the right of the disc, on a white tag so it reads on any cell.
    const double tx = x + 0.8 * r, ty = y - 0.8 * r;
    cairo_rectangle(cr, tx - 1, ty - e.height - 2, e.x_advance + 3, e.height + 4);
    SetColour(cr, kHeaderColour);
    cairo_fill(cr);
    SetColour(cr, kTextColour);
    cairo_move_to(cr, tx, ty);
    cairo_show_text(cr, id.c_str());
  }
  cairo_restore(cr);
  cairo_rectangle(cr, bx, by, bw, bh);
  SetColour(cr, kBoundaryColour);
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);

  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  // Header: title and clock.
  const int header = o.header_px;
  if (header > 0) {
    cairo_rectangle(cr, 0, 0, layout.width_px(), header);
    SetColour(cr, kHeaderColour);
    cairo_fill(cr);
    const double f = static_cast<double>(counts[0]) / (static_cast<double>(view.side) * view.side);
    const std::string clock =
        Format("sim %.2f s  tau %lld  t %d  f %.3f  fire %d  burnt %d", at_s,
               static_cast<long long>(std::max<std::int64_t>(0, view.TauAt(at_s))), forest.t, f,
               counts[1], counts[2]);
    const std::string text = view.title.empty() ? clock : view.title + "   " + clock;
    const double size = FitText(cr, text, std::min(14.0, header * 0.6), layout.width_px() - 8);
    SetColour(cr, kTextColour);
    cairo_move_to(cr, 4, header * 0.5 + size * 0.35);
    cairo_show_text(cr, text.c_str());
  }
  // Legend: the scale bar, then the colour key, left to right in rows of kKeyRowPx.
  if (o.legend_px > 0) {
    DrawKey(cr, view, layout, o);
  }
}

void WriteProjectorPng(const ProjectorView& view, const std::string& path,
                       const ProjectorOptions& options, double at_s) {
  view.Validate();
  const ProjectorLayout layout(view, options);
  DrawToPng(layout.width_px(), layout.height_px(), path, [&](cairo_t* cr) {
    DrawProjector(cr, view, layout, at_s < 0 ? view.end_s() : at_s, options);
  });
}

std::vector<Rgb> ProjectorPalette() {
  std::vector<Rgb> p = {kHealthyColour,  kFireColour,     kBurntColour,  kFloorColour,
                        kOffArenaColour, kBoundaryColour, kHeaderColour, kTextColour};
  for (const Rgb& c : kAgentColours) p.push_back(c);
  FillWithColourCube(&p);
  return p;
}

int WriteProjectorGif(const ProjectorView& view, const std::string& path,
                      const ProjectorOptions& options, const ProjectorGifOptions& gif) {
  view.Validate();
  FIREFLEET_THROW_UNLESS(std::isfinite(gif.frame_s) && gif.frame_s > 0,
                         "--frame-s must be > 0, got ", gif.frame_s);
  FIREFLEET_THROW_UNLESS(gif.max_frames >= 2, "GIF frame limit must be >= 2, got ", gif.max_frames);
  ProjectorOptions o = options;
  o.antialias = false;  // only palette colours: no blending, no dithering
  const ProjectorLayout layout(view, o);
  const double start = view.start_s(), end = view.end_s();
  double step = gif.frame_s;
  while (std::ceil((end - start) / step) + 1 > gif.max_frames) step *= 2;
  const int last = static_cast<int>(std::ceil((end - start) / step));  // frames 0 .. last
  return DrawToGif(
      layout.width_px(), layout.height_px(), path, ProjectorPalette(), last + 1,
      [&](cairo_t* cr, int i) {
        DrawProjector(cr, view, layout, i == last ? end : start + i * step, o);
      },
      gif.delay_cs, gif.final_delay_cs);
}

}  // namespace firefleet::viz
