#include "core/render/image_format.h"

#include <gtest/gtest.h>

namespace de {
namespace {

TEST(ImageFormat, ExtensionsAreMatchedWithoutRegardToCase) {
  EXPECT_EQ(format_of_path("a/b.jpg"), ImageFormat::jpeg);
  EXPECT_EQ(format_of_path("B.JPEG"), ImageFormat::jpeg);
  EXPECT_EQ(format_of_path("x.Png"), ImageFormat::png);
  EXPECT_EQ(format_of_path("x.TIFF"), ImageFormat::tiff);
  EXPECT_EQ(format_of_path("x.tif"), ImageFormat::tiff);
  EXPECT_EQ(format_of_path("depth.EXR"), ImageFormat::exr);
  EXPECT_EQ(format_of_path("x.gif"), std::nullopt);
  EXPECT_EQ(format_of_path("jpg"), std::nullopt) << "a name without extension";
  EXPECT_EQ(format_of_path(".jpg.d/x"), std::nullopt);
}

TEST(ImageFormat, ServedFormatsHaveNamesAndMimeTypes) {
  EXPECT_EQ(served_format_named("jpeg"), ImageFormat::jpeg);
  EXPECT_EQ(served_format_named("png"), ImageFormat::png);
  EXPECT_EQ(served_format_named("exr"), ImageFormat::exr);
  EXPECT_EQ(served_format_named("tiff"), std::nullopt) << "TIFF is for files only";
  EXPECT_EQ(served_format_named("JPEG"), std::nullopt) << "request names are exact";
  EXPECT_STREQ(format_info(ImageFormat::exr).mime, "image/x-exr");
  EXPECT_STREQ(format_info(ImageFormat::jpeg).extension, ".jpg");
  for (const ImageFormatInfo& i : image_formats()) EXPECT_EQ(format_of_path(std::string("f") + i.extension), i.format);
  EXPECT_EQ(extension_list(), ".jpg, .png, .tif or .exr");
}

}  // namespace
}  // namespace de
