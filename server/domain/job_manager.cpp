#include "server/domain/job_manager.h"

#include <archive.h>
#include <archive_entry.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "core/util/atomic_file.h"
#include "server/domain/domain_errors.h"
#include "server/domain/random_id.h"

namespace de {

namespace fs = std::filesystem;

struct JobManager::Job {
  std::string id;
  std::uint64_t number = 0;
  JobRequest request;
  fs::path dir;
  int total = 0;
  JobState state = JobState::queued;
  std::string error;
  int done = 0;
  std::shared_ptr<const CachedScene> scene;  // held from the first frame to the last
  Clock::time_point created;
  double render_ms = 0;
};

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

namespace {

// A tar of the job's frames, through libarchive, written beside the target and renamed.
void write_archive(const fs::path& target, const fs::path& dir, int frames, ImageFormat format) {
  const std::string tmp = temporary_path_beside(target.string());
  archive* a = archive_write_new();
  archive_write_set_format_pax_restricted(a);
  auto fail = [&](const std::string& what) {
    const std::string why = archive_error_string(a) ? archive_error_string(a) : "unknown error";
    archive_write_free(a);
    discard_temporary(tmp);
    throw std::runtime_error(target.string() + ": " + what + ": " + why);
  };
  if (archive_write_open_filename(a, tmp.c_str()) != ARCHIVE_OK) fail("cannot create");
  std::vector<char> bytes;
  for (int i = 0; i < frames; ++i) {
    const std::string name = job_frame_name(i, format);
    std::ifstream in(dir / name, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, name.c_str());
    archive_entry_set_size(e, la_int64_t(bytes.size()));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    archive_entry_set_mtime(e, std::time(nullptr), 0);
    const bool ok = archive_write_header(a, e) == ARCHIVE_OK &&
                    archive_write_data(a, bytes.data(), bytes.size()) == la_ssize_t(bytes.size());
    archive_entry_free(e);
    if (!ok) fail("cannot add " + name);
  }
  if (archive_write_close(a) != ARCHIVE_OK) fail("cannot finish");
  archive_write_free(a);
  move_into_place(tmp, target.string());
}

}  // namespace

JobManager::JobManager(RenderService& renders, const Clock& clock, const ServerLimits& limits, fs::path dir)
    : renders_(renders), clock_(clock), limits_(limits), dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--jobs-dir: cannot create '" + dir_.string() + "': " + ec.message());
}

JobManager::~JobManager() { stop(); }

std::string JobManager::submit(const JobRequest& request) {
  const RenderRequest& f = request.frame;
  renders_.check_image_size(f.settings.width, f.settings.height);
  const int total = request.orbit_frames > 0 ? request.orbit_frames : int(request.cameras.size());
  if (total > limits_.max_job_frames) {
    throw TooLarge(request.orbit_frames > 0 ? "orbit.frames" : "cameras",
                   std::to_string(total) + " frames is over this server's limit of " + std::to_string(limits_.max_job_frames));
  }
  renders_.check_dataset(f.scene.dataset);  // now rather than a failed job later
  auto job = std::make_shared<Job>();
  job->request = request;
  job->total = total;
  job->created = clock_.now();
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_) throw Unavailable("", "the server is shutting down");
    if (int(jobs_.size()) >= limits_.max_jobs) {
      // Make room by forgetting the oldest finished job (its files go too).
      auto oldest = jobs_.end();
      for (auto it = jobs_.begin(); it != jobs_.end(); ++it)
        if (is_final(it->second->state) && (oldest == jobs_.end() || it->second->created < oldest->second->created)) oldest = it;
      if (oldest == jobs_.end())
        throw Busy("jobs", "this server already runs its maximum of " + std::to_string(limits_.max_jobs) + " jobs");
      std::error_code ec;
      fs::remove_all(oldest->second->dir, ec);
      jobs_.erase(oldest);
    }
    job->id = random_hex_id();
    job->number = next_number_++;
    job->dir = dir_ / job->id;
    std::error_code ec;
    fs::create_directories(job->dir, ec);
    if (ec) throw InternalFailure("", "cannot create the job's folder: " + ec.message());
    jobs_[job->id] = job;
  }
  renders_.schedule(Priority::batch, job->number, [this, job] { run_frame(job); });
  return job->id;
}

void JobManager::finish(const std::shared_ptr<Job>& job, JobState state, const std::string& error) {
  std::lock_guard<std::mutex> g(lock_);
  if (!is_final(job->state)) {
    job->state = state;
    job->error = error;
  }
  job->scene.reset();
}

void JobManager::run_frame(const std::shared_ptr<Job>& job) {
  if (stopping_) return finish(job, JobState::interrupted);
  int index = 0;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (is_final(job->state)) {  // cancelled (or interrupted) while queued
      job->scene.reset();
      return;
    }
    job->state = JobState::running;
    index = job->done;
  }
  const RenderRequest& f = job->request.frame;
  try {
    if (!job->scene) job->scene = renders_.scene(f.scene);
    ImageOrder order = image_order(f, FrameKind::batch);
    if (job->request.orbit_frames > 0) {
      order.camera = job->request.orbit_start;
      order.orbit_angle = 2 * std::numbers::pi_v<float> * float(index) / float(job->total);
    } else {
      order.camera = job->request.cameras[std::size_t(index)];
    }
    Framebuffer fb(f.settings.width, f.settings.height);
    const RenderedImage img = renders_.render(*job->scene, order, fb);
    write_file_atomically((job->dir / job_frame_name(index, f.format)).string(), img.bytes.data(), img.bytes.size());
    bool last = false;
    {
      std::lock_guard<std::mutex> g(lock_);
      job->done = index + 1;
      job->render_ms += img.render_ms;
      last = job->done == job->total;
    }
    if (last) {
      write_archive(job->dir / "frames.tar", job->dir, job->total, f.format);
      return finish(job, JobState::done);
    }
  } catch (const std::exception& e) {
    return finish(job, JobState::failed, e.what());
  }
  if (!renders_.schedule(Priority::batch, job->number, [this, job] { run_frame(job); })) finish(job, JobState::interrupted);
}

namespace {

JobDescription description_of(const JobManager::Job& j);

}  // namespace

std::optional<JobDescription> JobManager::describe(const std::string& id) const {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return description_of(*it->second);
}

std::vector<JobDescription> JobManager::list() const {
  std::lock_guard<std::mutex> g(lock_);
  std::vector<JobDescription> out;
  for (const auto& [id, job] : jobs_) out.push_back(description_of(*job));
  return out;
}

namespace {

JobDescription description_of(const JobManager::Job& j) {
  JobDescription d;
  d.id = j.id;
  d.state = job_state_name(j.state);
  d.dataset = j.request.frame.scene.dataset;
  d.frames_total = j.total;
  d.frames_done = j.done;
  d.render_ms = j.render_ms;
  d.error = j.error;
  d.has_archive = j.state == JobState::done;
  return d;
}

}  // namespace

JobManager::Removal JobManager::cancel_or_delete(const std::string& id) {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return Removal::not_found;
  Job& j = *it->second;
  if (!is_final(j.state)) {
    j.state = JobState::cancelled;  // the queued frame task sees it and does nothing
    return Removal::cancelled;
  }
  std::error_code ec;
  fs::remove_all(j.dir, ec);
  jobs_.erase(it);
  return Removal::deleted;
}

std::optional<JobManager::FrameFile> JobManager::frame_file(const std::string& id, int index) const {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || index < 0 || index >= it->second->done) return std::nullopt;
  const ImageFormat format = it->second->request.frame.format;
  return FrameFile{it->second->dir / job_frame_name(index, format), format};
}

std::optional<fs::path> JobManager::archive_file(const std::string& id) const {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  if (it->second->state != JobState::done)
    throw Conflict("", "job " + id + " is " + job_state_name(it->second->state) + "; its archive exists once it is done");
  return it->second->dir / "frames.tar";
}

void JobManager::stop() {
  if (stopping_.exchange(true)) return;
  std::lock_guard<std::mutex> g(lock_);
  for (auto& [id, job] : jobs_)
    if (!is_final(job->state)) job->state = JobState::interrupted;
}

}  // namespace de
