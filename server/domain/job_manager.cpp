#include "server/domain/job_manager.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numbers>

#include "core/util/atomic_file.h"
#include "protocol/cpp/json_fields.h"
#include "server/domain/domain_errors.h"
#include "server/domain/job_archive.h"
#include "server/domain/job_store.h"
#include "server/domain/random_id.h"

namespace de {

namespace fs = std::filesystem;

JobManager::JobManager(RenderService& renders, const ServerLimits& limits, fs::path dir)
    : renders_(renders), limits_(limits), dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--jobs-dir: cannot create '" + dir_.string() + "': " + ec.message());
  restore();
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
  job->created = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::shared_ptr<Job> evicted;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_) throw Unavailable("", "the server is shutting down");
    if (int(jobs_.size()) >= limits_.max_jobs) {
      // Make room by forgetting the oldest finished job (its files go too).
      auto oldest = jobs_.end();
      for (auto it = jobs_.begin(); it != jobs_.end(); ++it)
        if (is_final(it->second->state) && (oldest == jobs_.end() || it->second->number < oldest->second->number)) oldest = it;
      if (oldest == jobs_.end())
        throw Busy("jobs", "this server already runs its maximum of " + std::to_string(limits_.max_jobs) + " jobs");
      evicted = oldest->second;
      evicted->forgotten = true;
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
  if (evicted) remove_folder(*evicted);
  save_manifest(job);
  renders_.schedule(Priority::batch, job->number, [this, job] { run_frame(job); });
  return job->id;
}

void JobManager::finish(const std::shared_ptr<Job>& job, JobState state, const std::string& error) {
  bool changed = false;
  {
    std::lock_guard<std::mutex> g(lock_);
    changed = !is_final(job->state);
    if (changed) {
      job->state = state;
      job->error = error;
    }
    job->scene.reset();
  }
  if (changed) save_manifest(job);
}

void JobManager::run_frame(const std::shared_ptr<Job>& job) {
  if (stopping_) return finish(job, JobState::interrupted);
  int index = 0;
  bool started = false;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (is_final(job->state)) {  // cancelled (or interrupted) while queued
      job->scene.reset();
      return;
    }
    started = job->state == JobState::queued;
    job->state = JobState::running;
    index = job->done;
  }
  if (started) save_manifest(job);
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
    const std::string frame = (job->dir / job_frame_name(index, f.format)).string();
    write_in_folder(*job, [&] { write_file_atomically(frame, img.bytes.data(), img.bytes.size()); });
    bool last = false;
    {
      std::lock_guard<std::mutex> g(lock_);
      job->done = index + 1;
      job->render_ms += img.render_ms;
      last = job->done == job->total;
    }
    save_manifest(job);
    if (last) {
      write_in_folder(*job, [&] { write_job_archive(job->dir / kJobArchiveName, job->dir, job->total, f.format); });
      return finish(job, JobState::done);
    }
  } catch (const RenderCancelled&) {
    return finish(job, JobState::interrupted);  // the server is stopping
  } catch (const DomainError& e) {
    return finish(job, JobState::failed, e.text());  // about the request or its data: the client's to read
  } catch (const std::exception& e) {
    // A file that could not be written: its message names server paths, which stay in the log.
    std::fprintf(stderr, "de-server: job %s failed: %s\n", job->id.c_str(), e.what());
    return finish(job, JobState::failed, "the job's files could not be written (see the server's log)");
  }
  if (!renders_.schedule(Priority::batch, job->number, [this, job] { run_frame(job); })) finish(job, JobState::interrupted);
}

namespace {

JobDescription description_of(const Job& j);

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

JobDescription description_of(const Job& j) {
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
  std::shared_ptr<Job> job;
  Removal removal = Removal::not_found;
  {
    std::lock_guard<std::mutex> g(lock_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return Removal::not_found;
    job = it->second;
    if (!is_final(job->state)) {
      job->state = JobState::cancelled;  // the queued frame task sees it and does nothing
      removal = Removal::cancelled;
    } else {
      job->forgotten = true;
      jobs_.erase(it);
      removal = Removal::deleted;
    }
  }
  if (removal == Removal::cancelled) save_manifest(job);
  if (removal == Removal::deleted) remove_folder(*job);
  return removal;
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
  return it->second->dir / kJobArchiveName;
}

void JobManager::stop() {
  if (stopping_.exchange(true)) return;
  std::vector<std::shared_ptr<Job>> stopped;
  {
    std::lock_guard<std::mutex> g(lock_);
    for (auto& [id, job] : jobs_) {
      if (is_final(job->state)) continue;
      job->state = JobState::interrupted;
      stopped.push_back(job);
    }
  }
  for (const auto& job : stopped) save_manifest(job);
}

// --- files ---

bool JobManager::write_in_folder(Job& job, const std::function<void()>& write) {
  std::lock_guard<std::mutex> folder(job.folder_lock);
  {
    std::lock_guard<std::mutex> g(lock_);
    if (job.forgotten) return false;
  }
  write();
  return true;
}

void JobManager::remove_folder(Job& job) {
  std::lock_guard<std::mutex> folder(job.folder_lock);
  std::error_code ec;
  fs::remove_all(job.dir, ec);
}

void JobManager::save_manifest(const std::shared_ptr<Job>& job) noexcept {
  try {
    // The snapshot is taken inside the folder's turn, so of two writers the later one also
    // writes the later state.
    write_in_folder(*job, [&] {
      std::string text;
      {
        std::lock_guard<std::mutex> g(lock_);
        text = json_text(manifest_json(*job));
      }
      write_file_atomically((job->dir / kJobManifestName).string(), text.data(), text.size());
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "de-server: job %s: cannot write its manifest: %s\n", job->id.c_str(), e.what());
  }
}

// --- restoring the jobs of an earlier server ---

void JobManager::restore() {
  std::vector<fs::directory_entry> entries;
  try {
    entries = job_folder_entries(dir_);
  } catch (const std::exception& e) {
    log_not_restored(".", e.what());
    return;
  }
  std::vector<std::shared_ptr<Job>> restored, changed;
  for (const fs::directory_entry& entry : entries) {
    try {
      RestoredJob r = restore_job_folder(entry);
      next_number_ = std::max(next_number_, r.job->number + 1);
      restored.push_back(r.job);
      if (r.changed) changed.push_back(r.job);
    } catch (const std::exception& e) {  // one bad folder must not keep the server from starting
      log_not_restored(entry.path().filename().string(), e.what());
    }
  }
  keep_within_limit(restored);
  {
    std::lock_guard<std::mutex> g(lock_);
    for (const auto& job : restored) jobs_[job->id] = job;
  }
  for (const auto& job : changed) save_manifest(job);  // skips the forgotten ones
}

void JobManager::keep_within_limit(std::vector<std::shared_ptr<Job>>& restored) {
  if (restored.size() <= std::size_t(std::max(limits_.max_jobs, 0))) return;
  std::sort(restored.begin(), restored.end(), [](const auto& a, const auto& b) { return a->number > b->number; });
  const std::size_t keep = std::size_t(std::max(limits_.max_jobs, 0));
  for (std::size_t i = keep; i < restored.size(); ++i) {
    restored[i]->forgotten = true;  // not shared with any thread yet
    remove_folder(*restored[i]);
  }
  std::fprintf(stderr, "de-server: jobs dir: forgot the %zu oldest job(s) beyond the limit of %zu\n", restored.size() - keep,
               keep);
  restored.resize(keep);
}

}  // namespace de
