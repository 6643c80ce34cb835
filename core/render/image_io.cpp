#include "core/render/image_io.h"

#include "core/render/image_format.h"
#include "core/util/atomic_file.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace de {

namespace {

namespace fs = std::filesystem;

struct TjHandle {
  tjhandle h;
  explicit TjHandle(tjhandle handle) : h(handle) {
    if (!h) throw ImageError(std::string("TurboJPEG: cannot initialise: ") + tjGetErrorStr2(nullptr));
  }
  ~TjHandle() { tjDestroy(h); }
};

int tj_subsampling(ChromaSubsampling s) {
  switch (s) {
    case ChromaSubsampling::s444: return TJSAMP_444;
    case ChromaSubsampling::s422: return TJSAMP_422;
    case ChromaSubsampling::s420: return TJSAMP_420;
  }
  return TJSAMP_420;
}

void write_with_oiio(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels, OIIO::TypeDesc type) {
  const std::string tmp = temporary_path_beside(path);
  auto out = OIIO::ImageOutput::create(tmp);
  if (!out) throw ImageError(path + ": no image writer for this format: " + OIIO::geterror());
  if (!out->open(tmp, spec) || !out->write_image(type, pixels)) {
    const std::string why = out->geterror();
    out->close();
    discard_temporary(tmp);
    throw ImageError(path + ": cannot write: " + why);
  }
  out->close();
  try {
    move_into_place(tmp, path);
  } catch (const FileError& e) {
    throw ImageError(e.what());
  }
}

// OpenImageIO writes to memory through an IOProxy; `name` only picks the format.
std::vector<unsigned char> encode_with_oiio(const std::string& name, const OIIO::ImageSpec& spec, const void* pixels,
                                            OIIO::TypeDesc type) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create(name);
  if (!out || !out->supports("ioproxy")) throw ImageError(name + ": no in-memory image writer for this format");
  if (!out->set_ioproxy(&proxy) || !out->open(name, spec) || !out->write_image(type, pixels)) {
    const std::string why = out->geterror();
    out->close();
    throw ImageError(name + ": cannot encode: " + why);
  }
  out->close();
  return bytes;
}

void check_size(const std::string& what, int width, int height, std::size_t have, std::size_t per_pixel) {
  if (width < 1 || height < 1 || have != std::size_t(width) * std::size_t(height) * per_pixel)
    throw ImageError(what + ": buffer size does not match " + std::to_string(width) + "x" + std::to_string(height));
}

}  // namespace

std::vector<unsigned char> encode_jpeg(const unsigned char* rgb, int width, int height, const JpegOptions& options) {
  if (options.quality < 1 || options.quality > 100) throw ImageError("JPEG quality must be 1..100");
  if (width < 1 || height < 1) throw ImageError("JPEG: empty image");
  TjHandle tj(tjInitCompress());
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (tjCompress2(tj.h, rgb, width, 0, height, TJPF_RGB, &buffer, &size, tj_subsampling(options.subsampling), options.quality,
                  TJFLAG_FASTDCT) != 0) {
    const std::string why = tjGetErrorStr2(tj.h);
    tjFree(buffer);
    throw ImageError("JPEG encoding failed: " + why);
  }
  std::vector<unsigned char> out(buffer, buffer + size);
  tjFree(buffer);
  return out;
}

Rgb8Image decode_jpeg(const std::vector<unsigned char>& jpeg) {
  TjHandle tj(tjInitDecompress());
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(tj.h, jpeg.data(), (unsigned long)jpeg.size(), &w, &h, &subsamp, &colorspace) != 0)
    throw ImageError(std::string("not a JPEG image: ") + tjGetErrorStr2(tj.h));
  Rgb8Image img{w, h, std::vector<unsigned char>(std::size_t(w) * h * 3)};
  if (tjDecompress2(tj.h, jpeg.data(), (unsigned long)jpeg.size(), img.rgb.data(), w, 0, h, TJPF_RGB, 0) != 0)
    throw ImageError(std::string("JPEG decoding failed: ") + tjGetErrorStr2(tj.h));
  return img;
}

std::vector<unsigned char> encode_png(const Rgb8Image& image) {
  check_size("PNG", image.width, image.height, image.rgb.size(), 3);
  const OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  return encode_with_oiio("image.png", spec, image.rgb.data(), OIIO::TypeDesc::UINT8);
}

std::vector<unsigned char> encode_linear_exr(int width, int height, const std::vector<float>& rgb) {
  check_size("EXR", width, height, rgb.size(), 3);
  const OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::HALF);
  return encode_with_oiio("image.exr", spec, rgb.data(), OIIO::TypeDesc::FLOAT);
}

std::string check_image_path(const std::string& path) {
  if (format_of_path(path)) return {};
  return "'" + path + "': the image format is chosen by the extension: " + extension_list();
}

void write_image(const std::string& path, const Rgb8Image& image, const JpegOptions& jpeg) {
  const std::optional<ImageFormat> format = format_of_path(path);
  if (!format) throw ImageError(check_image_path(path));
  check_size(path, image.width, image.height, image.rgb.size(), 3);
  if (format == ImageFormat::jpeg) {
    const auto bytes = encode_jpeg(image.rgb.data(), image.width, image.height, jpeg);
    try {
      write_file_atomically(path, bytes.data(), bytes.size());
    } catch (const FileError& e) {
      throw ImageError(e.what());
    }
    return;
  }
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  if (format == ImageFormat::exr) spec.set_format(OIIO::TypeDesc::HALF);
  write_with_oiio(path, spec, image.rgb.data(), OIIO::TypeDesc::UINT8);
}

void write_linear_exr(const std::string& path, int width, int height, const std::vector<float>& rgb) {
  check_size(path, width, height, rgb.size(), 3);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::HALF);
  write_with_oiio(path, spec, rgb.data(), OIIO::TypeDesc::FLOAT);
}

void write_depth_exr(const std::string& path, int width, int height, const std::vector<float>& depth) {
  if (format_of_path(path) != ImageFormat::exr) throw ImageError(path + ": the depth buffer is written as .exr");
  check_size(path, width, height, depth.size(), 1);
  OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Z"};
  write_with_oiio(path, spec, depth.data(), OIIO::TypeDesc::FLOAT);
}

void write_id_exr(const std::string& path, int width, int height, const std::vector<std::uint32_t>& id,
                  const std::vector<std::uint32_t>& segment) {
  if (format_of_path(path) != ImageFormat::exr) throw ImageError(path + ": the id buffer is written as .exr");
  check_size(path, width, height, id.size(), 1);
  check_size(path, width, height, segment.size(), 1);
  std::vector<std::uint32_t> both(id.size() * 2);
  for (std::size_t i = 0; i < id.size(); ++i) {
    both[2 * i] = id[i];
    both[2 * i + 1] = segment[i];
  }
  OIIO::ImageSpec spec(width, height, 2, OIIO::TypeDesc::UINT32);
  spec.channelnames = {"id", "segment"};
  write_with_oiio(path, spec, both.data(), OIIO::TypeDesc::UINT32);
}

Rgb8Image read_image_rgb8(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw ImageError(path + ": cannot read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Rgb8Image img{spec.width, spec.height, {}};
  std::vector<unsigned char> all(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, all.data())) {
    throw ImageError(path + ": cannot read: " + in->geterror());
  }
  in->close();
  img.rgb.resize(std::size_t(spec.width) * spec.height * 3);
  for (std::size_t p = 0; p < std::size_t(spec.width) * spec.height; ++p)
    for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = all[p * spec.nchannels + std::min(c, spec.nchannels - 1)];
  return img;
}

}  // namespace de
