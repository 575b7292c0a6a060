#include "tools/viz/episode_renderer.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <unordered_map>

#include "runtime/core/check.h"

namespace firefleet::viz {

const Rgb kAgentColours[kNumAgentColours] = {
    {40, 110, 220},  {255, 140, 20}, {160, 90, 210}, {240, 110, 190}, {30, 200, 220},
    {250, 225, 30},  {250, 250, 250}, {20, 40, 130},  {150, 90, 50},   {150, 150, 150},
};

namespace {

void SetColour(cairo_t* cr, Rgb c) { cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

Rgb TreeColour(core::Tree t) {
  switch (t) {
    case core::Tree::kHealthy: return kHealthyColour;
    case core::Tree::kOnFire: return kFireColour;
    case core::Tree::kBurnt: return kBurntColour;
  }
  return kOutsideColour;
}

// Black or white text, whichever reads better on `c`.
Rgb TextOn(Rgb c) {
  const double luminance = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  return luminance > 140 ? kTextColour : Rgb{255, 255, 255};
}

void CentredText(cairo_t* cr, const std::string& text, double x, double y) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_move_to(cr, x - e.width / 2 - e.x_bearing, y - e.height / 2 - e.y_bearing);
  cairo_show_text(cr, text.c_str());
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

SurfacePtr MakeSurface(const Layout& layout) {
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, layout.width_px(),
                                          layout.height_px()));
  FIREFLEET_THROW_UNLESS(cairo_surface_status(s.get()) == CAIRO_STATUS_SUCCESS,
                         "cannot create a ", layout.width_px(), " x ", layout.height_px(),
                         " image: ", cairo_status_to_string(cairo_surface_status(s.get())));
  return s;
}

void CheckOptions(const RenderOptions& o) {
  FIREFLEET_THROW_UNLESS(o.cell_px >= 2 && o.cell_px <= 64, "--cell-px must be 2..64, got ",
                         o.cell_px);
  FIREFLEET_THROW_UNLESS(o.margin_cells >= 0 && o.margin_cells <= 64,
                         "margin must be 0..64 cells, got ", o.margin_cells);
  FIREFLEET_THROW_UNLESS(o.trail_steps >= 0, "--trail must be >= 0, got ", o.trail_steps);
  FIREFLEET_THROW_UNLESS(o.header_px >= 0 && o.header_px <= 200, "header must be 0..200 px, got ",
                         o.header_px);
}

}  // namespace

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
  width_px_ = (col_hi_ - col_lo_ + 1) * cell_px_;
  height_px_ = header_px_ + (row_hi_ - row_lo_ + 1) * cell_px_;
  FIREFLEET_THROW_UNLESS(width_px_ <= 16384 && height_px_ <= 16384, "picture of ", width_px_,
                         " x ", height_px_, " pixels is too large; lower --cell-px");
}

core::Cell Layout::CellOf(core::Vec2i p) const {
  const core::Cell c = core::AgentFrameToCell(height_, p);
  return {std::clamp(c.row, row_lo_, row_hi_), std::clamp(c.col, col_lo_, col_hi_)};
}

void DrawEpisode(cairo_t* cr, const EpisodeView& view, const Layout& layout, std::int64_t tau,
                 const RenderOptions& o) {
  const cairo_antialias_t aa = o.antialias ? CAIRO_ANTIALIAS_DEFAULT : CAIRO_ANTIALIAS_NONE;
  cairo_set_antialias(cr, aa);
  cairo_font_options_t* fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, aa);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
  cairo_set_font_options(cr, fo);
  cairo_font_options_destroy(fo);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);

  const double s = layout.cell_px();
  SetColour(cr, kOutsideColour);
  cairo_paint(cr);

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

  // Trajectories: one polyline per agent from step 0 to tau, broken where the agent jumped
  // (to the station for a refill), since it did not fly over the cells in between.
  const int agents = view.agents();
  const std::int64_t last = std::min<std::int64_t>(tau, static_cast<std::int64_t>(view.poses.size()) - 1);
  if (o.trajectories && agents > 0) {
    cairo_set_line_width(cr, std::max(1.0, s / 5));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (int k = 0; k < agents; ++k) {
      SetColour(cr, kAgentColours[k % kNumAgentColours]);
      core::Vec2i prev{};
      const std::int64_t first = o.trail_steps > 0 ? std::max<std::int64_t>(0, last - o.trail_steps) : 0;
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

  // Header: title, clock and tree counts.
  if (layout.header_px() > 0) {
    cairo_rectangle(cr, 0, 0, layout.width_px(), layout.header_px());
    SetColour(cr, kHeaderColour);
    cairo_fill(cr);
    char stats[160];
    const double f = static_cast<double>(counts[0]) / (view.height * view.width);
    std::snprintf(stats, sizeof(stats), "t %d  tau %lld  f %.3f  fire %d  burnt %d", forest.t,
                  static_cast<long long>(tau), f, counts[1], counts[2]);
    std::string text = view.title.empty() ? stats : view.title + "   " + stats;
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    double size = std::min(14.0, layout.header_px() * 0.6);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, text.c_str(), &e);
    if (e.x_advance > layout.width_px() - 8 && e.x_advance > 0) {
      size *= (layout.width_px() - 8) / e.x_advance;
      cairo_set_font_size(cr, size);
    }
    SetColour(cr, kTextColour);
    cairo_move_to(cr, 4, layout.header_px() * 0.5 + size * 0.35);
    cairo_show_text(cr, text.c_str());
  }
}

void WritePng(const EpisodeView& view, const std::string& path, const RenderOptions& options,
              std::int64_t tau) {
  view.Validate();
  const Layout layout(view, options);
  SurfacePtr surface = MakeSurface(layout);
  ContextPtr cr(cairo_create(surface.get()));
  DrawEpisode(cr.get(), view, layout, tau < 0 ? view.final_tau() : tau, options);
  cairo_surface_flush(surface.get());
  const cairo_status_t st = cairo_surface_write_to_png(surface.get(), path.c_str());
  FIREFLEET_THROW_UNLESS(st == CAIRO_STATUS_SUCCESS, "cannot write PNG file '", path,
                         "': ", cairo_status_to_string(st));
}

std::vector<Rgb> GifPalette() {
  std::vector<Rgb> p = {kHealthyColour, kFireColour,   kBurntColour, kOutsideColour,
                        kStationColour, kHeaderColour, kTextColour};
  for (const Rgb& c : kAgentColours) p.push_back(c);
  const int levels[6] = {0, 51, 102, 153, 204, 255};
  for (int r : levels) {
    for (int g : levels) {
      for (int b : levels) {
        if (p.size() < kGifPaletteSize) {
          p.push_back({static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
                       static_cast<std::uint8_t>(b)});
        }
      }
    }
  }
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
  SurfacePtr surface = MakeSurface(layout);
  ContextPtr cr(cairo_create(surface.get()));

  const std::vector<Rgb> palette = GifPalette();
  // Exact palette colours map to themselves; anything else to the nearest entry (cached).
  std::unordered_map<std::uint32_t, std::uint8_t> lookup;
  for (size_t i = 0; i < palette.size(); ++i) {
    const std::uint32_t key = (palette[i].r << 16) | (palette[i].g << 8) | palette[i].b;
    lookup.emplace(key, static_cast<std::uint8_t>(i));
  }
  auto index_of = [&](std::uint32_t rgb) -> std::uint8_t {
    auto it = lookup.find(rgb);
    if (it != lookup.end()) return it->second;
    const int r = (rgb >> 16) & 0xFF, g = (rgb >> 8) & 0xFF, b = rgb & 0xFF;
    int best = 0;
    long best_d = -1;
    for (size_t i = 0; i < palette.size(); ++i) {
      const long d = (r - palette[i].r) * (r - palette[i].r) +
                     (g - palette[i].g) * (g - palette[i].g) +
                     (b - palette[i].b) * (b - palette[i].b);
      if (best_d < 0 || d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    lookup.emplace(rgb, static_cast<std::uint8_t>(best));
    return static_cast<std::uint8_t>(best);
  };

  const std::int64_t end = view.final_tau();
  std::int64_t step = gif.steps_per_frame;
  while ((end + step - 1) / step + 1 > gif.max_frames) step *= 2;
  GifWriter writer(path, layout.width_px(), layout.height_px(), palette);
  std::vector<std::uint8_t> indices(static_cast<size_t>(layout.width_px()) * layout.height_px());
  for (std::int64_t tau = 0;; tau = std::min(tau + step, end)) {
    DrawEpisode(cr.get(), view, layout, tau, o);
    cairo_surface_flush(surface.get());
    const unsigned char* data = cairo_image_surface_get_data(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    for (int y = 0; y < layout.height_px(); ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < layout.width_px(); ++x) {
        indices[static_cast<size_t>(y) * layout.width_px() + x] = index_of(row[x] & 0xFFFFFF);
      }
    }
    writer.AddFrame(indices, tau == end ? gif.final_delay_cs : gif.delay_cs);
    if (tau == end) break;
  }
  writer.Finish();
  return writer.frames();
}

}  // namespace firefleet::viz
