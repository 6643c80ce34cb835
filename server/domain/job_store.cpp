#include "server/domain/job_store.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>

#include "core/util/atomic_file.h"
#include "protocol/cpp/json_fields.h"

namespace de {

namespace fs = std::filesystem;

nlohmann::json manifest_json(const Job& j) {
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

// random_hex_id()'s format: 32 lowercase hex digits. Nothing else in the folder is a job's.
bool is_job_id(const std::string& s) {
  return s.size() == 32 &&
         std::all_of(s.begin(), s.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// Removes what a killed process left half-written in a job's folder; returns the names of the
// regular files that remain (symbolic links are not followed, nor counted).
std::set<std::string> clean_folder(const fs::path& dir) {
  std::set<std::string> files;
  for (const fs::directory_entry& e : job_folder_entries(dir)) {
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

// A job as its manifest describes it, every field checked and the frames it claims checked
// against the folder. An unfinished job was cut short by a killed process: it becomes
// interrupted with the frames it had finished. Throws (NotRestored, RequestError) if invalid.
RestoredJob job_from_manifest(const nlohmann::json& manifest, const fs::path& dir, const std::set<std::string>& files) {
  JsonFields f(manifest, kJobManifestName);  // unknown fields are ignored: a newer server may add some
  auto job = std::make_shared<Job>();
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

}  // namespace

void log_not_restored(const std::string& entry, const std::string& why) {
  std::fprintf(stderr, "de-server: jobs dir: not restoring '%s': %s\n", one_line(entry).c_str(), one_line(why).c_str());
}

std::vector<fs::directory_entry> job_folder_entries(const fs::path& dir) {
  std::vector<fs::directory_entry> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) out.push_back(*it);
  if (ec) throw NotRestored("cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path() < b.path(); });
  return out;
}

RestoredJob restore_job_folder(const fs::directory_entry& entry) {
  std::error_code ec;
  const std::string name = entry.path().filename().string();
  if (!fs::is_directory(entry.symlink_status(ec)) || !is_job_id(name)) throw NotRestored("not a job's folder");
  const std::set<std::string> files = clean_folder(entry.path());
  if (!files.count(kJobManifestName)) throw NotRestored(std::string("no ") + kJobManifestName + " (or not a regular file)");
  return job_from_manifest(parse_manifest(read_manifest(entry.path() / kJobManifestName)), entry.path(), files);
}

}  // namespace de
