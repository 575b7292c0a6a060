#include "tests/viz/gif_decoder.h"

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace firefleet::viz::testing {
namespace {

class ByteReader {
 public:
  explicit ByteReader(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {}
  std::uint8_t U8() {
    if (pos_ >= bytes_.size()) throw std::runtime_error("GIF truncated at byte " + std::to_string(pos_));
    return bytes_[pos_++];
  }
  int U16() {
    const int lo = U8();
    return lo | (U8() << 8);
  }
  std::vector<std::uint8_t> SubBlocks() {
    std::vector<std::uint8_t> out;
    for (int n = U8(); n != 0; n = U8()) {
      for (int i = 0; i < n; ++i) out.push_back(U8());
    }
    return out;
  }
  size_t pos() const { return pos_; }

 private:
  std::vector<std::uint8_t> bytes_;
  size_t pos_ = 0;
};

}  // namespace

std::vector<std::uint8_t> LzwDecode(const std::vector<std::uint8_t>& data, int min_code_size,
                                    size_t expected) {
  const int clear = 1 << min_code_size;
  const int end = clear + 1;
  // Table of strings as (prefix code, last byte); codes < clear are single bytes.
  std::vector<int> prefix(4096, -1);
  std::vector<std::uint8_t> suffix(4096, 0);
  std::vector<std::uint8_t> first(4096, 0);
  for (int i = 0; i < clear; ++i) {
    suffix[i] = static_cast<std::uint8_t>(i);
    first[i] = static_cast<std::uint8_t>(i);
  }
  std::vector<std::uint8_t> out;
  out.reserve(expected);
  int size = min_code_size + 1;
  int next = end + 1;
  int prev = -1;
  size_t bitpos = 0;
  std::vector<std::uint8_t> stack;
  auto emit = [&](int code) {
    stack.clear();
    for (int c = code; c >= 0; c = prefix[c]) stack.push_back(suffix[c]);
    out.insert(out.end(), stack.rbegin(), stack.rend());
  };
  while (true) {
    if (bitpos + size > data.size() * 8) throw std::runtime_error("LZW data ends without end code");
    int code = 0;
    for (int b = 0; b < size; ++b, ++bitpos) {
      code |= ((data[bitpos / 8] >> (bitpos % 8)) & 1) << b;
    }
    if (code == clear) {
      size = min_code_size + 1;
      next = end + 1;
      prev = -1;
      continue;
    }
    if (code == end) break;
    if (prev < 0) {
      if (code >= clear) throw std::runtime_error("LZW: first code after clear is not a byte");
      emit(code);
      prev = code;
      continue;
    }
    if (code > next) throw std::runtime_error("LZW: code " + std::to_string(code) + " > next " + std::to_string(next));
    if (next < 4096) {
      // New entry: string(prev) + first byte of string(code) (or of string(prev) if code is new).
      const std::uint8_t k = code < next ? first[code] : first[prev];
      prefix[next] = prev;
      suffix[next] = k;
      first[next] = first[prev];
      ++next;
      if (next == (1 << size) && size < 12) ++size;
    }
    emit(code);
    prev = code;
  }
  if (out.size() != expected) {
    throw std::runtime_error("LZW: decoded " + std::to_string(out.size()) + " pixels, expected " +
                             std::to_string(expected));
  }
  return out;
}

DecodedGif DecodeGif(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  ByteReader r(std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {}));
  DecodedGif g;
  std::string magic;
  for (int i = 0; i < 6; ++i) magic.push_back(static_cast<char>(r.U8()));
  if (magic != "GIF89a") throw std::runtime_error("not a GIF89a file");
  g.width = r.U16();
  g.height = r.U16();
  const int packed = r.U8();
  r.U8();
  r.U8();
  if (packed & 0x80) {
    const int n = 1 << ((packed & 7) + 1);
    for (int i = 0; i < n; ++i) {
      Rgb c;
      c.r = r.U8();
      c.g = r.U8();
      c.b = r.U8();
      g.palette.push_back(c);
    }
  }
  std::vector<std::uint8_t> canvas(static_cast<size_t>(g.width) * g.height, 0);
  int delay = 0;
  while (true) {
    const int block = r.U8();
    if (block == 0x3B) break;
    if (block == 0x21) {
      const int label = r.U8();
      std::vector<std::uint8_t> body = r.SubBlocks();
      if (label == 0xF9 && body.size() == 4) delay = body[1] | (body[2] << 8);
      if (label == 0xFF && body.size() >= 11 &&
          std::string(body.begin(), body.begin() + 11) == "NETSCAPE2.0") {
        g.loops = true;
      }
      continue;
    }
    if (block != 0x2C) throw std::runtime_error("unknown GIF block " + std::to_string(block));
    const int x = r.U16(), y = r.U16(), w = r.U16(), h = r.U16();
    const int flags = r.U8();
    if (flags & 0x80) throw std::runtime_error("local colour tables are not expected");
    if (x + w > g.width || y + h > g.height) throw std::runtime_error("frame outside the canvas");
    const int min_code_size = r.U8();
    const std::vector<std::uint8_t> px = LzwDecode(r.SubBlocks(), min_code_size,
                                                   static_cast<size_t>(w) * h);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        canvas[static_cast<size_t>(y + j) * g.width + x + i] = px[static_cast<size_t>(j) * w + i];
      }
    }
    g.frames.push_back(canvas);
    g.delays_cs.push_back(delay);
  }
  return g;
}

}  // namespace firefleet::viz::testing
