// The PNG writer, checked by an independent decoder (Python's zlib and struct), not by itself.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/core/png.hpp"

namespace suma {

namespace {
const char* kDecoder = R"(import struct, sys, zlib
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'signature'
pos, idat, ihdr = 8, b'', None
while pos < len(data):
    n, = struct.unpack('>I', data[pos:pos+4]); kind = data[pos+4:pos+8]; body = data[pos+8:pos+8+n]
    crc, = struct.unpack('>I', data[pos+8+n:pos+12+n])
    assert zlib.crc32(kind + body) & 0xffffffff == crc, 'crc of ' + kind.decode()
    if kind == b'IHDR': ihdr = struct.unpack('>IIBBBBB', body)
    if kind == b'IDAT': idat += body
    pos += 12 + n
w, h, depth, ctype = ihdr[:4]
ch = {0: 1, 2: 3}[ctype]
raw = zlib.decompress(idat)
stride = w * ch
rows, prev = [], bytearray(stride)
for y in range(h):
    f = raw[y*(stride+1)]
    assert f in (0, 1, 2, 3, 4), 'filter type'
    line = bytearray(raw[y*(stride+1)+1:(y+1)*(stride+1)])
    for i in range(stride):
        a = line[i-ch] if i >= ch else 0
        b = prev[i]
        c = prev[i-ch] if i >= ch else 0
        p = a + b - c
        pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
        paeth = a if pa <= pb and pa <= pc else b if pb <= pc else c
        pr = [0, a, b, (a + b) >> 1, paeth][f]
        line[i] = (line[i] + pr) & 255
    rows.append(bytes(line))
    prev = line
sys.stdout.write('%d %d %d %s' % (w, h, ch, b''.join(rows).hex()))
)";

/// Runs the decoder on `png` and returns "w h ch hex-pixels".
std::string decode(const std::string& png) {
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_png";
  const std::string py = (dir / "decode.py").string();
  std::ofstream(py) << kDecoder;
  FILE* p = popen(("python3 " + py + " " + png).c_str(), "r");
  if (p == nullptr) return "popen failed";
  std::string out;
  char buf[65536];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  if (pclose(p) != 0) return "decoder failed: " + out;
  return out;
}

std::string hex(const std::vector<std::uint8_t>& px) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t v : px) s += {d[v >> 4], d[v & 15]};
  return s;
}

}  // namespace

TEST(Png, IndependentDecoderReadsBackThePixels) {
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_png";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "rgb.png").string();
  const std::vector<std::uint8_t> px = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 40, 50, 60, 70, 80, 90};
  writePng(png, 3, 2, 3, px);
  EXPECT_EQ(decode(png), "3 2 3 ff000000ff000000ff0a141e28323c46505a");
}

// A map picture: large uniform areas, gradients, noise. Every filter type the writer chooses must
// decode to the pixels, and the uniform areas must compress (report.html embeds these pictures).
TEST(Png, FilteredAndCompressedImageDecodesExactly) {
  const auto path = std::filesystem::temp_directory_path() / "suma_test_png" / "map.png";
  std::filesystem::create_directories(path.parent_path());
  const int w = 300, h = 200;
  std::vector<std::uint8_t> px(std::size_t{w} * h * 3, 255);
  std::uint32_t seed = 1;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &px[3 * (std::size_t{static_cast<std::size_t>(y)} * w + x)];
      if (y > 150) {  // noise: Paeth / None rows
        seed = seed * 1664525u + 1013904223u;
        p[0] = static_cast<std::uint8_t>(seed >> 24);
        p[1] = static_cast<std::uint8_t>(seed >> 16);
        p[2] = static_cast<std::uint8_t>(seed >> 8);
      } else if (y > 100) {  // horizontal gradient: Sub rows
        p[0] = static_cast<std::uint8_t>(x);
        p[1] = static_cast<std::uint8_t>(2 * x);
        p[2] = 40;
      } else if ((x - 150) * (x - 150) + (y - 50) * (y - 50) < 900) {  // a disc on white: Up rows
        p[0] = 200;
        p[1] = 30;
        p[2] = static_cast<std::uint8_t>(y);
      }
    }
  }
  writePng(path.string(), w, h, 3, px);
  EXPECT_EQ(decode(path.string()), "300 200 3 " + hex(px));
  // The white and gradient rows (three quarters of the image) compress to almost nothing: the
  // file is well under half of the raw pixels (the noise alone is a quarter).
  EXPECT_LT(std::filesystem::file_size(path), px.size() / 2);
}

TEST(Png, RejectsWrongSizes) {
  EXPECT_THROW(writePng("/tmp/x.png", 2, 2, 3, std::vector<std::uint8_t>(5)), Error);
  EXPECT_THROW(writePng("/nonexistent-dir/x.png", 1, 1, 1, {0}), Error);
}

}  // namespace suma
