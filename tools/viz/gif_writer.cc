#include "tools/viz/gif_writer.h"

#include <algorithm>

#include "runtime/core/check.h"

namespace firefleet::viz {
namespace {

constexpr int kMinCodeSize = 8;
constexpr int kClearCode = 1 << kMinCodeSize;  // 256
constexpr int kEndCode = kClearCode + 1;       // 257
constexpr int kMaxCodes = 4096;                // 12-bit codes
constexpr int kMaxCodeBits = 12;

// Packs variable-width codes LSB first.
class BitPacker {
 public:
  explicit BitPacker(std::vector<std::uint8_t>& out) : out_(out) {}
  void Put(int code, int bits) {
    buffer_ |= static_cast<std::uint32_t>(code) << count_;
    count_ += bits;
    while (count_ >= 8) {
      out_.push_back(static_cast<std::uint8_t>(buffer_ & 0xFF));
      buffer_ >>= 8;
      count_ -= 8;
    }
  }
  void Flush() {
    if (count_ > 0) out_.push_back(static_cast<std::uint8_t>(buffer_ & 0xFF));
    buffer_ = 0;
    count_ = 0;
  }

 private:
  std::vector<std::uint8_t>& out_;
  std::uint32_t buffer_ = 0;
  int count_ = 0;
};

}  // namespace

std::vector<std::uint8_t> LzwEncode(std::span<const std::uint8_t> indices) {
  std::vector<std::uint8_t> out;
  BitPacker bits(out);
  // child[code * 256 + byte] = the code of string(code) + byte, or -1.
  std::vector<std::int16_t> child(static_cast<size_t>(kMaxCodes) * 256, -1);
  int code_bits = kMinCodeSize + 1;
  int next_code = kEndCode + 1;
  bits.Put(kClearCode, code_bits);
  if (indices.empty()) {
    bits.Put(kEndCode, code_bits);
    bits.Flush();
    return out;
  }
  int prefix = indices[0];
  for (size_t i = 1; i < indices.size(); ++i) {
    const int k = indices[i];
    const std::int16_t c = child[static_cast<size_t>(prefix) * 256 + k];
    if (c >= 0) {
      prefix = c;
      continue;
    }
    bits.Put(prefix, code_bits);
    child[static_cast<size_t>(prefix) * 256 + k] = static_cast<std::int16_t>(next_code);
    ++next_code;
    // The decoder adds its table entries one code later than we do, so it widens its codes
    // only after it has seen the code that follows this one: widen when next_code passes 2^bits.
    if (next_code > (1 << code_bits) && code_bits < kMaxCodeBits) ++code_bits;
    if (next_code == kMaxCodes) {
      bits.Put(kClearCode, code_bits);
      std::fill(child.begin(), child.end(), std::int16_t{-1});
      code_bits = kMinCodeSize + 1;
      next_code = kEndCode + 1;
    }
    prefix = k;
  }
  bits.Put(prefix, code_bits);
  // The decoder adds an entry for that last code too (unless it was the first after a clear);
  // it may widen before reading the end code.
  if (next_code > kEndCode + 1 && next_code + 1 > (1 << code_bits) && code_bits < kMaxCodeBits) {
    ++code_bits;
  }
  bits.Put(kEndCode, code_bits);
  bits.Flush();
  return out;
}

GifWriter::GifWriter(const std::string& path, int width, int height, std::span<const Rgb> palette)
    : path_(path), out_(path, std::ios::binary), width_(width), height_(height) {
  FIREFLEET_THROW_UNLESS(out_.good(), "cannot write GIF file '", path, "'");
  FIREFLEET_THROW_UNLESS(width >= 1 && width <= 65535 && height >= 1 && height <= 65535,
                         "GIF size must be 1..65535 pixels per side, got ", width, " x ", height);
  FIREFLEET_THROW_UNLESS(palette.size() <= kGifPaletteSize, "a GIF palette has at most 256 colours, got ",
                         palette.size());
  out_.write("GIF89a", 6);
  WriteU16(width);
  WriteU16(height);
  // Global colour table present, 8 bits of colour resolution, 2^(7+1) = 256 entries.
  out_.put(static_cast<char>(0xF7));
  out_.put(0);  // background colour index
  out_.put(0);  // pixel aspect ratio: not given
  for (int i = 0; i < kGifPaletteSize; ++i) {
    const Rgb c = i < static_cast<int>(palette.size()) ? palette[i] : Rgb{};
    out_.put(static_cast<char>(c.r));
    out_.put(static_cast<char>(c.g));
    out_.put(static_cast<char>(c.b));
  }
  // NETSCAPE2.0 application extension: loop forever.
  const char loop[] = {'\x21', '\xFF', '\x0B', 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E',
                       '2',    '.',    '0',    '\x03', '\x01', '\x00', '\x00', '\x00'};
  out_.write(loop, sizeof(loop));
}

GifWriter::~GifWriter() {
  try {
    Finish();
  } catch (...) {
    // A destructor must not throw; Finish() reports errors when called explicitly.
  }
}

void GifWriter::WriteU16(int v) {
  out_.put(static_cast<char>(v & 0xFF));
  out_.put(static_cast<char>((v >> 8) & 0xFF));
}

void GifWriter::AddFrame(std::span<const std::uint8_t> indices, int delay_cs) {
  FIREFLEET_THROW_UNLESS(!finished_, "GIF '", path_, "' is already finished");
  FIREFLEET_THROW_UNLESS(indices.size() == static_cast<size_t>(width_) * height_,
                         "a GIF frame needs ", width_, " x ", height_, " pixels, got ",
                         indices.size());
  // Only the rectangle that changed since the previous frame is stored; the rest stays on the
  // canvas ("do not dispose").
  int x0 = 0, y0 = 0, x1 = width_ - 1, y1 = height_ - 1;
  if (!previous_.empty()) {
    x0 = width_;
    y0 = height_;
    x1 = -1;
    y1 = -1;
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* a = indices.data() + static_cast<size_t>(y) * width_;
      const std::uint8_t* b = previous_.data() + static_cast<size_t>(y) * width_;
      for (int x = 0; x < width_; ++x) {
        if (a[x] != b[x]) {
          x0 = std::min(x0, x);
          x1 = std::max(x1, x);
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
        }
      }
    }
    if (x1 < 0) x0 = x1 = y0 = y1 = 0;  // nothing changed: a 1-pixel frame keeps the delay
  }
  const int w = x1 - x0 + 1;
  const int h = y1 - y0 + 1;
  std::vector<std::uint8_t> rect(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    std::copy_n(indices.data() + static_cast<size_t>(y0 + y) * width_ + x0, w,
                rect.data() + static_cast<size_t>(y) * w);
  }
  previous_.assign(indices.begin(), indices.end());

  // Graphic control extension: disposal 1 (leave in place), no transparency, the delay.
  out_.put(static_cast<char>(0x21));
  out_.put(static_cast<char>(0xF9));
  out_.put(4);
  out_.put(static_cast<char>(1 << 2));
  WriteU16(std::clamp(delay_cs, 0, 65535));
  out_.put(0);
  out_.put(0);
  // Image descriptor, no local colour table, not interlaced.
  out_.put(static_cast<char>(0x2C));
  WriteU16(x0);
  WriteU16(y0);
  WriteU16(w);
  WriteU16(h);
  out_.put(0);
  out_.put(static_cast<char>(kMinCodeSize));
  const std::vector<std::uint8_t> data = LzwEncode(rect);
  for (size_t i = 0; i < data.size(); i += 255) {
    const size_t n = std::min<size_t>(255, data.size() - i);
    out_.put(static_cast<char>(n));
    out_.write(reinterpret_cast<const char*>(data.data() + i), static_cast<std::streamsize>(n));
  }
  out_.put(0);
  FIREFLEET_THROW_UNLESS(out_.good(), "failed writing GIF file '", path_, "'");
  ++frames_;
}

void GifWriter::Finish() {
  if (finished_) return;
  finished_ = true;
  out_.put(static_cast<char>(0x3B));
  out_.close();
  FIREFLEET_THROW_UNLESS(!out_.fail(), "failed writing GIF file '", path_, "'");
}

}  // namespace firefleet::viz
