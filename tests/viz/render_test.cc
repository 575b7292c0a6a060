// Pictures of episodes: PNG size and colours at known cells, GIF frames that decode, LZW round
// trips, and clear errors for bad input.
#include <cairo.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "runtime/core/check.h"
#include "runtime/core/simulator.h"
#include "tests/viz/gif_decoder.h"
#include "tests/viz/png_reader.h"
#include "tests/viz/temp_dir.h"
#include "tools/viz/episode_renderer.h"

namespace firefleet::viz {
namespace {

using core::Tree;
using testing::Png;

std::string TempPath(const std::string& name) { return testing::TempPath("render", name); }

// The uncontrolled fire (no agents) on 50 x 50, seed 7.
EpisodeView NoAgentEpisode(core::WorldConfig* config_out = nullptr) {
  core::WorldConfig config;
  config.agents = 0;
  core::EpisodeTrace trace;
  core::RunEpisode(config, 7, nullptr, &trace);
  if (config_out) *config_out = config;
  return ViewOfTrace(trace, config.u_limit);
}

EpisodeView HeuristicEpisode(int agents, std::uint64_t seed) {
  core::WorldConfig config;
  config.agents = agents;
  core::HeuristicPolicy policy;
  core::EpisodeTrace trace;
  core::RunEpisode(config, seed, &policy, &trace);
  return ViewOfTrace(trace, config.u_limit);
}

Rgb ColourOf(Tree t) {
  return t == Tree::kHealthy ? kHealthyColour : (t == Tree::kOnFire ? kFireColour : kBurntColour);
}

// True when cell (row, col) is under the station square (drawn 1.5 cells wide).
bool NearStation(const EpisodeView& v, int row, int col) {
  const core::Cell s = core::AgentFrameToCell(v.height, v.station);
  return std::abs(row - s.row) <= 1 && std::abs(col - s.col) <= 1;
}

// `view` drawn with `o` at its end into TempPath(name), read back.
std::unique_ptr<Png> Drawn(const EpisodeView& view, const RenderOptions& o, const std::string& name) {
  const std::string path = TempPath(name);
  WritePng(view, path, o, -1);
  auto png = std::make_unique<Png>(path);
  EXPECT_TRUE(png->ok()) << path;
  return png;
}

TEST(RenderPng, SizeFollowsLatticeMarginHeaderAxesAndKey) {
  const EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  o.cell_px = 10;
  o.margin_cells = 2;
  o.header_px = 24;
  const std::string path = TempPath("size.png");
  WritePng(view, path, o);
  Png png(path);
  ASSERT_TRUE(png.ok());
  // 34 px of y labels, the lattice and margins, 240 px of key; 20 px of x labels below.
  EXPECT_EQ(png.width(), 34 + (50 + 2 * 2) * 10 + 240);
  EXPECT_EQ(png.height(), 24 + (50 + 2 * 2) * 10 + 20);
  // Without axes, key and header: the lattice and its margins alone.
  o.axes = o.key = false;
  o.header_px = 0;
  WritePng(view, path, o);
  Png bare(path);
  EXPECT_EQ(bare.width(), (50 + 2 * 2) * 10);
  EXPECT_EQ(bare.height(), (50 + 2 * 2) * 10);
}

TEST(RenderPng, EveryCellCentreHasTheColourOfItsState) {
  const EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  const Layout layout(view, o);
  const auto drawn = Drawn(view, o, "cells.png");
  const Png& png = *drawn;
  const ForestSnapshot& last = view.forests.back();
  int burnt = 0, checked = 0;
  for (int row = 0; row < view.height; ++row) {
    for (int col = 0; col < view.width; ++col) {
      if (NearStation(view, row, col)) continue;
      const Tree t = last.cells[row * view.width + col];
      burnt += t == Tree::kBurnt;
      ++checked;
      ASSERT_EQ(png.At(layout.CentreX(col), layout.CentreY(row)), ColourOf(t))
          << "cell " << row << "," << col;
    }
  }
  EXPECT_GT(burnt, 2000);  // the uncontrolled fire burns almost everything
  EXPECT_GT(checked, 2400);
  // Around the lattice: the outside colour; the station: its square.
  EXPECT_EQ(png.At(layout.CentreX(-1), layout.CentreY(-1)), kOutsideColour);
  const core::Cell s = core::AgentFrameToCell(view.height, view.station);
  EXPECT_EQ(png.At(layout.CentreX(s.col), layout.CentreY(s.row)), kStationColour);
}

TEST(RenderRgb, HasEveryPixelOfThePngAtTheEndAndAtAGivenStep) {
  const EpisodeView view = HeuristicEpisode(5, 4);
  const RenderOptions o;
  for (const std::int64_t tau : {std::int64_t{-1}, std::int64_t{30}}) {
    const std::string path = TempPath("rgb_" + std::to_string(tau) + ".png");
    WritePng(view, path, o, tau);
    const Png png(path);
    ASSERT_TRUE(png.ok()) << path;
    const RgbImage image = DrawRgb(view, o, tau);
    ASSERT_EQ(image.width, png.width());
    ASSERT_EQ(image.height, png.height());
    ASSERT_EQ(image.pixels.size(), static_cast<size_t>(image.width) * image.height * 3);
    int differ = 0;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const std::uint8_t* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * 3];
        const Rgb want = png.At(x, y);
        differ += p[0] != want.r || p[1] != want.g || p[2] != want.b;
      }
    }
    EXPECT_EQ(differ, 0) << "tau " << tau;
  }
}

TEST(RenderPng, DrawsStateAtAGivenStep) {
  const EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  const Layout layout(view, o);
  const std::string path = TempPath("start.png");
  WritePng(view, path, o, /*tau=*/0);
  Png png(path);
  ASSERT_TRUE(png.ok());
  // At the start only the centred 4 x 4 block (rows/cols 23..26) burns.
  EXPECT_EQ(png.At(layout.CentreX(23), layout.CentreY(23)), kFireColour);
  EXPECT_EQ(png.At(layout.CentreX(26), layout.CentreY(26)), kFireColour);
  EXPECT_EQ(png.At(layout.CentreX(27), layout.CentreY(26)), kHealthyColour);
  EXPECT_EQ(png.At(layout.CentreX(10), layout.CentreY(40)), kHealthyColour);
}

TEST(RenderPng, AgentsAreCirclesInTheirColour) {
  const EpisodeView view = HeuristicEpisode(10, 3);
  RenderOptions o;
  o.trajectories = false;
  const Layout layout(view, o);
  const std::string path = TempPath("agents.png");
  WritePng(view, path, o);
  Png png(path);
  ASSERT_TRUE(png.ok());
  const std::vector<core::Vec2i>& last = view.PosesAt(view.final_tau());
  ASSERT_EQ(last.size(), 10u);
  int checked = 0;
  for (int k = 0; k < 10; ++k) {
    // Only agents that no higher id covers (drawn later) and away from the station.
    bool covered = false;
    for (int j = k + 1; j < 10; ++j) covered |= core::DistanceSquared(last[j], last[k]) <= 4;
    const core::Cell c = layout.CellOf(last[k]);
    if (covered || NearStation(view, c.row, c.col)) continue;
    // Inside the circle, above the id text.
    const double r = 0.8 * o.cell_px;
    EXPECT_EQ(png.At(layout.CentreX(c.col), layout.CentreY(c.row) - 0.7 * r),
              kAgentColours[k % kNumAgentColours])
        << "agent " << k;
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST(RenderGif, OneFramePerModelUpdateThatDecodesToTheForest) {
  const EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  GifOptions g;
  g.steps_per_frame = 6;
  const std::string path = TempPath("fire.gif");
  const int frames = WriteGif(view, path, o, g);
  const int t_final = view.forests.back().t;
  EXPECT_EQ(frames, t_final + 1);  // t = 0 .. t_final

  const testing::DecodedGif gif = testing::DecodeGif(path);
  const Layout layout(view, o);
  ASSERT_EQ(static_cast<int>(gif.frames.size()), frames);
  EXPECT_EQ(gif.width, layout.width_px());
  EXPECT_EQ(gif.height, layout.height_px());
  EXPECT_TRUE(gif.loops);
  EXPECT_EQ(gif.delays_cs.back(), g.final_delay_cs);
  // Frame i shows the forest after i model updates, cell by cell.
  for (int i : {0, frames / 2, frames - 1}) {
    const ForestSnapshot& s = view.ForestAt(static_cast<std::int64_t>(i) * 6);
    ASSERT_EQ(s.t, i);
    for (int row = 0; row < view.height; ++row) {
      for (int col = 0; col < view.width; ++col) {
        if (NearStation(view, row, col)) continue;
        const int x = static_cast<int>(layout.CentreX(col));
        const int y = static_cast<int>(layout.CentreY(row));
        const Rgb got = gif.palette[gif.frames[i][y * gif.width + x]];
        ASSERT_EQ(got, ColourOf(s.cells[row * view.width + col]))
            << "frame " << i << " cell " << row << "," << col;
      }
    }
  }
}

TEST(RenderGif, FramesEverySoManyStepsPlusTheEnd) {
  const EpisodeView view = HeuristicEpisode(10, 3);
  const std::int64_t end = view.final_tau();
  ASSERT_GT(end, 20);
  GifOptions g;
  g.steps_per_frame = 4;
  const std::string path = TempPath("agents.gif");
  const int frames = WriteGif(view, path, RenderOptions{}, g);
  EXPECT_EQ(frames, (end + 3) / 4 + 1);  // tau = 0, 4, 8, ... and the final step
  EXPECT_EQ(static_cast<int>(testing::DecodeGif(path).frames.size()), frames);
}

// Dark (text) pixels in the rectangle [x0, x1) x [y0, y1).
int DarkPixels(const Png& png, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const Rgb c = png.At(x, y);
      n += c.r + c.g + c.b < 300;
    }
  }
  return n;
}

// The key right of the lattice: each entry's symbol has the colour it explains.
TEST(RenderPng, TheKeyShowsEveryColourOfThePicture) {
  const EpisodeView view = HeuristicEpisode(10, 3);
  RenderOptions o;
  const Layout layout(view, o);
  const auto drawn = Drawn(view, o, "key.png");
  const Png& png = *drawn;
  const Rgb expected[] = {kHealthyColour, kFireColour, kBurntColour, kStationColour,
                          kAgentColours[0]};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(png.At(layout.KeySymbolX(), layout.KeySymbolY(i)), expected[i]) << "entry " << i;
  }
  // Every entry has its label: text right of the symbol.
  for (int i = 0; i < 6; ++i) {
    const int y = static_cast<int>(layout.KeySymbolY(i));
    EXPECT_GT(DarkPixels(png, static_cast<int>(layout.KeyLeft()) + 20, y - 6,
                         png.width() - 4, y + 6),
              20)
        << "entry " << i;
  }
}

// Cell coordinates: a tick below the lattice at x = 1, 10, 20, ... and left of it at y = 1, 10,
// ... (agent frame), none in between.
TEST(RenderPng, AxisTicksMarkTheCellCoordinates) {
  const EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  const Layout layout(view, o);
  const auto drawn = Drawn(view, o, "axes.png");
  const Png& png = *drawn;
  const int below = static_cast<int>(layout.AreaBottom()) + 2;
  const int left_of = static_cast<int>(layout.AreaLeft()) - 2;
  for (int x : {1, 10, 20, 30, 40, 50}) {
    EXPECT_EQ(png.At(std::floor(layout.CentreX(x - 1)), below), kTextColour) << "x " << x;
  }
  for (int x : {5, 15, 25}) {
    EXPECT_EQ(png.At(std::floor(layout.CentreX(x - 1)), below), kHeaderColour) << "x " << x;
  }
  for (int y : {1, 10, 20, 30, 40, 50}) {
    EXPECT_EQ(png.At(left_of, std::floor(layout.CentreY(view.height - y))), kTextColour)
        << "y " << y;
  }
  // The labels: text in the strips below and left of the lattice.
  EXPECT_GT(DarkPixels(png, static_cast<int>(layout.AreaLeft()), below + 3,
                       static_cast<int>(layout.AreaRight()), png.height()),
            100);
  EXPECT_GT(DarkPixels(png, 0, static_cast<int>(layout.AreaTop()), left_of - 2,
                       static_cast<int>(layout.AreaBottom())),
            100);
}

// The header: the title's band holds its text (and differs for another title, is white for
// none), the outcome line says what the end was.
TEST(RenderPng, TheHeaderShowsTheTitleAndTheOutcome) {
  EpisodeView view = NoAgentEpisode();
  RenderOptions o;
  const std::string path = TempPath("title.png");
  auto title_band = [&](const std::string& title) {
    view.title = title;
    WritePng(view, path, o);
    Png png(path);
    std::vector<Rgb> band;
    for (int y = 3; y < 20; ++y) {
      for (int x = 0; x < png.width(); ++x) band.push_back(png.At(x, y));
    }
    return std::make_pair(band, DarkPixels(png, 0, 3, png.width(), 20));
  };
  const auto [none, none_dark] = title_band("");
  const auto [a, a_dark] = title_band("heuristic, 10 UAVs, seed 3, forest 50x50, fire 4x4");
  const auto [b, b_dark] = title_band("madqn, 10 UAVs, seed 1, forest 50x50, fire 4x4");
  EXPECT_EQ(none_dark, 0);
  EXPECT_GT(a_dark, 200);
  EXPECT_NE(a, b);
  // The uncontrolled fire is lost; the line gives f, t_final and tau_final.
  const std::string outcome = OutcomeText(view);
  const ForestSnapshot& last = view.forests.back();
  EXPECT_EQ(outcome.rfind("outcome: loss (f 0.", 0), 0u) << outcome;
  EXPECT_NE(outcome.find("t_final " + std::to_string(last.t)), std::string::npos) << outcome;
  EXPECT_NE(outcome.find("tau_final " + std::to_string(view.final_tau())), std::string::npos);
  Png png(path);
  EXPECT_GT(DarkPixels(png, 0, o.header_px - 24, png.width(), o.header_px - 9), 200);
}

// The default trail is short: every pixel of an agent's exact colour in the lattice area lies
// on its last kAutoTrailUpdates model updates of path (or its disc); with the whole path
// (trail 0) some do not. Drawn without antialiasing, so that no blend of black text on white
// matches the grey agent's colour.
TEST(RenderPng, TheDefaultTrailShowsOnlyTheLastModelUpdates) {
  const EpisodeView view = HeuristicEpisode(10, 3);
  ASSERT_GT(view.final_tau(), 100);
  auto stray_pixels = [&](const RenderOptions& o) {
    const Layout layout(view, o);
    const auto drawn = Drawn(view, o, "trail.png");
    const Png& png = *drawn;
    const std::int64_t end =
        std::min<std::int64_t>(view.final_tau(), static_cast<std::int64_t>(view.poses.size()) - 1);
    const std::int64_t first = end - TrailSteps(view, RenderOptions{});
    int stray = 0;
    for (int y = static_cast<int>(layout.AreaTop()); y < layout.AreaBottom(); ++y) {
      for (int x = static_cast<int>(layout.AreaLeft()); x < layout.AreaRight(); ++x) {
        const Rgb c = png.At(x, y);
        for (int k = 0; k < 10; ++k) {
          if (!(c == kAgentColours[k])) continue;
          // Near a cell centre of one of agent k's last poses?
          bool near = false;
          for (std::int64_t i = first; i <= end && !near; ++i) {
            const core::Cell cell = layout.CellOf(view.poses[static_cast<size_t>(i)][k]);
            near = std::abs(x - layout.CentreX(cell.col)) <= 1.5 * o.cell_px &&
                   std::abs(y - layout.CentreY(cell.row)) <= 1.5 * o.cell_px;
          }
          stray += !near;
        }
      }
    }
    return stray;
  };
  RenderOptions o;
  o.antialias = false;
  EXPECT_EQ(TrailSteps(view, o), kAutoTrailUpdates * 6);
  EXPECT_EQ(stray_pixels(o), 0);
  o.trail_steps = 0;
  EXPECT_GT(stray_pixels(o), 100);
}

// The GIF's clock: the header's clock line changes from frame to frame, and the progress bar
// grows with tau to the full width at the last frame.
TEST(RenderGif, TheClockChangesBetweenFramesAndTheBarGrows) {
  const EpisodeView view = HeuristicEpisode(10, 3);
  RenderOptions o;
  GifOptions g;
  g.steps_per_frame = 6;
  const std::string path = TempPath("clock.gif");
  WriteGif(view, path, o, g);
  const testing::DecodedGif gif = testing::DecodeGif(path);
  const Layout layout(view, o);
  ASSERT_GE(gif.frames.size(), 5u);
  auto clock_line = [&](size_t i) {
    std::vector<std::uint8_t> band;
    for (int y = layout.header_px() - 24; y < layout.header_px() - 9; ++y) {
      for (int x = 0; x < gif.width; ++x) band.push_back(gif.frames[i][y * gif.width + x]);
    }
    return band;
  };
  auto bar = [&](size_t i) {
    const int y = static_cast<int>(layout.ClockTop()) + 2;
    int n = 0;
    for (int x = 0; x < gif.width; ++x) n += gif.palette[gif.frames[i][y * gif.width + x]] == kClockColour;
    return n;
  };
  EXPECT_NE(clock_line(1), clock_line(2));
  EXPECT_NE(clock_line(2), clock_line(3));
  EXPECT_EQ(bar(0), 0);
  for (size_t i = 1; i < gif.frames.size(); ++i) EXPECT_GT(bar(i), bar(i - 1)) << "frame " << i;
  EXPECT_EQ(bar(gif.frames.size() - 1), static_cast<int>(layout.ClockWidth()));
}

TEST(Lzw, RoundTripsRunsNoiseAndTableResets) {
  std::mt19937 rng(5);
  for (size_t n : {1u, 2u, 255u, 256u, 257u, 511u, 512u, 513u, 4000u, 100000u, 300000u}) {
    for (int alphabet : {1, 2, 7, 256}) {
      std::vector<std::uint8_t> v(n);
      for (size_t i = 0; i < n; ++i) {
        // Runs of random length so that both long strings and table growth occur.
        v[i] = (i > 0 && rng() % 4 != 0) ? v[i - 1] : static_cast<std::uint8_t>(rng() % alphabet);
      }
      const std::vector<std::uint8_t> code = LzwEncode(v);
      EXPECT_EQ(testing::LzwDecode(code, 8, n), v) << "n " << n << " alphabet " << alphabet;
    }
  }
  // Pure noise fills the 4096-entry table many times over.
  std::vector<std::uint8_t> noise(200000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(testing::LzwDecode(LzwEncode(noise), 8, noise.size()), noise);
}

TEST(RenderErrors, InconsistentViewIsAClearError) {
  EpisodeView view = NoAgentEpisode();
  view.forests[1].cells.pop_back();
  try {
    view.Validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("forest frame 1 has 2499 cells"), std::string::npos)
        << e.what();
  }
}

TEST(RenderErrors, UnwritablePathIsAClearError) {
  const EpisodeView view = NoAgentEpisode();
  EXPECT_THROW(WritePng(view, "/nonexistent-dir/x.png", RenderOptions{}), Error);
  EXPECT_THROW(WriteGif(view, "/nonexistent-dir/x.gif", RenderOptions{}, GifOptions{}), Error);
  RenderOptions bad;
  bad.cell_px = 0;
  EXPECT_THROW(Layout(view, bad), Error);
}

}  // namespace
}  // namespace firefleet::viz

namespace firefleet::viz {
namespace {

// Pixels of `colour` in a drawn picture, inside [x0, x1) x [y0, y1).
int CountColour(const RgbImage& image, Rgb colour, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) {
      const std::uint8_t* p = &image.pixels[(static_cast<std::size_t>(y) * image.width + x) * 3];
      n += p[0] == colour.r && p[1] == colour.g && p[2] == colour.b;
    }
  }
  return n;
}

// Issue 25's worlds in the picture: the wind as an arrow of the key, the terrain as contour
// lines on the cell edges (every cell centre keeps its tree colour), several ignitions outlined;
// a world without them draws none of the three.
TEST(Render, WindTerrainAndIgnitionsAreDrawnAndOnlyWhenThere) {
  core::WorldConfig config;
  config.agents = 0;
  config.fires = 2;
  config.ignitions = 3;
  config.forest.wind_speed = 8.0;
  config.forest.wind_direction = 90.0;
  std::vector<double> elevation(50 * 50);
  for (int row = 0; row < 50; ++row) {
    for (int col = 0; col < 50; ++col) elevation[row * 50 + col] = 2.0 * col;  // a slope to +x
  }
  config.forest.terrain = std::make_shared<const core::Terrain>(50, 50, elevation, 10.0);
  core::EpisodeTrace trace;
  core::RunEpisode(config, 3, nullptr, &trace);
  EpisodeView view = ViewOfTrace(trace, config.u_limit);
  EpisodeView plain = view;
  ShowWorld(config, view);
  RenderOptions o;
  const Layout l(view, o);
  const RgbImage with = DrawRgb(view, o, 0);
  const RgbImage without = DrawRgb(plain, o, 0);
  const int area[4] = {static_cast<int>(l.AreaLeft()), static_cast<int>(l.AreaTop()),
                       static_cast<int>(l.AreaRight()), static_cast<int>(l.AreaBottom())};
  const int key[4] = {static_cast<int>(l.KeyLeft()), 0, with.width, with.height};
  EXPECT_GT(CountColour(with, kContourColour, area[0], area[1], area[2], area[3]), 100);
  EXPECT_GT(CountColour(with, kIgnitionColour, area[0], area[1], area[2], area[3]), 30);
  EXPECT_GT(CountColour(with, kWindColour, key[0], key[1], key[2], key[3]), 10);
  // The slope runs along x: the contours are vertical, 6 or so over the 98 m of the range.
  for (const Rgb c : {kContourColour, kIgnitionColour, kWindColour}) {
    EXPECT_EQ(CountColour(without, c, 0, 0, without.width, without.height), 0);
  }
  // Every cell centre keeps its tree's colour (but the station's cell).
  const ForestSnapshot& start = view.ForestAt(0);
  const core::Cell station = l.CellOf(view.station);
  for (int row = 0; row < 50; ++row) {
    for (int col = 0; col < 50; ++col) {
      if (row == station.row && col == station.col) continue;
      const int x = static_cast<int>(l.CentreX(col)), y = static_cast<int>(l.CentreY(row));
      EXPECT_EQ(CountColour(with, TreeColour(start.cells[row * 50 + col]), x, y, x + 1, y + 1), 1)
          << "cell " << row << ", " << col;
    }
  }
}

}  // namespace
}  // namespace firefleet::viz
