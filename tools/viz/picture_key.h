// What the pictures of tools/viz share besides cairo_util.h: printf-style text, text fitted to a
// width, and the colour key (a symbol and a label per entry) that the lattice picture and the
// projector view draw.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "tools/viz/gif_writer.h"

typedef struct _cairo cairo_t;

namespace firefleet::viz {

template <typename... Args>
std::string Format(const char* fmt, Args... args) {
  char b[256];
  std::snprintf(b, sizeof(b), fmt, args...);
  return b;
}

// Sets the font size so that `text` fits into `width` pixels, at most `size`; returns the size.
double FitText(cairo_t* cr, const std::string& text, double size, double width);

// One entry of a colour key: its symbol and label. A scale bar's symbol is `bar_px` wide.
struct KeyEntry {
  enum Kind { kSquare, kOutline, kDisc, kDashedCircle, kLine, kScaleBar, kArrow } kind;
  Rgb colour;
  std::string label;
  double bar_px = 0;
  double angle_deg = 0;  // kArrow: where it points, counter-clockwise from +x (the picture's right)
};

inline constexpr double kKeyRowPx = 22.0;

// Width of an entry's symbol box (a scale bar is as wide as its bar).
inline constexpr double kKeySymbolPx = 0.7 * kKeyRowPx;
// Centre of the symbol of entry `i` of a key drawn in columns from (x0, top).
inline double KeyColumnSymbolX(double x0) { return x0 + kKeySymbolPx / 2; }
inline double KeyColumnSymbolY(double top, int i) { return top + (i + 0.5) * kKeyRowPx; }

// Draws `keys` left to right from (x0, top), wrapping into rows of kKeyRowPx before `x_max`
// (columns = true: one entry per row).
void DrawKeyEntries(cairo_t* cr, const std::vector<KeyEntry>& keys, double x0, double x_max,
                    double top, bool columns);

}  // namespace firefleet::viz
