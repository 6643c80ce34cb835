// Image encoding and files: JPEG frames through TurboJPEG (the streaming path), PNG, TIFF and
// EXR through OpenImageIO, and the analysis buffers (depth, element ids) as EXR. Files are
// written to a temporary name next to the target and renamed into place.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace de {

class ImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ChromaSubsampling { s444, s422, s420 };

struct JpegOptions {
  int quality = 90;  // 1..100
  ChromaSubsampling subsampling = ChromaSubsampling::s420;
};

// rgb: width × height × 3 bytes, rows top-down.
std::vector<unsigned char> encode_jpeg(const unsigned char* rgb, int width, int height, const JpegOptions& options = {});

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};
Rgb8Image decode_jpeg(const std::vector<unsigned char>& jpeg);

// The same file formats in memory (the server's responses): PNG of 8-bit sRGB, EXR of linear
// float RGB (half floats).
std::vector<unsigned char> encode_png(const Rgb8Image& image);
std::vector<unsigned char> encode_linear_exr(int width, int height, const std::vector<float>& rgb);

// The image file formats by extension: .jpg/.jpeg, .png, .tif/.tiff, .exr. Returns "" or what is
// wrong with the extension.
std::string check_image_path(const std::string& path);

// Writes an 8-bit sRGB image (JPEG via TurboJPEG, others via OpenImageIO), atomically.
void write_image(const std::string& path, const Rgb8Image& image, const JpegOptions& jpeg = {});
// Writes linear float RGB (EXR keeps it as half floats; other formats are sRGB-encoded by the caller).
void write_linear_exr(const std::string& path, int width, int height, const std::vector<float>& rgb);
// Depth buffer as a one-channel float EXR ("Z"; +∞ where nothing is hit).
void write_depth_exr(const std::string& path, int width, int height, const std::vector<float>& depth);
// Element-id buffer as a two-channel uint32 EXR ("id", "segment"; id 0xFFFFFFFF: background).
void write_id_exr(const std::string& path, int width, int height, const std::vector<std::uint32_t>& id,
                  const std::vector<std::uint32_t>& segment);

// Reads any of the formats above into 8-bit RGB (tests and reference images).
Rgb8Image read_image_rgb8(const std::string& path);

}  // namespace de
