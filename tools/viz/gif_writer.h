// A small animated GIF89a encoder: one global 256-entry palette, LZW-compressed frames (each
// cropped to the rectangle that changed since the previous frame) and an endless loop. Written
// here instead of linking giflib so that pictures need no extra package (docs/visualisation.md).
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace firefleet::viz {

// One palette entry.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend constexpr bool operator==(Rgb a, Rgb b) = default;
};

// GIF's palette size: every frame's pixels are indices into 256 colours.
inline constexpr int kGifPaletteSize = 256;

// Compresses `indices` (8-bit palette indices) into the GIF variant of LZW with minimum code
// size 8 (clear code 256, end code 257, codes of 9..12 bits packed LSB first, a clear code
// whenever the 4096-entry table fills). Returns the code bytes, not yet split into sub-blocks.
std::vector<std::uint8_t> LzwEncode(std::span<const std::uint8_t> indices);

// Writes an animated GIF frame by frame. Throws firefleet::Error when the file cannot be written
// or a frame has the wrong size.
class GifWriter {
 public:
  // Opens `path` and writes the header, the palette (missing entries are black) and a loop
  // extension. `width` x `height` in pixels, each in 1..65535.
  GifWriter(const std::string& path, int width, int height, std::span<const Rgb> palette);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // Appends a frame of width * height palette indices, row-major, shown for `delay_cs`
  // hundredths of a second.
  void AddFrame(std::span<const std::uint8_t> indices, int delay_cs);
  // Writes the trailer and closes the file; the destructor does this if it was not called.
  void Finish();

  int frames() const { return frames_; }

 private:
  void WriteU16(int v);

  std::string path_;
  std::ofstream out_;
  int width_;
  int height_;
  int frames_ = 0;
  bool finished_ = false;
  std::vector<std::uint8_t> previous_;
};

}  // namespace firefleet::viz
