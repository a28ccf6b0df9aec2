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
rows = [raw[y*(w*ch+1)+1:(y+1)*(w*ch+1)] for y in range(h)]
assert all(raw[y*(w*ch+1)] == 0 for y in range(h)), 'filter'
sys.stdout.write('%d %d %d %s' % (w, h, ch, b''.join(rows).hex()))
)";
}  // namespace

TEST(Png, IndependentDecoderReadsBackThePixels) {
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_png";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "rgb.png").string(), py = (dir / "decode.py").string();
  std::ofstream(py) << kDecoder;
  const std::vector<std::uint8_t> px = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 40, 50, 60, 70, 80, 90};
  writePng(png, 3, 2, 3, px);
  FILE* p = popen(("python3 " + py + " " + png).c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = {};
  const std::size_t n = fread(buf, 1, sizeof(buf) - 1, p);
  ASSERT_EQ(pclose(p), 0) << "decoder failed: " << std::string(buf, n);
  EXPECT_EQ(std::string(buf, n), "3 2 3 ff000000ff000000ff0a141e28323c46505a");
}

TEST(Png, LargeImageSpansSeveralDeflateBlocks) {
  // 900 x 100 grey = 90,100 bytes of scanlines: more than one 65,535-byte stored block.
  const auto path = std::filesystem::temp_directory_path() / "suma_test_png" / "big.png";
  std::filesystem::create_directories(path.parent_path());
  std::vector<std::uint8_t> px(std::size_t{900} * 100);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(i * 7);
  writePng(path.string(), 900, 100, 1, px);
  const std::string cmd =
      "python3 -c \"import zlib,sys; d=open(sys.argv[1],'rb').read(); "
      "i=d.index(b'IDAT'); n=int.from_bytes(d[i-4:i],'big'); "
      "r=zlib.decompress(d[i+4:i+4+n]); sys.exit(0 if len(r)==100*901 and r[1:4]==bytes([0,7,14]) else "
      "1)\" " +
      path.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

TEST(Png, RejectsWrongSizes) {
  EXPECT_THROW(writePng("/tmp/x.png", 2, 2, 3, std::vector<std::uint8_t>(5)), Error);
  EXPECT_THROW(writePng("/nonexistent-dir/x.png", 1, 1, 1, {0}), Error);
}

}  // namespace suma
