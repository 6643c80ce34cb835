#include "server/domain/job.h"

#include <cstdio>

namespace de {

std::string job_frame_name(int index, ImageFormat format) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d", index);
  return std::string(name) + format_info(format).extension;
}

const char* job_state_name(JobState s) {
  switch (s) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
    case JobState::interrupted: return "interrupted";
  }
  return "unknown";
}

bool is_final(JobState s) { return s != JobState::queued && s != JobState::running; }

}  // namespace de
