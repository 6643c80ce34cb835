// The limits every request is checked against (de-server's --max-* options).
#pragma once

#include <cstddef>
#include <cstdint>

namespace de {

struct ServerLimits {
  std::int64_t max_pixels = 4096 * 4096;  // width × height of one image
  int max_sessions = 64;
  std::size_t max_body_bytes = 1 << 20;
  int max_job_frames = 3600;
  int max_jobs = 64;               // kept (queued, running or finished)
  int idle_session_seconds = 600;  // a session with no client for this long is closed
  // Most rays one image may trace: pixels × (1 + shadow + AO rays) × accumulated frames (about
  // 20 s of two cores), so that no request within the other limits holds the renderer for long.
  std::uint64_t max_work_rays = 1'000'000'000;
};

}  // namespace de
