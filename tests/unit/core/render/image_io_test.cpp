// Image encoding and files: JPEG through TurboJPEG, PNG/TIFF/EXR through OpenImageIO, the
// analysis buffers, and clear errors for bad paths.
#include "core/render/image_io.h"

#include "core/util/atomic_file.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

namespace fs = std::filesystem;

Rgb8Image gradient(int w, int h) {
  Rgb8Image img{w, h, std::vector<unsigned char>(std::size_t(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      unsigned char* p = &img.rgb[3 * (std::size_t(y) * w + x)];
      p[0] = (unsigned char)(255 * x / (w - 1));
      p[1] = (unsigned char)(255 * y / (h - 1));
      p[2] = 128;
    }
  return img;
}

double mae(const Rgb8Image& a, const Rgb8Image& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) s += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return s / double(a.rgb.size());
}

TEST(ImageIo, JpegRoundTripIsCloseAndQualityMatters) {
  const Rgb8Image img = gradient(64, 48);
  const auto hi = encode_jpeg(img.rgb.data(), 64, 48, {95, ChromaSubsampling::s444});
  const auto lo = encode_jpeg(img.rgb.data(), 64, 48, {20, ChromaSubsampling::s420});
  EXPECT_LT(lo.size(), hi.size());
  const Rgb8Image back = decode_jpeg(hi);
  ASSERT_EQ(back.width, 64);
  ASSERT_EQ(back.height, 48);
  EXPECT_LT(mae(img, back), 2.0);
  EXPECT_THROW(encode_jpeg(img.rgb.data(), 64, 48, {0, ChromaSubsampling::s420}), ImageError);
  EXPECT_THROW(decode_jpeg({1, 2, 3}), ImageError);
}

TEST(ImageIo, PngAndTiffAreLossless) {
  TempDir dir;
  const Rgb8Image img = gradient(33, 17);
  for (const char* name : {"a.png", "a.tif"}) {
    write_image(dir.file(name), img);
    const Rgb8Image back = read_image_rgb8(dir.file(name));
    EXPECT_EQ(back.rgb, img.rgb) << name;
  }
  write_image(dir.file("a.jpg"), img, {90, ChromaSubsampling::s420});
  EXPECT_LT(mae(img, read_image_rgb8(dir.file("a.jpg"))), 3.0);
}

TEST(ImageIo, InMemoryPngAndExrMatchTheirFiles) {
  TempDir dir;
  const Rgb8Image img = gradient(33, 17);
  const auto png = encode_png(img);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');  // \x89PNG
  write_file_atomically(dir.file("m.png"), png.data(), png.size());
  EXPECT_EQ(read_image_rgb8(dir.file("m.png")).rgb, img.rgb);

  std::vector<float> rgb(33 * 17 * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = float(i % 97) / 96.0f;
  const auto exr = encode_linear_exr(33, 17, rgb);
  write_file_atomically(dir.file("m.exr"), exr.data(), exr.size());
  auto in = OIIO::ImageInput::open(dir.file("m.exr"));
  ASSERT_TRUE(in);
  std::vector<float> back(rgb.size());
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, back.data()));
  for (std::size_t i = 0; i < rgb.size(); ++i) EXPECT_NEAR(back[i], rgb[i], 1e-3) << i;  // half floats
  EXPECT_THROW(encode_png({4, 4, std::vector<unsigned char>(10)}), ImageError);
}

TEST(ImageIo, DepthAndIdBuffersAsExr) {
  TempDir dir;
  const int w = 4, h = 3;
  std::vector<float> depth = {1, 2, 3, std::numeric_limits<float>::infinity(), 5, 6, 7, 8, 9, 10, 11, 12};
  std::vector<std::uint32_t> id = {0, 1, 2, 0xFFFFFFFFu, 4, 5, 6, 7, 8, 9, 10, 4000000000u};
  std::vector<std::uint32_t> seg(12, 3);
  write_depth_exr(dir.file("d.exr"), w, h, depth);
  write_id_exr(dir.file("i.exr"), w, h, id, seg);
  {
    auto in = OIIO::ImageInput::open(dir.file("d.exr"));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().channelnames[0], "Z");
    std::vector<float> back(12);
    ASSERT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, back.data()));
    EXPECT_EQ(back, depth);
  }
  {
    auto in = OIIO::ImageInput::open(dir.file("i.exr"));
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().nchannels, 2);
    EXPECT_EQ(in->spec().channelnames[0], "id");
    std::vector<std::uint32_t> back(24);
    ASSERT_TRUE(in->read_image(0, 0, 0, 2, OIIO::TypeDesc::UINT32, back.data()));
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(back[2 * i], id[i]);
      EXPECT_EQ(back[2 * i + 1], 3u);
    }
  }
  EXPECT_THROW(write_depth_exr(dir.file("d.png"), w, h, depth), ImageError);
  EXPECT_THROW(write_depth_exr(dir.file("d.exr"), w, h, std::vector<float>(5)), ImageError);
}

TEST(ImageIo, BadPathsAreClearErrorsAndLeaveNoTemporaryFiles) {
  TempDir dir;
  const Rgb8Image img = gradient(8, 8);
  EXPECT_NE(check_image_path("x.bmp"), "");
  EXPECT_EQ(check_image_path("x.JPG"), "");
  EXPECT_THROW(write_image(dir.file("x.bmp"), img), ImageError);
  EXPECT_THROW(write_image(dir.file("no/such/dir/x.png"), img), ImageError);
  EXPECT_THROW(write_image(dir.file("no/such/dir/x.jpg"), img), ImageError);
  EXPECT_THROW(read_image_rgb8(dir.file("missing.png")), ImageError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace de
