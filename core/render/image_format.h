// The image formats, in one table: the name a request uses, the MIME type a response carries,
// the file extensions (matched without regard to case), and whether the REST API serves it.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace de {

enum class ImageFormat { jpeg, png, tiff, exr };

struct ImageFormatInfo {
  ImageFormat format;
  const char* name;           // "jpeg", "png", "tiff", "exr"
  const char* mime;           // "image/jpeg", …
  const char* extension;      // the one written: ".jpg", …
  const char* alt_extension;  // also read as this format (".jpeg", ".tif"), or ""
  bool served;                // offered by the REST API and batch jobs
};

std::span<const ImageFormatInfo> image_formats();
const ImageFormatInfo& format_info(ImageFormat f);

// The format a path's extension names, case-insensitively; none for any other extension.
std::optional<ImageFormat> format_of_path(const std::string& path);
// The format of a request name ("jpeg"), served formats only.
std::optional<ImageFormat> served_format_named(std::string_view name);
// The extensions of every format, for messages: ".jpg, .png, .tif or .exr".
std::string extension_list();

}  // namespace de
