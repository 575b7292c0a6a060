// Small cairo helpers shared by the pictures of tools/viz (episode and projector renderers):
// owning pointers, colours, centred text and the mapping of a drawn frame onto a GIF palette.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <cairo.h>

#include "runtime/core/check.h"
#include "tools/viz/gif_writer.h"

namespace firefleet::viz {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

// A width x height RGB24 image. Throws firefleet::Error when cairo cannot allocate it.
inline SurfacePtr MakeRgbSurface(int width, int height) {
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  FIREFLEET_THROW_UNLESS(cairo_surface_status(s.get()) == CAIRO_STATUS_SUCCESS, "cannot create a ",
                         width, " x ", height,
                         " image: ", cairo_status_to_string(cairo_surface_status(s.get())));
  return s;
}

inline void SetColour(cairo_t* cr, Rgb c) {
  cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

// Black or white text, whichever reads better on `c`.
inline Rgb TextOn(Rgb c) {
  const double luminance = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  return luminance > 140 ? Rgb{0, 0, 0} : Rgb{255, 255, 255};
}

// Draws `text` with its ink box centred on (x, y), in the current font and colour.
inline void CentredText(cairo_t* cr, const std::string& text, double x, double y) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_move_to(cr, x - e.width / 2 - e.x_bearing, y - e.height / 2 - e.y_bearing);
  cairo_show_text(cr, text.c_str());
}

// Antialiasing on or off for shapes and text, unhinted text (the same glyphs at every size).
inline void SetAntialias(cairo_t* cr, bool on) {
  const cairo_antialias_t aa = on ? CAIRO_ANTIALIAS_DEFAULT : CAIRO_ANTIALIAS_NONE;
  cairo_set_antialias(cr, aa);
  cairo_font_options_t* fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, aa);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
  cairo_set_font_options(cr, fo);
  cairo_font_options_destroy(fo);
}

// Appends a 6 x 6 x 6 colour cube to `palette` until it holds kGifPaletteSize entries.
inline void FillWithColourCube(std::vector<Rgb>* palette) {
  const int levels[6] = {0, 51, 102, 153, 204, 255};
  for (int r : levels) {
    for (int g : levels) {
      for (int b : levels) {
        if (palette->size() < kGifPaletteSize) {
          palette->push_back({static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
                              static_cast<std::uint8_t>(b)});
        }
      }
    }
  }
}

// Palette indices of RGB pixels: an exact palette colour maps to its entry, anything else to
// the nearest entry (looked up once per colour, then cached).
class PaletteIndex {
 public:
  explicit PaletteIndex(std::vector<Rgb> palette) : palette_(std::move(palette)) {
    for (size_t i = 0; i < palette_.size(); ++i) {
      lookup_.emplace(Key(palette_[i]), static_cast<std::uint8_t>(i));
    }
  }
  const std::vector<Rgb>& palette() const { return palette_; }

  // Index of the 0xRRGGBB colour `rgb`.
  std::uint8_t operator()(std::uint32_t rgb) {
    auto it = lookup_.find(rgb);
    if (it != lookup_.end()) return it->second;
    const int r = (rgb >> 16) & 0xFF, g = (rgb >> 8) & 0xFF, b = rgb & 0xFF;
    int best = 0;
    long best_d = -1;
    for (size_t i = 0; i < palette_.size(); ++i) {
      const long d = (r - palette_[i].r) * (r - palette_[i].r) +
                     (g - palette_[i].g) * (g - palette_[i].g) +
                     (b - palette_[i].b) * (b - palette_[i].b);
      if (best_d < 0 || d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    lookup_.emplace(rgb, static_cast<std::uint8_t>(best));
    return static_cast<std::uint8_t>(best);
  }

  // Every pixel of the RGB24 `surface` (flushed), row-major, into `out` (resized).
  void Map(cairo_surface_t* surface, std::vector<std::uint8_t>* out) {
    const int w = cairo_image_surface_get_width(surface);
    const int h = cairo_image_surface_get_height(surface);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    out->resize(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y) {
      const auto* row =
          reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < w; ++x)
        (*out)[static_cast<size_t>(y) * w + x] = (*this)(row[x] & 0xFFFFFF);
    }
  }

 private:
  static std::uint32_t Key(Rgb c) { return (c.r << 16) | (c.g << 8) | c.b; }
  std::vector<Rgb> palette_;
  std::unordered_map<std::uint32_t, std::uint8_t> lookup_;
};

// Draws one picture with `draw` on a width x height RGB image and writes it as a PNG to `path`.
// Throws firefleet::Error when the image cannot be made or the file written.
inline void DrawToPng(int width, int height, const std::string& path,
                      const std::function<void(cairo_t*)>& draw) {
  SurfacePtr surface = MakeRgbSurface(width, height);
  ContextPtr cr(cairo_create(surface.get()));
  draw(cr.get());
  cairo_surface_flush(surface.get());
  const cairo_status_t st = cairo_surface_write_to_png(surface.get(), path.c_str());
  FIREFLEET_THROW_UNLESS(st == CAIRO_STATUS_SUCCESS, "cannot write PNG file '", path,
                         "': ", cairo_status_to_string(st));
}

// Draws one picture with `draw` on a width x height RGB image and returns its pixels, height x
// width x 3 bytes (r, g, b), row 0 at the top: the pixels DrawToPng would write.
inline std::vector<std::uint8_t> DrawToRgb(int width, int height,
                                           const std::function<void(cairo_t*)>& draw) {
  SurfacePtr surface = MakeRgbSurface(width, height);
  ContextPtr cr(cairo_create(surface.get()));
  draw(cr.get());
  cairo_surface_flush(surface.get());
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  std::vector<std::uint8_t> out(static_cast<size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    std::uint8_t* dst = out.data() + static_cast<size_t>(y) * width * 3;
    for (int x = 0; x < width; ++x) {
      dst[3 * x] = static_cast<std::uint8_t>(row[x] >> 16);
      dst[3 * x + 1] = static_cast<std::uint8_t>(row[x] >> 8);
      dst[3 * x + 2] = static_cast<std::uint8_t>(row[x]);
    }
  }
  return out;
}

// Writes an animated GIF of `frames` pictures to `path`: `draw(cr, i)` draws frame i on one
// width x height image (each frame over the previous one), whose pixels are then mapped onto
// `palette`. Frame i shows for `delay_cs`, the last for `final_delay_cs`. Returns the frames.
inline int DrawToGif(int width, int height, const std::string& path, std::vector<Rgb> palette,
                     int frames, const std::function<void(cairo_t*, int)>& draw, int delay_cs,
                     int final_delay_cs) {
  SurfacePtr surface = MakeRgbSurface(width, height);
  ContextPtr cr(cairo_create(surface.get()));
  PaletteIndex index(std::move(palette));
  GifWriter writer(path, width, height, index.palette());
  std::vector<std::uint8_t> indices;
  for (int i = 0; i < frames; ++i) {
    draw(cr.get(), i);
    cairo_surface_flush(surface.get());
    index.Map(surface.get(), &indices);
    writer.AddFrame(indices, i + 1 == frames ? final_delay_cs : delay_cs);
  }
  writer.Finish();
  return writer.frames();
}

}  // namespace firefleet::viz
