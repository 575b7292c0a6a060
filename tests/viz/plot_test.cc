// Charts from eval / table2 JSON: inputs are validated, and the PNGs put the bars and the
// outcome thresholds where they belong.
#include <cairo.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "runtime/core/check.h"
#include "tests/viz/error_of.h"
#include "tests/viz/temp_dir.h"
#include "tools/viz/plots.h"

namespace firefleet::viz {
namespace {

std::string TempPath(const std::string& name) { return testing::TempPath("plot", name); }

unsigned PixelAt(cairo_surface_t* s, int x, int y) {
  const unsigned char* d = cairo_image_surface_get_data(s);
  return *reinterpret_cast<const std::uint32_t*>(d + y * cairo_image_surface_get_stride(s) + 4 * x) &
         0xFFFFFF;
}

using testing::ErrorOf;

TEST(PlotInput, EvalJsonNeedsFractionsInRange) {
  EXPECT_EQ(FSeriesFromEvalJson(nlohmann::json{{"f", {0.1, 0.9}}}, "a").f.size(), 2u);
  EXPECT_NE(ErrorOf([] { FSeriesFromEvalJson(nlohmann::json{{"mean_f", 0.3}}, "a"); })
                .find("no 'f' array"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { FSeriesFromEvalJson(nlohmann::json{{"f", {0.1, 1.5}}}, "a"); })
                .find("f[1] = 1.5 is outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { FSeriesFromEvalJson(nlohmann::json{{"f", {0.1, "x"}}}, "a"); })
                .find("f[1] is not a number"),
            std::string::npos);
}

nlohmann::json Cell(double loss, double limited, double win, bool paper) {
  nlohmann::json c = {{"experiment", 1}, {"agents", 10},     {"fires", 4},
                      {"capacity", 0},   {"refill", "station"}, {"policy", "heuristic"},
                      {"loss", loss},    {"limited", limited}, {"win", win}};
  c["paper_loss"] = paper ? nlohmann::json(0.619) : nlohmann::json(nullptr);
  c["paper_limited"] = paper ? nlohmann::json(0.002) : nlohmann::json(nullptr);
  c["paper_win"] = paper ? nlohmann::json(0.379) : nlohmann::json(nullptr);
  return c;
}

TEST(PlotInput, Table2CellsKeepMissingPaperNumbersMissing) {
  const nlohmann::json j = {{"cells", {Cell(0.5, 0.1, 0.4, true), Cell(1, 0, 0, false)}}};
  const std::vector<Table2Bar> bars = Table2BarsFromJson(j);
  ASSERT_EQ(bars.size(), 2u);
  EXPECT_DOUBLE_EQ(*bars[0].paper_win, 0.379);
  EXPECT_FALSE(bars[1].paper_win.has_value());
  EXPECT_NE(bars[0].label.find("10 UAVs"), std::string::npos);
  nlohmann::json bad = j;
  bad["cells"][1]["win"] = 7;
  EXPECT_NE(ErrorOf([&] { Table2BarsFromJson(bad); }).find("table2 cell 1: win = 7"),
            std::string::npos);
}

TEST(Table2Chart, BarsAreColouredByOutcome) {
  const std::vector<Table2Bar> bars =
      Table2BarsFromJson({{"cells", {Cell(1, 0, 0, true), Cell(0, 0, 1, false)}}});
  PlotOptions o;
  const std::string path = TempPath("t2.png");
  WriteTable2Chart(bars, path, o);
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  ASSERT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(s), o.width_px);
  EXPECT_EQ(cairo_image_surface_get_height(s), 86 + 34 * 2 + 40);
  // Layout of WriteTable2Chart: bars from x = 380 to width - 20, rows 34 px from y = 86,
  // our bar 13 px high, the paper's 2 px below it.
  const int mid_x = (380 + o.width_px - 20) / 2 + 40;
  EXPECT_EQ(PixelAt(s, mid_x, 86 + 6), kLossColour);        // ours: all loss
  EXPECT_EQ(PixelAt(s, mid_x + 150, 86 + 15 + 6), kWinColour);  // paper: 37.9% win at the right
  EXPECT_EQ(PixelAt(s, mid_x, 86 + 34 + 6), kWinColour);    // ours: all win
  cairo_surface_destroy(s);
}

TEST(FDistributionPlot, ThresholdLinesAndSize) {
  FSeries s{"x", {0.01, 0.02, 0.05, 0.5, 0.95, 0.97}};
  PlotOptions o;
  const std::string path = TempPath("f.png");
  WriteFDistributionPlot({s}, path, o);
  cairo_surface_t* img = cairo_image_surface_create_from_png(path.c_str());
  ASSERT_EQ(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(img), o.width_px);
  EXPECT_EQ(cairo_image_surface_get_height(img), o.height_px);
  // Plot area x from 70 to width - 20; the dashed threshold lines are 2 px wide, dark red.
  for (double f : {0.2, 0.8}) {
    const int x = static_cast<int>(70 + f * (o.width_px - 20 - 70)) - 1;
    EXPECT_EQ(PixelAt(img, x, 46 + 18 + 2), 0x990000u) << "f " << f;  // a dash at the top
  }
  cairo_surface_destroy(img);
  EXPECT_THROW(WriteFDistributionPlot({}, path, o), Error);
}

// Outcome shares are counted: they add up to the episodes and none is negative, at the
// thresholds too (f = 0.2 is a loss, f = 0.8 limited).
TEST(Outcomes, CountsAddUpAndTheLimitedShareIsNeverNegative) {
  const OutcomeCounts c = CountOutcomes({0.0, 0.2, 0.2000001, 0.5, 0.8, 0.8000001, 1.0});
  EXPECT_EQ(c.loss, 2);
  EXPECT_EQ(c.limited, 3);
  EXPECT_EQ(c.win, 2);
  EXPECT_EQ(c.episodes(), 7);
  // 8 losses and 2 wins of 10: 1 - 0.8 - 0.2 is -5.6e-17 in doubles, which the legend used to
  // print as "limited -0.0%".
  std::vector<double> f(8, 0.1);
  f.insert(f.end(), 2, 0.9);
  const double loss = 8 / 10.0, win = 2 / 10.0;
  ASSERT_LT(1.0 - loss - win, 0.0);
  const OutcomeCounts d = CountOutcomes(f);
  EXPECT_EQ(d.limited, 0);
  const std::string text = ShareWithInterval("limited", d.limited, d.episodes());
  EXPECT_EQ(text, "limited 0.0% [0.0, 27.8]");
}

// Wilson 95 % intervals: a published value, the estimate inside, [0, 1] bounds, exact ends at
// 0 and n, and narrower with more episodes at the same share.
TEST(Outcomes, WilsonIntervalsContainTheEstimateAndShrinkWithMoreEpisodes) {
  const Interval half = WilsonInterval(50, 100);
  EXPECT_NEAR(half.lo, 0.4038, 5e-4);
  EXPECT_NEAR(half.hi, 0.5962, 5e-4);
  const Interval none = WilsonInterval(0, 100);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 1.96 * 1.96 / (100 + 1.96 * 1.96), 1e-12);
  EXPECT_EQ(WilsonInterval(100, 100).hi, 1.0);
  for (int k : {0, 1, 7, 50, 93, 99, 100}) {
    const Interval ci = WilsonInterval(k, 100);
    EXPECT_LE(0.0, ci.lo);
    EXPECT_LE(ci.lo, k / 100.0) << k;
    EXPECT_LE(k / 100.0, ci.hi) << k;
    EXPECT_LE(ci.hi, 1.0);
  }
  double width = 2.0;
  for (int n : {10, 100, 1000, 10000}) {
    const Interval ci = WilsonInterval(3 * n / 10, n);  // 30 % at every n
    EXPECT_LT(ci.hi - ci.lo, width) << n;
    width = ci.hi - ci.lo;
  }
  EXPECT_NEAR(width, 2 * 1.96 * std::sqrt(0.3 * 0.7 / 10000), 2e-4);  // the normal limit
  EXPECT_THROW(WilsonInterval(5, 4), Error);
}

// The legend of the f distribution names the episodes and the intervals; with a bin share of
// 1/6 the error bar of that bin reaches above the bar (Wilson upper end of 1/6 is 0.56).
TEST(FDistributionPlot, LegendSwatchAndErrorBarsAboveTheBars) {
  FSeries s{"x", {0.01, 0.02, 0.05, 0.5, 0.95, 0.97}};
  PlotOptions o;
  o.bins = 10;
  const std::string path = TempPath("f_ci.png");
  WriteFDistributionPlot({s}, path, o);
  cairo_surface_t* img = cairo_image_surface_create_from_png(path.c_str());
  ASSERT_EQ(cairo_surface_status(img), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(PixelAt(img, 16, 42), 0x2060C0u);  // the series swatch beside its legend line
  // Bin 5 (f = 0.5) holds 1 of 6: its bar reaches 1/6 of the axis, the error bar (the series'
  // colour, darker) goes on above it at the bin's centre (dx = 0 for one series).
  const double left = 70, right = o.width_px - 20, bottom = o.height_px - 60, top = 46 + 18;
  const double bw = (right - left) / 10;
  const int x = static_cast<int>(left + 5.5 * bw);
  // The y axis tops out at the tick above the tallest interval: 3 of 6 in bin 0, Wilson upper
  // end 0.81, ticks of 0.2, so 1.0.
  const double ytop = 1.0;
  ASSERT_NEAR(WilsonInterval(3, 6).hi, 0.812, 1e-3);
  const int above_bar = static_cast<int>(bottom - (1.0 / 6 + 0.15) / ytop * (bottom - top));
  int dark = 0;
  for (int dx = -1; dx <= 1; ++dx) {
    const unsigned p = PixelAt(img, x + dx, above_bar);
    dark += ((p >> 16) & 0xFF) + ((p >> 8) & 0xFF) + (p & 0xFF) < 600;  // white 765, grid 651
  }
  EXPECT_GE(dark, 1) << "no error bar above the f = 0.5 bin at y " << above_bar;
  cairo_surface_destroy(img);
  // Too many series for the height: one clear error.
  PlotOptions tiny;
  tiny.height_px = 150;
  EXPECT_NE(ErrorOf([&] { WriteFDistributionPlot(std::vector<FSeries>(6, s), path, tiny); })
                .find("raise --height"),
            std::string::npos);
}

// Table II: with the episode count the label says n and our bar gets red and blue whiskers;
// without it there are none.
TEST(Table2Chart, WhiskersOnlyWhereTheEpisodeCountIsKnown) {
  auto reddish = [](const std::string& path) {
    cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
    int n = 0;
    for (int y = 0; y < cairo_image_surface_get_height(s); ++y) {
      for (int x = 0; x < cairo_image_surface_get_width(s); ++x) {
        const unsigned p = PixelAt(s, x, y);
        n += ((p >> 16) & 0xFF) > 170 && ((p >> 8) & 0xFF) < 80 && (p & 0xFF) < 80;
      }
    }
    cairo_surface_destroy(s);
    return n;
  };
  nlohmann::json cell = Cell(0.4, 0.2, 0.4, true);
  const std::string without = TempPath("t2_plain.png");
  WriteTable2Chart(Table2BarsFromJson({{"cells", {cell, cell}}}), without, PlotOptions{});
  cell["episodes"] = 200;
  const std::vector<Table2Bar> bars = Table2BarsFromJson({{"cells", {cell, cell}}});
  EXPECT_EQ(bars[0].episodes, 200);
  EXPECT_NE(bars[0].label.find("n 200"), std::string::npos) << bars[0].label;
  const std::string with = TempPath("t2_ci.png");
  WriteTable2Chart(bars, with, PlotOptions{});
  EXPECT_EQ(reddish(without), 0);
  EXPECT_GT(reddish(with), 10);
  cell["episodes"] = 0;
  EXPECT_NE(ErrorOf([&] { Table2BarsFromJson({{"cells", {cell}}}); }).find("episodes must be"),
            std::string::npos);
}

}  // namespace
}  // namespace firefleet::viz
