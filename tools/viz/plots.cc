#include "tools/viz/plots.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "runtime/core/check.h"
#include "runtime/core/simulator.h"

namespace firefleet::viz {
namespace {

struct Canvas {
  Canvas(int w, int h) {
    FIREFLEET_THROW_UNLESS(w >= 200 && w <= 8000 && h >= 150 && h <= 20000,
                           "plot size must be 200..8000 x 150..20000 pixels, got ", w, " x ", h);
    surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cr = cairo_create(surface);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
  }
  ~Canvas() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
  void Save(const std::string& path) {
    cairo_surface_flush(surface);
    const cairo_status_t st = cairo_surface_write_to_png(surface, path.c_str());
    FIREFLEET_THROW_UNLESS(st == CAIRO_STATUS_SUCCESS, "cannot write PNG file '", path, "': ",
                           cairo_status_to_string(st));
  }
  cairo_surface_t* surface;
  cairo_t* cr;
};

void Hex(cairo_t* cr, unsigned rgb) {
  cairo_set_source_rgb(cr, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0,
                       (rgb & 0xFF) / 255.0);
}

// Text with its left end (align 0), centre (0.5) or right end (1) at x, baseline at y.
void Text(cairo_t* cr, const std::string& s, double x, double y, double align = 0.0) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - align * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

std::string Percent(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f%%", 100.0 * v);
  return b;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) for about `n` ticks over [0, top].
double NiceStep(double top, int n) {
  const double raw = top / std::max(1, n);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

constexpr unsigned kSeriesColours[] = {0x2060C0, 0xD04020, 0x20A0A0, 0x9040B0, 0x808080};

double FractionField(const nlohmann::json& cell, const char* name, size_t i) {
  FIREFLEET_THROW_UNLESS(cell.contains(name) && cell[name].is_number(), "table2 cell ", i,
                         ": field '", name, "' is missing or not a number");
  const double v = cell[name].get<double>();
  FIREFLEET_THROW_UNLESS(v >= 0.0 && v <= 1.0, "table2 cell ", i, ": ", name, " = ", v,
                         " is not a fraction in [0, 1]");
  return v;
}

std::optional<double> PaperField(const nlohmann::json& cell, const char* name, size_t i) {
  if (!cell.contains(name) || cell[name].is_null()) return std::nullopt;
  return FractionField(cell, name, i);
}

// A horizontal error bar from x0 to x1 at y with end caps `cap` high.
void HWhisker(cairo_t* cr, double x0, double x1, double y, double cap) {
  cairo_move_to(cr, x0, y);
  cairo_line_to(cr, x1, y);
  cairo_move_to(cr, x0, y - cap / 2);
  cairo_line_to(cr, x0, y + cap / 2);
  cairo_move_to(cr, x1, y - cap / 2);
  cairo_line_to(cr, x1, y + cap / 2);
  cairo_stroke(cr);
}

// A vertical error bar from y0 to y1 at x with end caps `cap` wide.
void VWhisker(cairo_t* cr, double x, double y0, double y1, double cap) {
  cairo_move_to(cr, x, y0);
  cairo_line_to(cr, x, y1);
  cairo_move_to(cr, x - cap / 2, y0);
  cairo_line_to(cr, x + cap / 2, y0);
  cairo_move_to(cr, x - cap / 2, y1);
  cairo_line_to(cr, x + cap / 2, y1);
  cairo_stroke(cr);
}

}  // namespace

OutcomeCounts CountOutcomes(const std::vector<double>& f) {
  OutcomeCounts c;
  for (double v : f) {
    switch (core::Classify(v)) {
      case core::Outcome::kLoss: ++c.loss; break;
      case core::Outcome::kLimited: ++c.limited; break;
      case core::Outcome::kWin: ++c.win; break;
    }
  }
  return c;
}

Interval WilsonInterval(int k, int n, double z) {
  FIREFLEET_THROW_UNLESS(n >= 0 && k >= 0 && k <= n, "Wilson interval of ", k, " / ", n);
  if (n == 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z / (1.0 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  // At k = 0 or k = n one end is exactly 0 or 1; rounding must not put it past the estimate.
  return {k == 0 ? 0.0 : std::max(0.0, std::min(p, centre - half)),
          k == n ? 1.0 : std::min(1.0, std::max(p, centre + half))};
}

std::string ShareWithInterval(const char* name, int k, int n) {
  const Interval ci = WilsonInterval(k, n);
  char b[96];
  std::snprintf(b, sizeof(b), "%s %.1f%% [%.1f, %.1f]", name, n > 0 ? 100.0 * k / n : 0.0,
                100.0 * ci.lo, 100.0 * ci.hi);
  return b;
}

FSeries FSeriesFromEvalJson(const nlohmann::json& j, const std::string& label) {
  FIREFLEET_THROW_UNLESS(j.is_object() && j.contains("f") && j["f"].is_array(),
                         "eval JSON '", label, "' has no 'f' array (write it with firefleet eval --json)");
  FSeries s;
  s.label = label;
  for (size_t i = 0; i < j["f"].size(); ++i) {
    const nlohmann::json& v = j["f"][i];
    FIREFLEET_THROW_UNLESS(v.is_number(), "eval JSON '", label, "': f[", i, "] is not a number");
    const double f = v.get<double>();
    FIREFLEET_THROW_UNLESS(f >= 0.0 && f <= 1.0, "eval JSON '", label, "': f[", i, "] = ", f,
                           " is outside [0, 1]");
    s.f.push_back(f);
  }
  FIREFLEET_THROW_UNLESS(!s.f.empty(), "eval JSON '", label, "' has no episodes");
  return s;
}

void WriteFDistributionPlot(const std::vector<FSeries>& series, const std::string& path,
                            const PlotOptions& o) {
  FIREFLEET_THROW_UNLESS(!series.empty(), "nothing to plot");
  FIREFLEET_THROW_UNLESS(o.bins >= 2 && o.bins <= 1000, "bins must be 2..1000, got ", o.bins);
  Canvas c(o.width_px, o.height_px);
  cairo_t* cr = c.cr;
  const double left = 70, right = o.width_px - 20, bottom = o.height_px - 60;
  // Room for the title and one legend line per series above the plot.
  const double top = 46 + 18 * static_cast<double>(series.size());
  FIREFLEET_THROW_UNLESS(bottom - top >= 60, "plot height ", o.height_px, " px leaves no room for ",
                         series.size(), " series; raise --height");

  // Bin counts per series; the y range covers the tallest bin's interval.
  std::vector<std::vector<int>> counts;
  double ymax = 0.0;
  for (const FSeries& s : series) {
    FIREFLEET_THROW_UNLESS(!s.f.empty(), "series '", s.label, "' has no values");
    std::vector<int> h(o.bins, 0);
    for (double f : s.f) ++h[std::min(o.bins - 1, static_cast<int>(f * o.bins))];
    const int n = static_cast<int>(s.f.size());
    for (int k : h) ymax = std::max(ymax, WilsonInterval(k, n).hi);
    counts.push_back(std::move(h));
  }
  const double ystep = NiceStep(ymax, 5);
  const double ytop = std::ceil(ymax / ystep + 1e-9) * ystep;
  auto X = [&](double f) { return left + f * (right - left); };
  auto Y = [&](double v) { return bottom - v / ytop * (bottom - top); };

  // Outcome regions and the 0.2 / 0.8 thresholds.
  cairo_set_source_rgb(cr, 0.96, 0.93, 0.93);
  cairo_rectangle(cr, X(0), top, X(0.2) - X(0), bottom - top);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0.93, 0.97, 0.93);
  cairo_rectangle(cr, X(0.8), top, X(1) - X(0.8), bottom - top);
  cairo_fill(cr);

  // Grid and axes.
  cairo_set_font_size(cr, 12);
  cairo_set_line_width(cr, 1);
  for (int i = 0; i <= 10; ++i) {
    const double f = i / 10.0;
    cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
    cairo_move_to(cr, X(f), top);
    cairo_line_to(cr, X(f), bottom);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    char b[16];
    std::snprintf(b, sizeof(b), "%.1f", f);
    Text(cr, b, X(f), bottom + 16, 0.5);
  }
  for (double v = 0; v <= ytop + 1e-9; v += ystep) {
    cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
    cairo_move_to(cr, left, Y(v));
    cairo_line_to(cr, right, Y(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    Text(cr, Percent(v), left - 6, Y(v) + 4, 1.0);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);
  Text(cr, "f = fraction of healthy trees at the end of the episode", (left + right) / 2,
       bottom + 36, 0.5);
  cairo_save(cr);
  cairo_translate(cr, 16, (top + bottom) / 2);
  cairo_rotate(cr, -M_PI / 2);
  Text(cr, "share of episodes per bin", 0, 0, 0.5);
  cairo_restore(cr);

  // Bars: filled translucent, outlined, so that several series stay readable.
  const double bw = (right - left) / o.bins;
  for (size_t k = 0; k < series.size(); ++k) {
    const unsigned colour = kSeriesColours[k % std::size(kSeriesColours)];
    const double n = static_cast<double>(series[k].f.size());
    for (int b = 0; b < o.bins; ++b) {
      if (counts[k][b] <= 0) continue;
      const double share = counts[k][b] / n;
      cairo_rectangle(cr, left + b * bw, Y(share), bw, bottom - Y(share));
      Hex(cr, colour);
      cairo_save(cr);
      cairo_clip_preserve(cr);
      cairo_paint_with_alpha(cr, series.size() > 1 ? 0.35 : 0.8);
      cairo_restore(cr);
      Hex(cr, colour);
      cairo_set_line_width(cr, 1.2);
      cairo_stroke(cr);
    }
  }
  // Error bars: each bin's 95 % Wilson interval (bins with no episode included: their upper
  // end says how rare the bin may still be), side by side when series overlay.
  cairo_set_line_width(cr, 1.0);
  for (size_t k = 0; k < series.size(); ++k) {
    const int n = static_cast<int>(series[k].f.size());
    const double dx = bw * (static_cast<double>(k + 1) / (series.size() + 1) - 0.5);
    const double cap = std::max(2.0, std::min(6.0, 0.5 * bw));
    for (int b = 0; b < o.bins; ++b) {
      if (counts[k][b] == 0 && n >= 30) continue;  // a bar to 3.7 / n: clutter, no news
      const Interval ci = WilsonInterval(counts[k][b], n);
      const double x = left + (b + 0.5) * bw + dx;
      // The series' colour at 55 % brightness: dark enough to read on its own bar.
      const unsigned c = kSeriesColours[k % std::size(kSeriesColours)];
      Hex(cr, ((((c >> 16) & 0xFF) * 55 / 100) << 16) | ((((c >> 8) & 0xFF) * 55 / 100) << 8) |
                  ((c & 0xFF) * 55 / 100));
      VWhisker(cr, x, Y(ci.lo), Y(ci.hi), cap);
    }
  }

  // Thresholds.
  const double dash[] = {6, 4};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 2);
  cairo_set_source_rgb(cr, 0.6, 0, 0);
  for (double f : {0.2, 0.8}) {
    cairo_move_to(cr, X(f), top);
    cairo_line_to(cr, X(f), bottom);
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_font_size(cr, 12);
  Text(cr, "loss", X(0.1), top + 16, 0.5);
  Text(cr, "limited", X(0.5), top + 16, 0.5);
  Text(cr, "win", X(0.9), top + 16, 0.5);

  // Title and legend: label, episodes and outcome shares (counted, with their 95 % Wilson
  // intervals) per series, above the plot.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  size_t total = 0;
  for (const FSeries& s : series) total += s.f.size();
  char head[160];
  std::snprintf(head, sizeof(head), "%s (%zu episodes; error bars and [ ]: 95%% Wilson intervals)",
                o.title.empty() ? "Distribution of f" : o.title.c_str(), total);
  Text(cr, head, 10, 24);
  cairo_set_font_size(cr, 12);
  for (size_t k = 0; k < series.size(); ++k) {
    const FSeries& s = series[k];
    const OutcomeCounts c = CountOutcomes(s.f);
    const int n = c.episodes();
    const std::string b = s.label + ", " + std::to_string(n) + " episodes: " +
                          ShareWithInterval("loss", c.loss, n) + ", " +
                          ShareWithInterval("limited", c.limited, n) + ", " +
                          ShareWithInterval("win", c.win, n);
    const double y = 46 + 18 * static_cast<double>(k);
    Hex(cr, kSeriesColours[k % std::size(kSeriesColours)]);
    cairo_rectangle(cr, 10, y - 10, 12, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    Text(cr, b, 28, y);
  }
  c.Save(path);
}

std::vector<Table2Bar> Table2BarsFromJson(const nlohmann::json& j) {
  FIREFLEET_THROW_UNLESS(j.is_object() && j.contains("cells") && j["cells"].is_array(),
                         "table2 JSON has no 'cells' array (write it with firefleet table2 --json)");
  std::vector<Table2Bar> bars;
  for (size_t i = 0; i < j["cells"].size(); ++i) {
    const nlohmann::json& c = j["cells"][i];
    FIREFLEET_THROW_UNLESS(c.is_object(), "table2 cell ", i, " is not an object");
    for (const char* key : {"experiment", "agents", "fires", "capacity"}) {
      FIREFLEET_THROW_UNLESS(c.contains(key) && c[key].is_number_integer(), "table2 cell ", i,
                             ": field '", key, "' is missing or not an integer");
    }
    for (const char* key : {"refill", "policy"}) {
      FIREFLEET_THROW_UNLESS(c.contains(key) && c[key].is_string(), "table2 cell ", i,
                             ": field '", key, "' is missing or not a string");
    }
    Table2Bar b;
    char label[200];
    const int fires = c["fires"].get<int>();
    std::snprintf(label, sizeof(label), "exp %d  %3d UAVs  %dx%d  cap %d  %s  %s",
                  c["experiment"].get<int>(), c["agents"].get<int>(), fires, fires,
                  c["capacity"].get<int>(), c["refill"].get<std::string>().c_str(),
                  c["policy"].get<std::string>().c_str());
    b.label = label;
    b.loss = FractionField(c, "loss", i);
    b.limited = FractionField(c, "limited", i);
    b.win = FractionField(c, "win", i);
    if (c.contains("episodes")) {
      FIREFLEET_THROW_UNLESS(c["episodes"].is_number_integer() && c["episodes"].get<int>() >= 1,
                             "table2 cell ", i, ": episodes must be a positive integer");
      b.episodes = c["episodes"].get<int>();
      b.label += "  n " + std::to_string(b.episodes);
    }
    b.paper_loss = PaperField(c, "paper_loss", i);
    b.paper_limited = PaperField(c, "paper_limited", i);
    b.paper_win = PaperField(c, "paper_win", i);
    bars.push_back(std::move(b));
  }
  FIREFLEET_THROW_UNLESS(!bars.empty(), "table2 JSON has no cells");
  return bars;
}

void WriteTable2Chart(const std::vector<Table2Bar>& bars, const std::string& path,
                      const PlotOptions& o) {
  FIREFLEET_THROW_UNLESS(!bars.empty(), "nothing to plot");
  const double row_h = 34, bar_h = 13, top = 86, label_w = 380;
  const int height = static_cast<int>(top + row_h * bars.size() + 40);
  Canvas c(o.width_px, height);
  cairo_t* cr = c.cr;
  const double left = label_w, right = o.width_px - 20;
  auto X = [&](double v) { return left + v * (right - left); };

  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  Text(cr, o.title.empty() ? "Table II: ours (upper bar) and the paper's (lower bar)" : o.title, 10,
       24);
  cairo_set_font_size(cr, 12);
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  Text(cr, "whiskers: 95% Wilson intervals of our loss share (red) and win share (blue), from n "
           "episodes per cell",
       10, 66);
  // Legend.
  cairo_set_font_size(cr, 12);
  double lx = 10;
  for (auto [name, colour] : {std::pair{"loss (f <= 0.2)", kLossColour},
                              std::pair{"limited", kLimitedColour},
                              std::pair{"win (f > 0.8)", kWinColour}}) {
    Hex(cr, colour);
    cairo_rectangle(cr, lx, 36, 12, 12);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    Text(cr, name, lx + 16, 47);
    lx += 130;
  }
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  Text(cr, "hatched: no published number", lx, 47);

  // Percent grid.
  cairo_set_line_width(cr, 1);
  for (int i = 0; i <= 10; ++i) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, X(i / 10.0), top - 6);
    cairo_line_to(cr, X(i / 10.0), top + row_h * bars.size());
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    Text(cr, std::to_string(i * 10) + "%", X(i / 10.0), top + row_h * bars.size() + 16, 0.5);
  }

  auto stacked = [&](double y, double loss, double limited, double win) {
    double x = 0;
    for (auto [v, colour] : {std::pair{loss, kLossColour}, std::pair{limited, kLimitedColour},
                             std::pair{win, kWinColour}}) {
      Hex(cr, colour);
      cairo_rectangle(cr, X(x), y, X(x + v) - X(x), bar_h);
      cairo_fill(cr);
      x += v;
    }
    // The win share, written where it fits.
    cairo_set_font_size(cr, 10);
    if (win >= 0.12) {
      cairo_set_source_rgb(cr, 1, 1, 1);
      Text(cr, Percent(win), X(1) - 3, y + bar_h - 3, 1.0);  // clear of the whisker
    }
    if (loss >= 0.12) {
      cairo_set_source_rgb(cr, 1, 1, 1);
      Text(cr, Percent(loss), X(0) + 3, y + bar_h - 3);
    }
  };
  for (size_t i = 0; i < bars.size(); ++i) {
    const Table2Bar& b = bars[i];
    const double y = top + row_h * i;
    if (i > 0 && b.label.substr(0, 6) != bars[i - 1].label.substr(0, 6)) {
      cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
      cairo_move_to(cr, 10, y - 3);
      cairo_line_to(cr, right, y - 3);
      cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 12);
    Text(cr, b.label, 10, y + bar_h + 5);
    stacked(y, b.loss, b.limited, b.win);
    if (b.episodes > 0) {
      // Whiskers at the loss / limited and limited / win boundaries of our bar.
      const int n = b.episodes;
      const Interval loss = WilsonInterval(static_cast<int>(std::lround(b.loss * n)), n);
      const Interval win = WilsonInterval(static_cast<int>(std::lround(b.win * n)), n);
      cairo_set_line_width(cr, 1.5);
      cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
      HWhisker(cr, X(loss.lo), X(loss.hi), y + bar_h / 2, bar_h - 3);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.75);
      HWhisker(cr, X(1 - win.hi), X(1 - win.lo), y + bar_h / 2, bar_h - 3);
      cairo_set_line_width(cr, 1);
    }
    if (b.paper_loss && b.paper_limited && b.paper_win) {
      stacked(y + bar_h + 2, *b.paper_loss, *b.paper_limited, *b.paper_win);
    } else {
      // Hatching where the paper has no number.
      cairo_save(cr);
      cairo_rectangle(cr, X(0), y + bar_h + 2, X(1) - X(0), bar_h);
      cairo_clip(cr);
      cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
      for (double x = X(0) - bar_h; x < X(1); x += 8) {
        cairo_move_to(cr, x, y + 2 * bar_h + 2);
        cairo_line_to(cr, x + bar_h, y + bar_h + 2);
      }
      cairo_stroke(cr);
      cairo_restore(cr);
    }
  }
  c.Save(path);
}

}  // namespace firefleet::viz
