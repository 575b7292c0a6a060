// A test-only GIF89a reader, written from the format description independently of the encoder in
// tools/viz: it decodes every frame's LZW data and composes the frames onto the canvas.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/viz/gif_writer.h"

namespace firefleet::viz::testing {

struct DecodedGif {
  int width = 0;
  int height = 0;
  std::vector<Rgb> palette;
  // One full canvas per frame (each frame drawn over the previous one), row-major palette indices.
  std::vector<std::vector<std::uint8_t>> frames;
  std::vector<int> delays_cs;
  bool loops = false;  // has a NETSCAPE2.0 loop extension
};

// Decodes the file; throws std::runtime_error describing the first malformed byte.
DecodedGif DecodeGif(const std::string& path);

// Decodes one LZW stream (the sub-blocks already joined) into exactly `expected` indices.
std::vector<std::uint8_t> LzwDecode(const std::vector<std::uint8_t>& data, int min_code_size,
                                    size_t expected);

}  // namespace firefleet::viz::testing
