#include "tools/viz/episode_renderer.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "runtime/core/check.h"
#include "tools/viz/cairo_util.h"
#include "tools/viz/picture_key.h"

namespace firefleet::viz {

const Rgb kAgentColours[kNumAgentColours] = {
    {40, 110, 220},  {255, 140, 20}, {160, 90, 210}, {240, 110, 190}, {30, 200, 220},
    {250, 225, 30},  {250, 250, 250}, {20, 40, 130},  {150, 90, 50},   {150, 150, 150},
};

Rgb TreeColour(core::Tree t) {
  switch (t) {
    case core::Tree::kHealthy: return kHealthyColour;
    case core::Tree::kOnFire: return kFireColour;
    case core::Tree::kBurnt: return kBurntColour;
  }
  return kOutsideColour;
}

namespace {

void CheckOptions(const RenderOptions& o) {
  FIREFLEET_THROW_UNLESS(o.cell_px >= 2 && o.cell_px <= 64, "--cell-px must be 2..64, got ",
                         o.cell_px);
  FIREFLEET_THROW_UNLESS(o.margin_cells >= 0 && o.margin_cells <= 64,
                         "margin must be 0..64 cells, got ", o.margin_cells);
  FIREFLEET_THROW_UNLESS(o.trail_steps >= kAutoTrail, "--trail must be >= 0 (or -1: automatic), got ",
                         o.trail_steps);
  FIREFLEET_THROW_UNLESS(o.header_px >= 0 && o.header_px <= 200, "header must be 0..200 px, got ",
                         o.header_px);
}

constexpr int kAxisLeftPx = 34;    // y labels
constexpr int kAxisBottomPx = 20;  // x labels
constexpr int kKeyWidthPx = 240;
constexpr int kMinWidthPx = 480;   // room for the title of a small forest

// Cells between labelled ticks: 1, 2 or 5 times a power of ten, at least ~60 px apart.
int TickStep(int cell_px) {
  for (int p = 1;; p *= 10) {
    for (int m : {1, 2, 5}) {
      if (m * p * cell_px >= 60) return m * p;
    }
  }
}

// A round contour interval (1, 2 or 5 times a power of ten metres) giving about six contours
// over the terrain's range; 0 for flat ground.
double ContourInterval(const core::Terrain& terrain) {
  const auto [lo, hi] = std::minmax_element(terrain.elevations().begin(),
                                            terrain.elevations().end());
  const double range = *hi - *lo;
  if (!(range > 0)) return 0.0;
  const double raw = range / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

// Adds the edge between lattice cell (row, col) and its neighbour below (down) or to its right
// to the path, as a rectangle `width` pixels wide (even) centred on the edge: pixel-aligned, so
// the line has its exact colour and no cell centre is touched.
void EdgeSegment(cairo_t* cr, const Layout& l, int row, int col, bool down, double width) {
  const double s = l.cell_px();
  if (down) {
    cairo_rectangle(cr, l.CellLeft(col), l.CellTop(row) + s - width / 2, s, width);
  } else {
    cairo_rectangle(cr, l.CellLeft(col) + s - width / 2, l.CellTop(row), width, s);
  }
}

// An even line width of about `fraction` of a cell, at least 2 pixels.
double EdgeWidth(const Layout& l, double fraction) {
  return std::max(2.0, 2.0 * std::round(fraction * l.cell_px() / 2.0));
}

// Terrain contours along the cell edges: an edge between two cells whose elevations lie in
// different contour bands. Thin enough to leave every cell centre its tree colour.
void DrawContours(cairo_t* cr, const EpisodeView& view, const Layout& l) {
  if (!view.terrain || view.terrain->height() != view.height ||
      view.terrain->width() != view.width) {
    return;
  }
  const double step = ContourInterval(*view.terrain);
  if (step <= 0) return;
  const auto band = [&](int row, int col) {
    return std::floor(view.terrain->Elevation(row, col) / step);
  };
  const double w = EdgeWidth(l, 0.15);
  cairo_new_path(cr);
  for (int row = 0; row < view.height; ++row) {
    for (int col = 0; col < view.width; ++col) {
      if (row + 1 < view.height && band(row, col) != band(row + 1, col)) {
        EdgeSegment(cr, l, row, col, true, w);
      }
      if (col + 1 < view.width && band(row, col) != band(row, col + 1)) {
        EdgeSegment(cr, l, row, col, false, w);
      }
    }
  }
  SetColour(cr, kContourColour);
  cairo_fill(cr);
}

// With several ignitions, the outline of the initially burning cells (the blocks), on the
// edges between an initial cell and any other.
void DrawIgnitions(cairo_t* cr, const EpisodeView& view, const Layout& l) {
  if (view.ignitions <= 1 || view.forests.empty()) return;
  const std::vector<core::Tree>& start = view.forests.front().cells;
  const auto initial = [&](int row, int col) {
    return row >= 0 && row < view.height && col >= 0 && col < view.width &&
           start[static_cast<std::size_t>(row) * view.width + col] == core::Tree::kOnFire;
  };
  const double w = EdgeWidth(l, 0.25);
  cairo_new_path(cr);
  for (int row = -1; row < view.height; ++row) {
    for (int col = -1; col < view.width; ++col) {
      if (col >= 0 && initial(row, col) != initial(row + 1, col)) {
        EdgeSegment(cr, l, row, col, true, w);
      }
      if (row >= 0 && initial(row, col) != initial(row, col + 1)) {
        EdgeSegment(cr, l, row, col, false, w);
      }
    }
  }
  SetColour(cr, kIgnitionColour);
  cairo_fill(cr);
}

// The colour key: what every colour and shape of the picture means.
std::vector<KeyEntry> KeyEntries(const EpisodeView& view, const RenderOptions& o) {
  const int trail = TrailSteps(view, o);
  std::string trail_text = "path: whole episode";
  if (!o.trajectories) {
    trail_text = "paths not drawn";
  } else if (trail > 0) {
    const int spu = view.steps_per_update();
    trail_text = trail % spu == 0 && trail / spu > 1
                     ? Format("path: last %d steps (%d updates)", trail, trail / spu)
                     : Format("path: last %d steps", trail);
  }
  std::vector<KeyEntry> keys = {
      {KeyEntry::kSquare, kHealthyColour, "healthy tree"},
      {KeyEntry::kSquare, kFireColour, "on fire"},
      {KeyEntry::kSquare, kBurntColour, "burnt"},
      {KeyEntry::kSquare, kStationColour,
       Format("base station (x %d, y %d)", view.station.x, view.station.y)},
      {KeyEntry::kDisc, kAgentColours[0], "UAV, with its id"},
      {KeyEntry::kLine, kAgentColours[0], trail_text}};
  if (view.wind_speed > 0) {
    KeyEntry wind{KeyEntry::kArrow, kWindColour,
                  Format("wind %.3g m/s to %.3g deg", view.wind_speed, view.wind_direction)};
    wind.angle_deg = view.wind_direction;
    keys.push_back(wind);
  }
  if (view.terrain) {
    keys.push_back({KeyEntry::kLine, kContourColour,
                    Format("contour every %.3g m", ContourInterval(*view.terrain))});
  }
  if (view.ignitions > 1) {
    keys.push_back({KeyEntry::kOutline, kIgnitionColour,
                    Format("initial fire (%d blocks)", view.ignitions)});
  }
  return keys;
}

// Cell coordinates in the agent frame: x = col + 1 along the bottom, y = height - row up the
// left, a tick at 1 and every TickStep cells.
void DrawAxes(cairo_t* cr, const EpisodeView& view, const Layout& l) {
  const int step = TickStep(l.cell_px());
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 10);
  cairo_set_line_width(cr, 1.0);
  auto ticks = [&](int n) {
    std::vector<int> v = {1};
    for (int k = step; k <= n; k += step) {
      if ((k - 1) * l.cell_px() >= 24) v.push_back(k);
    }
    return v;
  };
  SetColour(cr, kTextColour);
  const double bottom = l.AreaBottom();
  for (int x : ticks(view.width)) {
    const double px = std::floor(l.CentreX(x - 1)) + 0.5;
    cairo_move_to(cr, px, bottom);
    cairo_line_to(cr, px, bottom + 4);
    cairo_stroke(cr);
    const std::string t = std::to_string(x);
    cairo_text_extents_t e;
    cairo_text_extents(cr, t.c_str(), &e);
    cairo_move_to(cr, px - e.x_advance / 2, bottom + 15);
    cairo_show_text(cr, t.c_str());
  }
  const double left = l.AreaLeft();
  for (int y : ticks(view.height)) {
    const double py = std::floor(l.CentreY(view.height - y)) + 0.5;
    cairo_move_to(cr, left - 4, py);
    cairo_line_to(cr, left, py);
    cairo_stroke(cr);
    const std::string t = std::to_string(y);
    cairo_text_extents_t e;
    cairo_text_extents(cr, t.c_str(), &e);
    cairo_move_to(cr, left - 6 - e.x_advance, py + 3.5);
    cairo_show_text(cr, t.c_str());
  }
  cairo_set_font_size(cr, 11);
  cairo_move_to(cr, left - 14, bottom + 15);
  cairo_show_text(cr, "x");
  cairo_move_to(cr, 6, l.AreaTop() + 10);
  cairo_show_text(cr, "y");
}

}  // namespace

int TrailSteps(const EpisodeView& view, const RenderOptions& o) {
  return o.trail_steps == kAutoTrail ? kAutoTrailUpdates * view.steps_per_update() : o.trail_steps;
}

std::string OutcomeText(const EpisodeView& view) {
  const ForestSnapshot& last = view.forests.back();
  int counts[3] = {0, 0, 0};
  for (core::Tree t : last.cells) ++counts[static_cast<int>(t)];
  const double f = static_cast<double>(counts[0]) / (static_cast<double>(view.height) * view.width);
  std::string outcome;
  switch (core::Classify(f)) {
    case core::Outcome::kLoss: outcome = Format("loss (f %.3f <= 0.2)", f); break;
    case core::Outcome::kLimited: outcome = Format("limited (0.2 < f %.3f <= 0.8)", f); break;
    case core::Outcome::kWin: outcome = Format("win (f %.3f > 0.8)", f); break;
  }
  std::string text = "outcome: " + outcome +
                     Format("   t_final %d   tau_final %lld   burnt %d", last.t,
                            static_cast<long long>(view.final_tau()), counts[2]);
  if (counts[1] > 0) text += Format("   still on fire %d", counts[1]);
  return text;
}

Layout::Layout(const EpisodeView& view, const RenderOptions& o)
    : height_(view.height), cell_px_(o.cell_px), header_px_(o.header_px) {
  CheckOptions(o);
  // Lattice rows/cols, extended to every pose and the station, then clamped and padded.
  int r_lo = 0, r_hi = view.height - 1, c_lo = 0, c_hi = view.width - 1;
  auto include = [&](core::Vec2i p) {
    const core::Cell c = core::AgentFrameToCell(view.height, p);
    r_lo = std::min(r_lo, c.row);
    r_hi = std::max(r_hi, c.row);
    c_lo = std::min(c_lo, c.col);
    c_hi = std::max(c_hi, c.col);
  };
  if (view.has_station) include(view.station);
  for (const auto& step : view.poses) {
    for (core::Vec2i p : step) include(p);
  }
  const int out = std::max(0, o.max_outside);
  row_lo_ = std::max(r_lo, -out) - o.margin_cells;
  row_hi_ = std::min(r_hi, view.height - 1 + out) + o.margin_cells;
  col_lo_ = std::max(c_lo, -out) - o.margin_cells;
  col_hi_ = std::min(c_hi, view.width - 1 + out) + o.margin_cells;
  if (o.axes) {
    left_px_ = kAxisLeftPx;
    bottom_px_ = kAxisBottomPx;
  }
  if (o.key) key_px_ = kKeyWidthPx;
  const int area_w = (col_hi_ - col_lo_ + 1) * cell_px_;
  const int area_h = (row_hi_ - row_lo_ + 1) * cell_px_;
  width_px_ = left_px_ + area_w + key_px_;
  if (o.key || o.header_px > 0) width_px_ = std::max(width_px_, kMinWidthPx);
  const int key_h =
      o.key ? static_cast<int>(6 + static_cast<double>(KeyEntries(view, o).size()) * kKeyRowPx + 6)
            : 0;
  height_px_ = header_px_ + std::max(area_h + bottom_px_, key_h);
  FIREFLEET_THROW_UNLESS(width_px_ <= 16384 && height_px_ <= 16384, "picture of ", width_px_,
                         " x ", height_px_, " pixels is too large; lower --cell-px");
}

double Layout::KeySymbolX() const { return KeyColumnSymbolX(KeyLeft()); }
double Layout::KeySymbolY(int i) const { return KeyColumnSymbolY(KeyTop(), i); }

core::Cell Layout::CellOf(core::Vec2i p) const {
  const core::Cell c = core::AgentFrameToCell(height_, p);
  return {std::clamp(c.row, row_lo_, row_hi_), std::clamp(c.col, col_lo_, col_hi_)};
}

void DrawEpisode(cairo_t* cr, const EpisodeView& view, const Layout& layout, std::int64_t tau,
                 const RenderOptions& o) {
  SetAntialias(cr, o.antialias);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);

  const double s = layout.cell_px();
  SetColour(cr, kHeaderColour);
  cairo_paint(cr);
  cairo_rectangle(cr, layout.AreaLeft(), layout.AreaTop(), layout.AreaRight() - layout.AreaLeft(),
                  layout.AreaBottom() - layout.AreaTop());
  SetColour(cr, kOutsideColour);
  cairo_fill(cr);

  // Forest: one rectangle per cell, pixel-aligned so that cell centres have exact colours.
  const ForestSnapshot& forest = view.ForestAt(tau);
  int counts[3] = {0, 0, 0};
  for (int row = 0; row < view.height; ++row) {
    for (int col = 0; col < view.width; ++col) {
      const core::Tree t = forest.cells[static_cast<size_t>(row) * view.width + col];
      ++counts[static_cast<int>(t)];
      SetColour(cr, TreeColour(t));
      cairo_rectangle(cr, layout.CellLeft(col), layout.CellTop(row), s, s);
      cairo_fill(cr);
    }
  }

  DrawContours(cr, view, layout);
  DrawIgnitions(cr, view, layout);

  // Base station: a square a little larger than its cell.
  if (view.has_station) {
    const core::Cell c = layout.CellOf(view.station);
    const double half = 0.75 * s;
    cairo_rectangle(cr, layout.CentreX(c.col) - half, layout.CentreY(c.row) - half, 2 * half,
                    2 * half);
    SetColour(cr, kStationColour);
    cairo_fill_preserve(cr);
    SetColour(cr, kTextColour);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }

  // Trajectories: one polyline per agent over its last TrailSteps() steps up to tau, broken
  // where the agent jumped (to the station for a refill), since it did not fly over the cells
  // in between.
  const int agents = view.agents();
  const std::int64_t last = std::min<std::int64_t>(tau, static_cast<std::int64_t>(view.poses.size()) - 1);
  const int trail = TrailSteps(view, o);
  if (o.trajectories && agents > 0) {
    cairo_set_line_width(cr, std::max(1.0, s / 5));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (int k = 0; k < agents; ++k) {
      SetColour(cr, kAgentColours[k % kNumAgentColours]);
      core::Vec2i prev{};
      const std::int64_t first = trail > 0 ? std::max<std::int64_t>(0, last - trail) : 0;
      for (std::int64_t i = first; i <= last; ++i) {
        const core::Vec2i p = view.poses[static_cast<size_t>(i)][k];
        const core::Cell c = layout.CellOf(p);
        const bool jump = i == first || std::abs(p.x - prev.x) > 1 || std::abs(p.y - prev.y) > 1;
        if (jump) {
          cairo_move_to(cr, layout.CentreX(c.col), layout.CentreY(c.row));
        } else {
          cairo_line_to(cr, layout.CentreX(c.col), layout.CentreY(c.row));
        }
        prev = p;
      }
      cairo_stroke(cr);
    }
  }

  // Agents: circles with their id, drawn in id order (higher ids on top).
  const std::vector<core::Vec2i>& now = view.PosesAt(tau);
  const double radius = 0.8 * s;
  for (int k = 0; k < static_cast<int>(now.size()); ++k) {
    const core::Cell c = layout.CellOf(now[k]);
    const double x = layout.CentreX(c.col), y = layout.CentreY(c.row);
    const Rgb colour = kAgentColours[k % kNumAgentColours];
    cairo_new_path(cr);
    cairo_arc(cr, x, y, radius, 0, 2 * M_PI);
    SetColour(cr, colour);
    cairo_fill_preserve(cr);
    SetColour(cr, kTextColour);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    const std::string id = std::to_string(k);
    cairo_set_font_size(cr, id.size() <= 1 ? 1.1 * s : (id.size() == 2 ? 0.95 * s : 0.7 * s));
    SetColour(cr, TextOn(colour));
    CentredText(cr, id, x, y);
  }

  if (o.axes) DrawAxes(cr, view, layout);
  if (o.key) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    DrawKeyEntries(cr, KeyEntries(view, o), layout.KeyLeft(), layout.width_px() - 4,
                   layout.KeyTop(), /*columns=*/true);
  }

  // Header: the title (settings), then the clock or, at the end, the outcome, then a progress
  // bar of tau over the episode.
  if (layout.header_px() > 0) {
    const double w = layout.width_px() - 8;
    const std::int64_t end = view.final_tau();
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    SetColour(cr, kTextColour);
    const double h = layout.header_px();
    if (!view.title.empty()) {
      const double size = FitText(cr, view.title, std::min(14.0, h * 0.3), w);
      cairo_move_to(cr, 4, 4 + size);
      cairo_show_text(cr, view.title.c_str());
    }
    const double f = static_cast<double>(counts[0]) / (view.height * view.width);
    const std::string line =
        tau >= end ? OutcomeText(view)
                   : Format("t %d / %d   tau %lld / %lld   f %.3f   on fire %d   burnt %d",
                            forest.t, view.forests.back().t, static_cast<long long>(tau),
                            static_cast<long long>(end), f, counts[1], counts[2]);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    FitText(cr, line, std::min(12.0, h * 0.26), w);
    cairo_move_to(cr, 4, h - 12);
    cairo_show_text(cr, line.c_str());
    // Progress bar, whole pixels so that the GIF's palette holds its colours exactly.
    const double share = end > 0 ? std::clamp(static_cast<double>(tau) / end, 0.0, 1.0) : 1.0;
    const double filled = std::round(share * layout.ClockWidth());
    cairo_rectangle(cr, layout.ClockLeft(), layout.ClockTop(), layout.ClockWidth(),
                    layout.ClockHeight());
    SetColour(cr, kClockTrackColour);
    cairo_fill(cr);
    if (filled > 0) {
      cairo_rectangle(cr, layout.ClockLeft(), layout.ClockTop(), filled, layout.ClockHeight());
      SetColour(cr, kClockColour);
      cairo_fill(cr);
    }
  }
}

void WritePng(const EpisodeView& view, const std::string& path, const RenderOptions& options,
              std::int64_t tau) {
  view.Validate();
  const Layout layout(view, options);
  DrawToPng(layout.width_px(), layout.height_px(), path, [&](cairo_t* cr) {
    DrawEpisode(cr, view, layout, tau < 0 ? view.final_tau() : tau, options);
  });
}

RgbImage DrawRgb(const EpisodeView& view, const RenderOptions& options, std::int64_t tau) {
  view.Validate();
  const Layout layout(view, options);
  RgbImage image{.width = layout.width_px(), .height = layout.height_px()};
  image.pixels = DrawToRgb(image.width, image.height, [&](cairo_t* cr) {
    DrawEpisode(cr, view, layout, tau < 0 ? view.final_tau() : tau, options);
  });
  return image;
}

std::vector<Rgb> GifPalette() {
  std::vector<Rgb> p = {kHealthyColour, kFireColour,   kBurntColour, kOutsideColour,
                        kStationColour, kHeaderColour, kTextColour,  kClockColour,
                        kClockTrackColour};
  for (const Rgb& c : kAgentColours) p.push_back(c);
  FillWithColourCube(&p);
  return p;
}

int WriteGif(const EpisodeView& view, const std::string& path, const RenderOptions& options,
             const GifOptions& gif) {
  view.Validate();
  FIREFLEET_THROW_UNLESS(gif.steps_per_frame >= 1, "steps per GIF frame must be >= 1, got ",
                         gif.steps_per_frame);
  FIREFLEET_THROW_UNLESS(gif.max_frames >= 2, "GIF frame limit must be >= 2, got ",
                         gif.max_frames);
  RenderOptions o = options;
  o.antialias = false;  // only palette colours: no blending, no dithering
  const Layout layout(view, o);
  const std::int64_t end = view.final_tau();
  std::int64_t step = gif.steps_per_frame;
  while ((end + step - 1) / step + 1 > gif.max_frames) step *= 2;
  std::vector<std::int64_t> taus;  // 0, step, 2 step, ..., end
  for (std::int64_t tau = 0;; tau = std::min(tau + step, end)) {
    taus.push_back(tau);
    if (tau == end) break;
  }
  return DrawToGif(
      layout.width_px(), layout.height_px(), path, GifPalette(), static_cast<int>(taus.size()),
      [&](cairo_t* cr, int i) { DrawEpisode(cr, view, layout, taus[i], o); }, gif.delay_cs,
      gif.final_delay_cs);
}

}  // namespace firefleet::viz
