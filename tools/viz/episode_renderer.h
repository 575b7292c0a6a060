// Draws an episode like Fig. 1 and 6 of the paper with cairo: healthy trees green, burning trees
// red, burnt trees black, the base station as a square, each UAV as a circle with its id and its
// trajectory as a line. Writes the final state as PNG and the run as an animated GIF.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/viz/episode_view.h"
#include "tools/viz/gif_writer.h"

typedef struct _cairo cairo_t;

namespace firefleet::viz {

// Colours of the picture (exact in both the PNG and the GIF at the centre of a cell).
inline constexpr Rgb kHealthyColour{40, 140, 50};
inline constexpr Rgb kFireColour{225, 35, 30};
inline constexpr Rgb kBurntColour{20, 20, 20};
inline constexpr Rgb kOutsideColour{232, 232, 228};  // around the lattice
inline constexpr Rgb kStationColour{60, 90, 200};
inline constexpr Rgb kHeaderColour{255, 255, 255};
inline constexpr Rgb kTextColour{0, 0, 0};
// Agent k is drawn in kAgentColours[k % kNumAgentColours].
inline constexpr int kNumAgentColours = 10;
extern const Rgb kAgentColours[kNumAgentColours];
// The colour of a tree state: kHealthyColour, kFireColour or kBurntColour.
Rgb TreeColour(core::Tree t);

inline constexpr Rgb kContourColour{250, 240, 190};  // terrain contours on the cell edges
inline constexpr Rgb kIgnitionColour{255, 200, 0};   // the outline of each initial fire block
inline constexpr Rgb kWindColour{30, 30, 120};       // the wind arrow of the key
inline constexpr Rgb kClockColour{70, 70, 70};      // the GIF's progress bar, ticks
inline constexpr Rgb kClockTrackColour{205, 205, 200};  // the rest of the progress bar

struct RenderOptions {
  int cell_px = 10;        // side of one lattice cell in pixels, 2..64
  int margin_cells = 2;    // empty cells drawn around the lattice (agents may fly outside it)
  int max_outside = 12;    // agents farther than this many cells out are drawn at that distance
  bool trajectories = true;
  // Draw only the last this many steps of each path: 0 = the whole path, kAutoTrail = the last
  // kAutoTrailUpdates model updates (view.steps_per_update() steps each).
  int trail_steps = -1;
  bool antialias = true;   // the GIF is always drawn without, so it needs no dithering
  int header_px = 48;      // title, outcome / clock and progress bar above the lattice (0 = none)
  bool axes = true;        // cell coordinates (agent frame x, y) left of and below the lattice
  bool key = true;         // the colour key right of the lattice
};
inline constexpr int kAutoTrail = -1;
inline constexpr int kAutoTrailUpdates = 4;
// The trail length DrawEpisode uses for `options` on `view` (kAutoTrail resolved).
int TrailSteps(const EpisodeView& view, const RenderOptions& options);

// Where things go on the canvas. Fixed for a whole episode so that GIF frames line up.
//   header (full width) | axis  lattice-with-margins  key
//                       |       x axis
class Layout {
 public:
  Layout(const EpisodeView& view, const RenderOptions& options);

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  int cell_px() const { return cell_px_; }
  int header_px() const { return header_px_; }
  // Pixel of the top-left corner of lattice cell (row, col); the cell spans cell_px pixels.
  double CellLeft(int col) const { return left_px_ + (col - col_lo_) * cell_px_; }
  double CellTop(int row) const { return header_px_ + (row - row_lo_) * cell_px_; }
  // Pixel at the centre of lattice cell (row, col).
  double CentreX(int col) const { return CellLeft(col) + 0.5 * cell_px_; }
  double CentreY(int row) const { return CellTop(row) + 0.5 * cell_px_; }
  // Lattice cell of an agent-frame point, clamped to the drawn area.
  core::Cell CellOf(core::Vec2i p) const;
  // The drawn area (lattice and margins): left, top, right, bottom pixel edges.
  double AreaLeft() const { return left_px_; }
  double AreaRight() const { return CellLeft(col_hi_ + 1); }
  double AreaTop() const { return header_px_; }
  double AreaBottom() const { return CellTop(row_hi_ + 1); }
  // Left edge and top of the colour key (one entry per kKeyRowPx row).
  double KeyLeft() const { return AreaRight() + 14; }
  double KeyTop() const { return header_px_ + 6; }
  // Centre of the symbol of key entry i (healthy, on fire, burnt, station, UAV, trail).
  double KeySymbolX() const;
  double KeySymbolY(int i) const;
  // Progress bar of the header (the clock): left, top, width, height.
  double ClockLeft() const { return 4; }
  double ClockTop() const { return header_px_ - 8; }
  double ClockWidth() const { return width_px_ - 8; }
  double ClockHeight() const { return 5; }

 private:
  int height_;
  int cell_px_;
  int header_px_;
  int left_px_ = 0;    // y axis strip
  int bottom_px_ = 0;  // x axis strip
  int key_px_ = 0;
  int row_lo_, row_hi_, col_lo_, col_hi_;
  int width_px_;
  int height_px_;
};

// Draws the state at agent step `tau` (forest current at tau, agents at their tau poses, their
// last TrailSteps() steps) on `cr`, whose target is layout.width_px() x height_px(). The header
// shows view.title, then the clock (t and tau of the total, on fire, burnt) or, at the end, the
// outcome (loss / limited / win by f, t_final, tau_final), then a progress bar of tau.
void DrawEpisode(cairo_t* cr, const EpisodeView& view, const Layout& layout, std::int64_t tau,
                 const RenderOptions& options);

// Writes the state at step `tau` (default: the end) as a PNG. Throws firefleet::Error on failure.
void WritePng(const EpisodeView& view, const std::string& path, const RenderOptions& options,
              std::int64_t tau = -1);

// The picture WritePng writes, as pixels: height x width x 3 bytes (r, g, b), row 0 on top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};
// Draws the state at step `tau` (default: the end) as WritePng does, into memory.
RgbImage DrawRgb(const EpisodeView& view, const RenderOptions& options, std::int64_t tau = -1);

struct GifOptions {
  int steps_per_frame = 6;  // agent steps between frames (default: one frame per model update)
  int delay_cs = 8;         // display time of a frame, 1/100 s
  int final_delay_cs = 300; // the last frame stays longer
  int max_frames = 2000;    // steps_per_frame grows if needed to stay under this
};

// The outcome line of the header at the end of the episode: "outcome: win (f 0.912 > 0.8) ...".
std::string OutcomeText(const EpisodeView& view);

// Writes the episode as an animated GIF: frames at tau = 0, k, 2k, ... and the final step.
// Returns the number of frames written. Throws firefleet::Error on failure.
int WriteGif(const EpisodeView& view, const std::string& path, const RenderOptions& options,
             const GifOptions& gif);

// The GIF's palette: the picture's exact colours first, then a 6 x 6 x 6 colour cube.
std::vector<Rgb> GifPalette();

}  // namespace firefleet::viz
