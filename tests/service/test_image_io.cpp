// Image files: PNG through libpng, the rest through the OpenImageIO module;
// each format reads back what was written (8-bit ones to their quantum).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "imageio/image_io.h"
#include "imageio/image_writer.h"
#include "imageio/png_codec.h"

namespace boxwood {
namespace {

namespace fs = std::filesystem;

Image gradient_image() {
  Image img(37, 23);  // odd sizes: no row padding to hide behind
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.set(x, y, {x / 36.0, y / 22.0, (x + y) / 58.0});
  return img;
}

double max_difference(const Image& a, const Image& b) {
  double d = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) d = std::max(d, std::fabs(double{a.rgb[i]} - b.rgb[i]));
  return d;
}

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("boxwood_image_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& n) const { return (dir_ / n).string(); }
  fs::path dir_;
};

TEST_F(ImageIo, EachFormatReadsBackWhatWasWritten) {
  Image img = gradient_image();
  // Float formats exactly; 8-bit sRGB within half a quantum, which is at most
  // 0.0043 in linear light (at 1.0, where the curve is steepest); JPEG is
  // lossy, so only on average.
  for (const char* ext : {"png", "exr", "tif", "jpg"}) {
    std::string p = path(std::string("g.") + ext);
    write_image(img, p);
    Image back = read_image(p);
    ASSERT_EQ(back.width, img.width) << ext;
    ASSERT_EQ(back.height, img.height) << ext;
    if (std::string(ext) == "jpg")
      EXPECT_LE(rmse(img, back), 0.02) << ext;
    else
      EXPECT_LE(max_difference(img, back), std::string(ext) == "png" ? 0.0044 : 0.0) << ext;
  }
}

TEST_F(ImageIo, PngBytesAreTheEightBitSamples) {
  Rgb8 px{3, 2, {0, 1, 2, 50, 100, 150, 200, 250, 255, 7, 8, 9, 10, 11, 12, 13, 14, 15}};
  std::string p = path("raw.png");
  std::ofstream(p, std::ios::binary) << encode_png(px);
  ASSERT_TRUE(looks_like_png(p));
  Rgb8 back = read_png(p);
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.px, px.px);
  // Encoding is a pure function of the pixels: tiles' ETags rely on it.
  EXPECT_EQ(encode_png(px), encode_png(back));
}

// The table's codes are the formula's: at a million spread samples, at every
// float of each millionth of [0, 1] where the code steps, and outside [0, 1].
TEST(Srgb8, TheTableGivesTheFormulasCodes) {
  std::vector<float> v = {0.f, -0.f, -1.f, 1.f, 2.f, 1e-30f, INFINITY, -INFINITY};
  for (int i = 0; i < 1000000; ++i) {
    float a = static_cast<float>(i) / 1e6f, b = static_cast<float>(i + 1) / 1e6f;
    v.push_back(a);
    if (to_srgb8(a) != to_srgb8(b))
      for (float x = std::nextafter(a, 2.f); x < b; x = std::nextafter(x, 2.f)) v.push_back(x);
  }
  std::vector<uint8_t> fast(v.size());
  to_srgb8(v.data(), v.size(), fast.data());
  size_t differ = 0;
  for (size_t i = 0; i < v.size(); ++i) differ += fast[i] != to_srgb8(v[i]);
  EXPECT_EQ(differ, 0u);
}

TEST_F(ImageIo, BadFilesAreClearErrors) {
  std::ofstream(path("fake.png")) << "not an image at all";
  EXPECT_THROW(read_image(path("fake.png")), std::runtime_error);
  EXPECT_THROW(read_image(path("missing.exr")), std::runtime_error);
  EXPECT_THROW(write_image(gradient_image(), path("x.bmp")), std::runtime_error);
  EXPECT_THROW(write_image(gradient_image(), path("no/such/dir/x.png")), std::runtime_error);
  EXPECT_FALSE(fs::exists(path("no/such/dir/x.png")));
}

}  // namespace
}  // namespace boxwood
