#include "server/domain/job_manager.h"

#include <archive.h>
#include <archive_entry.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "core/util/atomic_file.h"
#include "server/domain/frame_renderer.h"
#include "server/domain/session_manager.h"

namespace de {

namespace fs = std::filesystem;

struct JobManager::Job {
  std::string id;
  std::uint64_t number = 0;
  JobRequest request;
  fs::path dir;
  int total = 0;
  std::string state = "queued";  // queued, running, done, cancelled, failed, interrupted
  std::string error;
  int done = 0;
  std::atomic<bool> cancel{false};
  std::shared_ptr<const CachedScene> scene;
  std::chrono::system_clock::time_point created = std::chrono::system_clock::now();
  double render_ms = 0;
};

std::string job_frame_name(int index, ImageFormat format) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05d", index);
  return std::string(name) + format_info(format).extension;
}

namespace {

bool finished(const std::string& state) { return state != "queued" && state != "running"; }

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

JobManager::JobManager(ServerContext& ctx, fs::path dir) : ctx_(ctx), dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--jobs-dir: cannot create '" + dir_.string() + "': " + ec.message());
}

JobManager::~JobManager() { stop(); }

std::string JobManager::submit(const JobRequest& request) {
  const RenderRequest& f = request.frame;
  check_image_size(ctx_, f.settings.width, f.settings.height);
  const int total = request.orbit_frames > 0 ? request.orbit_frames : int(request.cameras.size());
  if (total > ctx_.limits.max_job_frames) {
    throw ApiError(413, request.orbit_frames > 0 ? "orbit.frames" : "cameras",
                   std::to_string(total) + " frames is over this server's limit of " + std::to_string(ctx_.limits.max_job_frames));
  }
  find_dataset(ctx_, f.scene.dataset);  // 404 now rather than a failed job later
  auto job = std::make_shared<Job>();
  job->request = request;
  job->total = total;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_) throw ApiError(503, "", "the server is shutting down");
    if (int(jobs_.size()) >= ctx_.limits.max_jobs) {
      // Make room by forgetting the oldest finished job (its files go too).
      auto oldest = jobs_.end();
      for (auto it = jobs_.begin(); it != jobs_.end(); ++it)
        if (finished(it->second->state) && (oldest == jobs_.end() || it->second->created < oldest->second->created)) oldest = it;
      if (oldest == jobs_.end())
        throw ApiError(429, "jobs", "this server already runs its maximum of " + std::to_string(ctx_.limits.max_jobs) + " jobs");
      std::error_code ec;
      fs::remove_all(oldest->second->dir, ec);
      jobs_.erase(oldest);
    }
    job->id = random_hex_id();
    job->number = next_number_++;
    job->dir = dir_ / job->id;
    std::error_code ec;
    fs::create_directories(job->dir, ec);
    if (ec) throw ApiError(500, "", "cannot create the job's folder: " + ec.message());
    jobs_[job->id] = job;
  }
  ctx_.scheduler.post(Priority::batch, job->number, [this, job] { run_frame(job); });
  return job->id;
}

void JobManager::finish(const std::shared_ptr<Job>& job, const std::string& state, const std::string& error) {
  std::lock_guard<std::mutex> g(lock_);
  if (!finished(job->state)) {
    job->state = state;
    job->error = error;
  }
  job->scene.reset();
}

void JobManager::run_frame(const std::shared_ptr<Job>& job) {
  if (stopping_) return finish(job, "interrupted");
  int index = 0;
  {
    std::lock_guard<std::mutex> g(lock_);
    if (finished(job->state)) {  // cancelled (or interrupted) while queued
      job->scene.reset();
      return;
    }
    job->state = "running";
    index = job->done;
  }
  const RenderRequest& f = job->request.frame;
  try {
    if (!job->scene) job->scene = scene_for(ctx_, f.scene);
    const RenderScene& scene = *job->scene->scene;
    Camera camera;
    if (job->request.orbit_frames > 0) {
      const Camera start = resolve_camera(job->request.orbit_start, scene, f.settings.width, f.settings.height);
      camera = orbit(start, 2 * std::numbers::pi_v<float> * float(index) / float(job->total));
    } else {
      camera = resolve_camera(job->request.cameras[std::size_t(index)], scene, f.settings.width, f.settings.height);
    }
    Framebuffer fb(f.settings.width, f.settings.height);
    const EncodedImage img = render_and_encode(scene, camera, f.settings, f.accumulate, true, fb, f.format, f.quality);
    ctx_.metrics.frame_rendered(FrameKind::batch, img.render_ms, img.rays);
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
      return finish(job, "done");
    }
  } catch (const std::exception& e) {
    return finish(job, "failed", e.what());
  }
  if (!ctx_.scheduler.post(Priority::batch, job->number, [this, job] { run_frame(job); })) finish(job, "interrupted");
}

std::optional<nlohmann::json> JobManager::describe(const std::string& id) const {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  const Job& j = *it->second;
  const std::string base = "/api/v1/jobs/" + j.id;
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < j.done; ++i) frames.push_back(base + "/frames/" + std::to_string(i));
  return nlohmann::json{{"id", j.id},
                        {"state", j.state},
                        {"dataset", j.request.frame.scene.dataset},
                        {"frames_total", j.total},
                        {"frames_done", j.done},
                        {"progress", double(j.done) / double(j.total)},
                        {"render_ms", j.render_ms},
                        {"error", j.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(j.error)},
                        {"frames", frames},
                        {"archive", j.state == "done" ? nlohmann::json(base + "/archive") : nlohmann::json(nullptr)}};
}

nlohmann::json JobManager::list() const {
  std::vector<std::string> ids;
  {
    std::lock_guard<std::mutex> g(lock_);
    for (const auto& [id, job] : jobs_) ids.push_back(id);
  }
  nlohmann::json out = nlohmann::json::array();
  for (const auto& id : ids)
    if (auto d = describe(id)) {
      d->erase("frames");
      out.push_back(*d);
    }
  return out;
}

JobManager::Removal JobManager::cancel_or_delete(const std::string& id) {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return Removal::not_found;
  Job& j = *it->second;
  if (!finished(j.state)) {
    j.cancel = true;
    j.state = "cancelled";  // the queued frame task sees the flag and does nothing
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
  if (it->second->state != "done")
    throw ApiError(409, "", "job " + id + " is " + it->second->state + "; its archive exists once it is done");
  return it->second->dir / "frames.tar";
}

void JobManager::stop() {
  if (stopping_.exchange(true)) return;
  std::lock_guard<std::mutex> g(lock_);
  for (auto& [id, job] : jobs_)
    if (!finished(job->state)) {
      job->cancel = true;
      job->state = "interrupted";
    }
}

}  // namespace de
