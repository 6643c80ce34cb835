#include "server/domain/job_manager.h"

#include <archive.h>
#include <archive_entry.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>

#include "core/util/atomic_file.h"
#include "protocol/cpp/json_fields.h"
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
  std::int64_t created = 0;                   // wall-clock seconds since 1970, for the manifest
  double render_ms = 0;
  bool forgotten = false;  // under lock_: no longer listed, its folder removed or being removed
  std::mutex folder_lock;  // see write_in_folder()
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

// The manifest's fields: what describe() and the file lookups need, nothing of the request.
nlohmann::json manifest_json(const JobManager::Job& j) {
  return {{"id", j.id},
          {"number", j.number},
          {"state", job_state_name(j.state)},
          {"dataset", j.request.frame.scene.dataset},
          {"format", format_info(j.request.frame.format).name},
          {"frames_total", j.total},
          {"frames_done", j.done},
          {"render_ms", j.render_ms},
          {"error", j.error},
          {"created", j.created}};
}

}  // namespace

JobManager::JobManager(RenderService& renders, const Clock& /*clock*/, const ServerLimits& limits, fs::path dir)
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
      write_in_folder(*job, [&] { write_archive(job->dir / kJobArchiveName, job->dir, job->total, f.format); });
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

namespace {

// Numbers and times a manifest may hold: integers JSON carries exactly, far from overflowing
// next_number_.
constexpr std::int64_t kMaxManifestInteger = std::int64_t(1) << 53;
// A data set's name is a file name; anything longer did not come from this server.
constexpr std::size_t kMaxDatasetName = 1024;
// How much of a reason is logged, so a hostile manifest cannot flood the log.
constexpr std::size_t kMaxLoggedText = 200;

// Why one entry of the jobs folder is not restored, naming the file or field at fault.
class NotRestored : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Text for a one-line log message: names and reasons may come from a hostile manifest or folder.
std::string one_line(std::string s) {
  if (s.size() > kMaxLoggedText) s = s.substr(0, kMaxLoggedText) + "...";
  for (char& c : s)
    if ((unsigned char)c < 0x20 || c == 0x7f) c = '?';
  return s;
}

void log_not_restored(const std::string& entry, const std::string& why) {
  std::fprintf(stderr, "de-server: jobs dir: not restoring '%s': %s\n", one_line(entry).c_str(), one_line(why).c_str());
}

// random_hex_id()'s format: 32 lowercase hex digits. Nothing else in the folder is a job's.
bool is_job_id(const std::string& s) {
  return s.size() == 32 && std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::vector<fs::directory_entry> entries_of(const fs::path& dir) {
  std::vector<fs::directory_entry> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) out.push_back(*it);
  if (ec) throw NotRestored("cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path() < b.path(); });
  return out;
}

// Removes what a killed process left half-written in a job's folder; returns the names of the
// regular files that remain (symbolic links are not followed, nor counted).
std::set<std::string> clean_folder(const fs::path& dir) {
  std::set<std::string> files;
  for (const fs::directory_entry& e : entries_of(dir)) {
    std::error_code ec;
    if (!fs::is_regular_file(e.symlink_status(ec))) continue;
    const std::string name = e.path().filename().string();
    if (is_temporary_name(name)) {
      fs::remove(e.path(), ec);
    } else {
      files.insert(name);
    }
  }
  return files;
}

// The manifest's bytes; refused past kMaxJobManifestBytes without reading further.
std::string read_manifest(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw NotRestored(std::string(kJobManifestName) + ": cannot be read");
  std::string text(kMaxJobManifestBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  if (text.size() > kMaxJobManifestBytes)
    throw NotRestored(std::string(kJobManifestName) + ": over " + std::to_string(kMaxJobManifestBytes) + " bytes");
  return text;
}

// Parsed as JSON from outside is: deep nesting refused while parsing, before anything walks it.
nlohmann::json parse_manifest(const std::string& text) {
  using json = nlohmann::json;
  const json::parser_callback_t shallow = [](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth) throw NotRestored(std::string(kJobManifestName) + ": nests too deep");
    return true;
  };
  try {
    return json::parse(text, shallow);
  } catch (const json::exception&) {
    throw NotRestored(std::string(kJobManifestName) + ": not valid JSON");
  }
}

constexpr JobState kAllStates[] = {JobState::queued, JobState::running,   JobState::done,
                                   JobState::failed, JobState::cancelled, JobState::interrupted};

std::set<std::string> state_names() {
  std::set<std::string> names;
  for (const JobState s : kAllStates) names.insert(job_state_name(s));
  return names;
}

JobState state_named(const std::string& name) {
  for (const JobState s : kAllStates)
    if (name == job_state_name(s)) return s;
  throw NotRestored("unknown state");  // choice() has checked it already
}

// How many frames from frame 0 on are in the folder without a gap.
int consecutive_frames(const std::set<std::string>& files, int total, ImageFormat format) {
  int n = 0;
  while (n < total && files.count(job_frame_name(n, format))) ++n;
  return n;
}

struct RestoredJob {
  std::shared_ptr<JobManager::Job> job;
  bool changed = false;  // its manifest must be rewritten
};

// A job as its manifest describes it, every field checked and the frames it claims checked
// against the folder. An unfinished job was cut short by a killed process: it becomes
// interrupted with the frames it had finished. Throws (NotRestored, RequestError) if invalid.
RestoredJob job_from_manifest(const nlohmann::json& manifest, const fs::path& dir, const std::set<std::string>& files) {
  JsonFields f(manifest, kJobManifestName);  // unknown fields are ignored: a newer server may add some
  auto job = std::make_shared<JobManager::Job>();
  job->dir = dir;
  job->id = f.string("id");
  if (job->id != dir.filename().string()) throw NotRestored(f.path_of("id") + ": is not the folder's name");
  job->number = std::uint64_t(f.integer("number", 1, kMaxManifestInteger));
  const JobState saved = state_named(f.choice("state", state_names()));
  job->request.frame.scene.dataset = f.string("dataset");
  if (job->request.frame.scene.dataset.empty() || job->request.frame.scene.dataset.size() > kMaxDatasetName)
    throw NotRestored(f.path_of("dataset") + ": empty or too long");
  const std::string format = f.string("format");
  const std::optional<ImageFormat> served = served_format_named(format);
  if (!served) throw NotRestored(f.path_of("format") + ": '" + format + "' is not a format jobs write");
  job->request.frame.format = *served;
  job->total = int(f.integer("frames_total", 1, kMaxJobFrames));
  const int saved_done = int(f.integer("frames_done", 0, job->total));
  job->render_ms = f.number("render_ms", 0, std::numeric_limits<double>::max());
  job->error = f.string("error");
  job->created = f.integer("created", 0, kMaxManifestInteger);

  const int present = consecutive_frames(files, job->total, *served);
  RestoredJob out{job, false};
  if (saved == JobState::done) {
    // Served as it was: every frame and the archive must be there.
    if (saved_done != job->total || present != job->total)
      throw NotRestored("done, but " + job_frame_name(present, *served) + " is missing");
    if (!files.count(kJobArchiveName)) throw NotRestored(std::string("done, but ") + kJobArchiveName + " is missing");
    job->state = JobState::done;
    job->done = job->total;
  } else if (!is_final(saved)) {
    job->state = JobState::interrupted;
    job->done = present;
    out.changed = true;
  } else {
    // Never more frames than the folder holds, so every frame listed can be served.
    job->state = saved;
    job->done = std::min(saved_done, present);
    out.changed = job->done != saved_done;
  }
  return out;
}

// One entry of the jobs folder as a job, or NotRestored saying why not.
RestoredJob restore_entry(const fs::directory_entry& entry) {
  std::error_code ec;
  const std::string name = entry.path().filename().string();
  if (!fs::is_directory(entry.symlink_status(ec)) || !is_job_id(name)) throw NotRestored("not a job's folder");
  const std::set<std::string> files = clean_folder(entry.path());
  if (!files.count(kJobManifestName)) throw NotRestored(std::string("no ") + kJobManifestName + " (or not a regular file)");
  return job_from_manifest(parse_manifest(read_manifest(entry.path() / kJobManifestName)), entry.path(), files);
}

}  // namespace

void JobManager::restore() {
  std::vector<fs::directory_entry> entries;
  try {
    entries = entries_of(dir_);
  } catch (const std::exception& e) {
    log_not_restored(".", e.what());
    return;
  }
  std::vector<std::shared_ptr<Job>> restored, changed;
  for (const fs::directory_entry& entry : entries) {
    try {
      RestoredJob r = restore_entry(entry);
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
  std::fprintf(stderr, "de-server: jobs dir: forgot the %zu oldest job(s) beyond the limit of %zu\n", restored.size() - keep, keep);
  restored.resize(keep);
}

}  // namespace de
