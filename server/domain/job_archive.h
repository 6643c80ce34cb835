// A job's frames as one tar archive (libarchive, pax format), written beside the target and
// renamed into place, so that a crash leaves no half archive.
#pragma once

#include <filesystem>

#include "core/render/image_format.h"

namespace de {

// Frames 0 to frames − 1 of `dir` (job_frame_name) into `target`. Throws std::runtime_error
// naming the target (a server path: for the log, not for clients).
void write_job_archive(const std::filesystem::path& target, const std::filesystem::path& dir, int frames, ImageFormat format);

}  // namespace de
