// Batch jobs: a render request for every camera of a path (an orbit of N frames, or a list),
// rendered at batch priority one frame per scheduler task (so interactive frames get in between),
// each frame written atomically to the job's folder, then all of them into one tar archive
// (also written atomically). A crash leaves only whole frames and no half archive.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "protocol/cpp/render_request.h"
#include "protocol/cpp/responses.h"
#include "server/domain/clock.h"
#include "server/domain/render_service.h"
#include "server/domain/server_limits.h"

namespace de {

// A job is queued until its first frame starts, running until its last frame is written or it
// fails, is cancelled or the server stops (interrupted); the last four are final.
enum class JobState { queued, running, done, failed, cancelled, interrupted };
// The state's name in the REST contract ("queued", ...).
const char* job_state_name(JobState s);
bool is_final(JobState s);

class JobManager {
 public:
  // limits: max_job_frames and max_jobs. Throws std::runtime_error if `dir` cannot be made.
  JobManager(RenderService& renders, const Clock& clock, const ServerLimits& limits, std::filesystem::path dir);
  ~JobManager();

  // Checks the request against the limits and the data, and queues it; returns the job's id.
  std::string submit(const JobRequest& request);
  std::optional<JobDescription> describe(const std::string& id) const;
  std::vector<JobDescription> list() const;

  enum class Removal { cancelled, deleted, not_found };
  // Cancels a queued or running job (its finished frames stay), or deletes a finished one.
  Removal cancel_or_delete(const std::string& id);

  // A finished frame's file and format, or nullopt.
  struct FrameFile {
    std::filesystem::path path;
    ImageFormat format;
  };
  std::optional<FrameFile> frame_file(const std::string& id, int index) const;
  // The archive, once the job is done; throws Conflict while it is not.
  std::optional<std::filesystem::path> archive_file(const std::string& id) const;

  // Stops every unfinished job (interrupted); a frame being rendered finishes.
  void stop();

  struct Job;

 private:
  void run_frame(const std::shared_ptr<Job>& job);
  void finish(const std::shared_ptr<Job>& job, JobState state, const std::string& error = {});

  RenderService& renders_;
  const Clock& clock_;
  const ServerLimits limits_;
  std::filesystem::path dir_;
  mutable std::mutex lock_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::uint64_t next_number_ = 1;
  std::atomic<bool> stopping_{false};
};

// The file name of frame `index` of a job ("frame_00042.png").
std::string job_frame_name(int index, ImageFormat format);

}  // namespace de
