#include "tools/viz/picture_key.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>

#include "tools/viz/cairo_util.h"
#include "tools/viz/episode_renderer.h"

namespace firefleet::viz {

double FitText(cairo_t* cr, const std::string& text, double size, double width) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  if (e.x_advance > width && e.x_advance > 0) {
    size *= width / e.x_advance;
    cairo_set_font_size(cr, size);
  }
  return size;
}

void DrawKeyEntries(cairo_t* cr, const std::vector<KeyEntry>& keys, double x0, double x_max,
                    double top, bool columns) {
  const double size = std::min(12.0, 0.55 * kKeyRowPx);
  const double sym = kKeySymbolPx;
  cairo_set_font_size(cr, size);
  cairo_set_line_width(cr, 1.0);
  double x = x0, mid = KeyColumnSymbolY(top, 0);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const KeyEntry& k = keys[i];
    cairo_text_extents_t e;
    cairo_text_extents(cr, k.label.c_str(), &e);
    const double symbol_w = k.kind == KeyEntry::kScaleBar ? k.bar_px : sym;
    const double w = symbol_w + 4 + e.x_advance;
    if (i > 0 && (columns || (x > x0 && x + w > x_max))) {  // next row
      x = x0;
      mid += kKeyRowPx;
    }
    cairo_new_path(cr);
    SetColour(cr, k.colour);
    switch (k.kind) {
      case KeyEntry::kScaleBar:
        cairo_rectangle(cr, x, mid - 2, symbol_w, 4);
        cairo_rectangle(cr, x, mid - 6, 2, 12);
        cairo_rectangle(cr, x + symbol_w - 2, mid - 6, 2, 12);
        cairo_fill(cr);
        break;
      case KeyEntry::kSquare:
        cairo_rectangle(cr, x, mid - sym / 2, sym, sym);
        cairo_fill_preserve(cr);
        SetColour(cr, kTextColour);
        cairo_stroke(cr);
        break;
      case KeyEntry::kOutline:
        cairo_set_line_width(cr, 2.0);
        cairo_rectangle(cr, x + 1, mid - sym / 2 + 1, sym - 2, sym - 2);
        cairo_stroke(cr);
        cairo_set_line_width(cr, 1.0);
        break;
      case KeyEntry::kDisc:
        cairo_arc(cr, x + sym / 2, mid, 0.45 * sym, 0, 2 * M_PI);
        cairo_fill_preserve(cr);
        SetColour(cr, kTextColour);
        cairo_stroke(cr);
        break;
      case KeyEntry::kDashedCircle: {
        const double dash[2] = {3, 2};
        cairo_set_dash(cr, dash, 2, 0);
        cairo_arc(cr, x + sym / 2, mid, 0.45 * sym, 0, 2 * M_PI);
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
        break;
      }
      case KeyEntry::kArrow: {
        // A shaft through the symbol's centre and a head at its tip; y grows downwards.
        const double a = k.angle_deg * M_PI / 180.0;
        const double dx = std::cos(a) * 0.45 * sym, dy = -std::sin(a) * 0.45 * sym;
        const double cx = x + sym / 2;
        cairo_set_line_width(cr, 2.0);
        cairo_move_to(cr, cx - dx, mid - dy);
        cairo_line_to(cr, cx + dx, mid + dy);
        cairo_stroke(cr);
        const double head = 0.35 * sym;
        for (const double side : {-0.5, 0.5}) {
          const double b = a + M_PI + side;
          cairo_move_to(cr, cx + dx, mid + dy);
          cairo_line_to(cr, cx + dx + std::cos(b) * head, mid + dy - std::sin(b) * head);
        }
        cairo_stroke(cr);
        cairo_set_line_width(cr, 1.0);
        break;
      }
      case KeyEntry::kLine:
        cairo_set_line_width(cr, 2.0);
        cairo_move_to(cr, x, mid + sym / 3);
        cairo_line_to(cr, x + sym, mid - sym / 3);
        cairo_stroke(cr);
        cairo_set_line_width(cr, 1.0);
        break;
    }
    SetColour(cr, kTextColour);
    cairo_move_to(cr, x + symbol_w + 4, mid + size * 0.35);
    cairo_show_text(cr, k.label.c_str());
    x += w + 16;
  }
}

}  // namespace firefleet::viz
