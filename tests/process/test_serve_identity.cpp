// A tile is bit-identical to `boxwood render` of the same sub-frustum
// (--size 256x256 --window N,N,256x,256y with N = 256·2^z), at every zoom.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "imageio/image_io.h"
#include "tests/serve_process.h"

namespace boxwood {
namespace {

using test::ServeProcess;

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "/serve_identity_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The tile z/x/y as `boxwood render` makes it, in the format of `ext`.
std::string render_cli(int z, int64_t x, int64_t y, const std::string& ext, int spp) {
  int64_t n = int64_t{256} << z;
  std::string out = temp("cli." + ext);
  std::string cmd = std::string(BOXWOOD_BIN) +
                    " render builtin:city --view default --size 256x256 --window " +
                    std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(256 * x) +
                    "," + std::to_string(256 * y) + " --spp " + std::to_string(spp) + " -o " + out;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::string bytes = read_file(out);
  std::remove(out.c_str());
  return bytes;
}

Image decode(const std::string& bytes, const std::string& ext) {
  std::string path = temp("decode." + ext);
  std::ofstream(path, std::ios::binary) << bytes;
  Image img = read_image(path);
  std::remove(path.c_str());
  return img;
}

struct TileCase {
  int z;
  int64_t x, y;
};

void expect_identical(const ServeProcess& s, int spp) {
  auto http = s.client();
  // A whole view, a mid zoom, an empty (sky) tile and two deep ones.
  const TileCase cases[] = {{0, 0, 0},
                            {3, 3, 4},
                            {3, 0, 0},
                            {20, 534469, 566981},  // a building edge
                            {30, (int64_t{1} << 29) - 3, (int64_t{1} << 29) + 11}};
  for (const TileCase& t : cases) {
    std::string where = std::to_string(t.z) + "/" + std::to_string(t.x) + "/" + std::to_string(t.y);
    auto exr = http->Get(("/api/scenes/city/views/default/tiles/" + where + ".exr").c_str());
    ASSERT_TRUE(exr);
    ASSERT_EQ(exr->status, 200) << where << ": " << exr->body;
    Image served = decode(exr->body, "exr");
    Image cli = decode(render_cli(t.z, t.x, t.y, "exr", spp), "exr");
    ASSERT_EQ(served.width, 256);
    EXPECT_EQ(served.rgb, cli.rgb) << "tile " << where << " at spp " << spp;
    auto png = http->Get(("/api/scenes/city/views/default/tiles/" + where + ".png").c_str());
    ASSERT_TRUE(png);
    EXPECT_EQ(png->body, render_cli(t.z, t.x, t.y, "png", spp)) << "tile " << where;
  }
}

TEST(ServeIdentity, TilesEqualTheCommandLinesWindowedRender) {
  ServeProcess s({"builtin:city"});
  expect_identical(s, 1);
}

TEST(ServeIdentity, TilesWithSeveralSamplesToo) {
  ServeProcess s({"builtin:city", "--tile-spp", "3"});
  expect_identical(s, 3);
}

TEST(ServeIdentity, WindowFlagIsChecked) {
  for (const char* w :
       {"512,512,257,0", "512,512", "a,b,c,d", "512,512,-1,0", "0,512,0,0", "512,512,0,0,0"}) {
    std::string cmd = std::string(BOXWOOD_BIN) + " render builtin:city --size 256x256 --window " +
                      w + " -o " + temp("bad.png") + " 2>/dev/null";
    EXPECT_NE(std::system(cmd.c_str()), 0) << w;
  }
}

}  // namespace
}  // namespace boxwood
