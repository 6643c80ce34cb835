// Batch jobs, their state machine and scheduling: a render request for every camera of a path
// (an orbit of N frames, or a list), rendered at batch priority one frame per scheduler task (so
// interactive frames get in between), each frame written atomically to the job's folder, then
// all of them into one tar archive (job_archive.h, also written atomically). A crash leaves only
// whole frames and no half archive.
//
// Each job's folder also holds its manifest (job_store.h), rewritten whenever its state or
// frames_done changes, so that a server started again on the same folder lists the jobs it had:
// finished ones as they were, unfinished ones (the process was killed) interrupted with the
// frames they had finished.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "protocol/cpp/render_request.h"
#include "protocol/cpp/responses.h"
#include "server/domain/job.h"
#include "server/domain/render_service.h"
#include "server/domain/server_limits.h"

namespace de {

class JobManager {
 public:
  // limits: max_job_frames and max_jobs. Throws std::runtime_error if `dir` cannot be made.
  // Restores the jobs of an earlier server from `dir` (see restore()). Jobs are ordered by
  // their number, which survives a restart.
  JobManager(RenderService& renders, const ServerLimits& limits, std::filesystem::path dir);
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

 private:
  void run_frame(const std::shared_ptr<Job>& job);
  void finish(const std::shared_ptr<Job>& job, JobState state, const std::string& error = {});

  // Scans `dir_` once, at construction: removes temporaries from every job folder and lists each
  // job whose manifest is valid; anything else is left alone, with one line on stderr.
  void restore();
  // Keeps the newest max_jobs restored jobs (all of them finished), forgetting older ones.
  void keep_within_limit(std::vector<std::shared_ptr<Job>>& restored);
  // Writes the job's manifest from its current state; a failure is logged, not thrown (the job
  // goes on, it just would not survive a restart).
  void save_manifest(const std::shared_ptr<Job>& job) noexcept;
  // Runs `write` on the job's folder unless the job was forgotten (its folder removed); false
  // then. Writes and removal of one folder take turns, so no write lands in a removed folder.
  // Takes the job's folder lock, then lock_: never call it (or remove_folder) holding lock_.
  bool write_in_folder(Job& job, const std::function<void()>& write);
  // Removes a forgotten job's folder, once no write into it is under way. Call without lock_.
  static void remove_folder(Job& job);

  RenderService& renders_;
  const ServerLimits limits_;
  std::filesystem::path dir_;
  mutable std::mutex lock_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::uint64_t next_number_ = 1;
  std::atomic<bool> stopping_{false};
};

}  // namespace de
