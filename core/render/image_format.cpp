#include "core/render/image_format.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>

namespace de {

namespace {

constexpr std::array<ImageFormatInfo, 4> kFormats{{
    {ImageFormat::jpeg, "jpeg", "image/jpeg", ".jpg", ".jpeg", true},
    {ImageFormat::png, "png", "image/png", ".png", "", true},
    {ImageFormat::tiff, "tiff", "image/tiff", ".tif", ".tiff", false},
    {ImageFormat::exr, "exr", "image/x-exr", ".exr", "", true},
}};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

}  // namespace

std::span<const ImageFormatInfo> image_formats() { return kFormats; }

const ImageFormatInfo& format_info(ImageFormat f) {
  for (const ImageFormatInfo& i : kFormats)
    if (i.format == f) return i;
  return kFormats[0];
}

std::optional<ImageFormat> format_of_path(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext.empty()) return std::nullopt;
  for (const ImageFormatInfo& i : kFormats)
    if (ext == i.extension || ext == i.alt_extension) return i.format;
  return std::nullopt;
}

std::optional<ImageFormat> served_format_named(std::string_view name) {
  for (const ImageFormatInfo& i : kFormats)
    if (i.served && name == i.name) return i.format;
  return std::nullopt;
}

std::string extension_list() {
  std::string out;
  for (std::size_t k = 0; k < kFormats.size(); ++k) {
    if (k > 0) out += k + 1 == kFormats.size() ? " or " : ", ";
    out += kFormats[k].extension;
  }
  return out;
}

}  // namespace de
