// A batch job's record, shared by the job manager (its state machine and scheduling) and the
// job store (its manifest on disk and the restore of an earlier server's jobs): what the job
// was asked, where its files are, how far it got. The manager's lock guards the fields that
// change (state, error, done, render_ms, scene, forgotten).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "protocol/cpp/render_request.h"
#include "server/domain/scene_cache.h"

namespace de {

// A job is queued until its first frame starts, running until its last frame is written or it
// fails, is cancelled or the server stops (interrupted); the last four are final.
enum class JobState { queued, running, done, failed, cancelled, interrupted };
// The state's name in the REST contract ("queued", ...).
const char* job_state_name(JobState s);
bool is_final(JobState s);

struct Job {
  std::string id;
  std::uint64_t number = 0;
  JobRequest request;
  std::filesystem::path dir;
  int total = 0;
  JobState state = JobState::queued;
  std::string error;
  int done = 0;
  std::shared_ptr<const CachedScene> scene;  // held from the first frame to the last
  std::int64_t created = 0;                  // wall-clock seconds since 1970, for the manifest
  double render_ms = 0;
  bool forgotten = false;  // no longer listed, its folder removed or being removed
  std::mutex folder_lock;  // writes into the folder and its removal take turns (JobManager)
};

// The file name of frame `index` of a job ("frame_00042.png").
std::string job_frame_name(int index, ImageFormat format);
// The names of a job's manifest and archive in its folder.
inline constexpr const char* kJobManifestName = "job.json";
inline constexpr const char* kJobArchiveName = "frames.tar";
// The most bytes a manifest may have to be read at all (a real one has a few hundred).
inline constexpr std::size_t kMaxJobManifestBytes = 64 * 1024;

}  // namespace de
