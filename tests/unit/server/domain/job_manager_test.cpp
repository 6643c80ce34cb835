// Batch jobs' states with a fake render service: queued → running → done (frames, then the
// archive), cancelled while queued, failed, interrupted by the server's stop; and the limits.
// Then restarts: a new JobManager on the same folder, as a restarted server makes, lists the
// jobs the folder's manifests describe and leaves everything else alone.
#include "server/domain/job_manager.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>

#include "core/util/atomic_file.h"
#include "server/domain/random_id.h"
#include "tests/unit/server/domain/test_doubles.h"
#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

namespace fs = std::filesystem;

JobRequest orbit_job(int frames, const std::string& dataset = "helix") {
  JobRequest j;
  j.frame.scene.dataset = dataset;
  j.frame.settings.width = 8;
  j.frame.settings.height = 6;
  j.frame.format = ImageFormat::png;
  j.orbit_frames = frames;
  return j;
}

struct JobFixture {
  TempDir dir;
  FakeRenderService renders;
  ServerLimits limits = make_limits();
  JobManager jobs{renders, limits, dir.path()};

  static ServerLimits make_limits() {
    ServerLimits l;
    l.max_job_frames = 10;
    l.max_jobs = 2;
    return l;
  }
  std::string state(const std::string& id) const { return jobs.describe(id)->state; }
};

TEST(JobManager, RunsOneFramePerTaskThenArchivesAndIsDone) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  EXPECT_EQ(f.state(id), "queued");
  ASSERT_EQ(f.renders.tasks.size(), 1u);
  EXPECT_EQ(f.renders.tasks.front().priority, Priority::batch);
  EXPECT_THROW(f.jobs.archive_file(id), Conflict);

  f.renders.run_next();
  EXPECT_EQ(f.state(id), "running");
  EXPECT_EQ(f.jobs.describe(id)->frames_done, 1);
  EXPECT_EQ(f.renders.tasks.size(), 1u);  // the next frame, queued behind whatever came meanwhile
  ASSERT_TRUE(f.jobs.frame_file(id, 0));
  EXPECT_TRUE(fs::exists(f.jobs.frame_file(id, 0)->path));
  EXPECT_FALSE(f.jobs.frame_file(id, 1));

  f.renders.run_all();
  const JobDescription done = *f.jobs.describe(id);
  EXPECT_EQ(done.state, "done");
  EXPECT_EQ(done.frames_done, 3);
  EXPECT_TRUE(done.has_archive);
  EXPECT_TRUE(done.error.empty());
  const auto archive = f.jobs.archive_file(id);
  ASSERT_TRUE(archive);
  EXPECT_TRUE(fs::exists(*archive));
  EXPECT_EQ(f.jobs.frame_file(id, 2)->path.filename(), "frame_00002.png");

  // One orbit: frame i turned by 2πi/N from the start camera, each a fresh image.
  ASSERT_EQ(f.renders.orders.size(), 3u);
  EXPECT_FLOAT_EQ(*f.renders.orders[0].orbit_angle, 0.0f);
  EXPECT_FLOAT_EQ(*f.renders.orders[1].orbit_angle, 2 * std::numbers::pi_v<float> / 3);
  for (const ImageOrder& o : f.renders.orders) {
    EXPECT_TRUE(o.reset);
    EXPECT_EQ(o.kind, FrameKind::batch);
    EXPECT_EQ(o.format, ImageFormat::png);
  }
}

TEST(JobManager, CameraListsRenderEachCameraAsGiven) {
  JobFixture f;
  JobRequest j = orbit_job(0);
  j.cameras = {CameraChoice{}, CameraChoice{}};
  const std::string id = f.jobs.submit(j);
  f.renders.run_all();
  EXPECT_EQ(f.state(id), "done");
  ASSERT_EQ(f.renders.orders.size(), 2u);
  EXPECT_FALSE(f.renders.orders[0].orbit_angle);
}

TEST(JobManager, CancelledWhileQueuedRendersNothingAndADeleteRemovesIt) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  EXPECT_EQ(f.jobs.cancel_or_delete(id), JobManager::Removal::cancelled);
  EXPECT_EQ(f.state(id), "cancelled");
  f.renders.run_all();
  EXPECT_TRUE(f.renders.orders.empty());
  EXPECT_EQ(f.state(id), "cancelled");
  EXPECT_EQ(f.jobs.cancel_or_delete(id), JobManager::Removal::deleted);
  EXPECT_FALSE(f.jobs.describe(id));
  EXPECT_EQ(f.jobs.cancel_or_delete(id), JobManager::Removal::not_found);
}

TEST(JobManager, CancelledWhileRunningKeepsItsFinishedFrames) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.renders.run_next();
  f.jobs.cancel_or_delete(id);
  f.renders.run_all();
  const JobDescription d = *f.jobs.describe(id);
  EXPECT_EQ(d.state, "cancelled");
  EXPECT_EQ(d.frames_done, 1);
  EXPECT_FALSE(d.has_archive);
  EXPECT_TRUE(f.jobs.frame_file(id, 0));
}

TEST(JobManager, AFailedFrameFailsTheJobWithItsError) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.renders.failure = [] { throw InvalidField("dataset", "data set 'helix' cannot be read: helix.dee: bad CRC"); };
  f.renders.run_all();
  const JobDescription d = *f.jobs.describe(id);
  EXPECT_EQ(d.state, "failed");
  EXPECT_EQ(d.error, "dataset: data set 'helix' cannot be read: helix.dee: bad CRC");  // what() names the field
  EXPECT_TRUE(f.renders.tasks.empty());
}

TEST(JobManager, AFailureOfItsOwnFilesNamesNoServerPath) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.renders.failure = [] { throw std::runtime_error("/srv/secret/jobs/frame_00000.png: disk on fire"); };
  f.renders.run_all();
  const JobDescription d = *f.jobs.describe(id);
  EXPECT_EQ(d.state, "failed");
  EXPECT_EQ(d.error.find("/srv"), std::string::npos) << d.error;
  EXPECT_NE(d.error.find("server's log"), std::string::npos) << d.error;
}

TEST(JobManager, AFrameCancelledByShutdownLeavesTheJobInterrupted) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.renders.failure = [] { throw RenderCancelled(); };
  f.renders.run_all();
  EXPECT_EQ(f.state(id), "interrupted");
}

TEST(JobManager, StopInterruptsUnfinishedJobsAndRefusesNewOnes) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.jobs.stop();
  EXPECT_EQ(f.state(id), "interrupted");
  f.renders.run_all();
  EXPECT_TRUE(f.renders.orders.empty());
  EXPECT_EQ(f.state(id), "interrupted");
  EXPECT_THROW(f.jobs.submit(orbit_job(1)), Unavailable);
}

TEST(JobManager, ASchedulerThatStoppedInterruptsTheJob) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  f.renders.stopped = true;  // the next frame cannot be queued
  f.renders.run_next();
  EXPECT_EQ(f.state(id), "interrupted");
  EXPECT_EQ(f.jobs.describe(id)->frames_done, 1);
}

TEST(JobManager, LimitsAndUnknownDataSets) {
  JobFixture f;
  try {
    f.jobs.submit(orbit_job(11));
    FAIL();
  } catch (const TooLarge& e) {
    EXPECT_EQ(e.field(), "orbit.frames");
  }
  JobRequest list = orbit_job(0);
  list.cameras.resize(11);
  try {
    f.jobs.submit(list);
    FAIL();
  } catch (const TooLarge& e) {
    EXPECT_EQ(e.field(), "cameras");
  }
  JobRequest big = orbit_job(1);
  big.frame.settings.width = big.frame.settings.height = 2048;
  EXPECT_THROW(f.jobs.submit(big), TooLarge);
  EXPECT_THROW(f.jobs.submit(orbit_job(1, "nope")), NotFound);
  EXPECT_TRUE(f.jobs.list().empty());
}

TEST(JobManager, AtTheCapTheOldestFinishedJobMakesRoom) {
  JobFixture f;
  const std::string first = f.jobs.submit(orbit_job(1));
  f.renders.run_all();
  const std::string second = f.jobs.submit(orbit_job(1));
  f.renders.run_all();
  const std::string third = f.jobs.submit(orbit_job(1));  // over max_jobs: the first goes
  EXPECT_FALSE(f.jobs.describe(first));
  EXPECT_TRUE(f.jobs.describe(second));
  EXPECT_FALSE(fs::exists(f.dir.path() / first));
  // Two unfinished jobs leave no room.
  EXPECT_EQ(f.jobs.cancel_or_delete(second), JobManager::Removal::deleted);
  const std::string fourth = f.jobs.submit(orbit_job(1));
  EXPECT_THROW(f.jobs.submit(orbit_job(1)), Busy);
  const auto all = f.jobs.list();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].state, "queued");
  (void)third;
  (void)fourth;
}

// --- restarts ---

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

nlohmann::json manifest_of(const fs::path& job_dir) { return nlohmann::json::parse(read_text(job_dir / "job.json")); }

// The names in a folder that either temporary scheme made.
std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (is_temporary_name(e.path().filename().string())) out.push_back(e.path().filename().string());
  return out;
}

// A manifest as this server writes it, for a finished job with no frames.
nlohmann::json valid_manifest(const std::string& id) {
  return {{"id", id},          {"number", 41},     {"state", "cancelled"}, {"dataset", "helix"}, {"format", "png"},
          {"frames_total", 3}, {"frames_done", 0}, {"render_ms", 0.0},     {"error", ""},        {"created", 1700000000}};
}

// A job folder made by hand, as a crash, an old version or an attacker could leave it.
fs::path plant(const fs::path& jobs_dir, const std::string& folder, const std::string& manifest) {
  const fs::path dir = jobs_dir / folder;
  fs::create_directories(dir);
  write_text(dir / "job.json", manifest);
  return dir;
}

TEST(JobManager, ADoneJobIsRestoredAsItWasByTheNextServer) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(3));
  const fs::path job_dir = f.dir.path() / id;
  ASSERT_TRUE(fs::exists(job_dir / "job.json")) << "written at submit";
  EXPECT_EQ(manifest_of(job_dir)["state"], "queued");
  EXPECT_LT(fs::file_size(job_dir / "job.json"), 512u) << "a small file, rewritten every frame";
  f.renders.run_all();
  const nlohmann::json saved = manifest_of(job_dir);
  EXPECT_EQ(saved["state"], "done");
  EXPECT_EQ(saved["frames_done"], 3);
  EXPECT_EQ(saved["format"], "png");

  JobManager again(f.renders, f.limits, f.dir.path());
  const auto d = again.describe(id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->state, "done");
  EXPECT_EQ(d->dataset, "helix");
  EXPECT_EQ(d->frames_total, 3);
  EXPECT_EQ(d->frames_done, 3);
  EXPECT_DOUBLE_EQ(d->render_ms, 3);
  EXPECT_TRUE(d->has_archive);
  const auto frame = again.frame_file(id, 2);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->path, job_dir / "frame_00002.png");
  EXPECT_EQ(frame->format, ImageFormat::png);
  EXPECT_EQ(again.archive_file(id), job_dir / "frames.tar");
  EXPECT_EQ(again.list().size(), 1u);
  EXPECT_EQ(read_text(job_dir / "job.json"), saved.dump()) << "a finished job's manifest is left as it was";
}

TEST(JobManager, ARunningJobComesBackInterruptedWithItsFinishedFramesAndNoTemporaries) {
  JobFixture f;
  const std::string id = f.jobs.submit(orbit_job(5));
  f.renders.run_next();
  f.renders.run_next();
  ASSERT_EQ(f.state(id), "running");
  const fs::path job_dir = f.dir.path() / id;
  // What kill -9 leaves: a frame and a manifest half-written, the archive begun; and a frame
  // after a gap, which does not count (frames are finished in order).
  write_text(temporary_path_beside((job_dir / "frame_00002.png").string()), "half a frame");
  write_text(temporary_path_beside((job_dir / "frames.tar").string()), "half an archive");
  AtomicFile open_manifest((job_dir / "job.json").string());
  open_manifest.append("{\"id\"", 5);
  write_text(job_dir / "frame_00004.png", "stray");
  ASSERT_EQ(temporaries_in(job_dir).size(), 3u);

  // The first manager is never stopped: as if its process had been killed.
  JobManager again(f.renders, f.limits, f.dir.path());
  EXPECT_TRUE(temporaries_in(job_dir).empty());
  const auto d = again.describe(id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->state, "interrupted");
  EXPECT_EQ(d->frames_done, 2);
  EXPECT_FALSE(d->has_archive);
  EXPECT_TRUE(again.frame_file(id, 1));
  EXPECT_FALSE(again.frame_file(id, 2));
  EXPECT_THROW(again.archive_file(id), Conflict);
  const nlohmann::json rewritten = manifest_of(job_dir);
  EXPECT_EQ(rewritten["state"], "interrupted");
  EXPECT_EQ(rewritten["frames_done"], 2);

  EXPECT_EQ(again.cancel_or_delete(id), JobManager::Removal::deleted);
  EXPECT_FALSE(fs::exists(job_dir));
}

TEST(JobManager, JobsOfAStoppedServerComeBackInterruptedAndTheNumberingContinues) {
  TempDir dir;
  FakeRenderService renders;
  ServerLimits limits = JobFixture::make_limits();
  std::string queued;
  {
    JobManager first(renders, limits, dir.path());
    const std::string done = first.submit(orbit_job(1));
    renders.run_all();
    queued = first.submit(orbit_job(2));
    EXPECT_EQ(renders.tasks.back().owner, 2u);
    first.stop();
    EXPECT_EQ(first.cancel_or_delete(done), JobManager::Removal::deleted);
  }
  renders.tasks.clear();
  JobManager again(renders, limits, dir.path());
  EXPECT_EQ(again.describe(queued)->state, "interrupted");
  EXPECT_EQ(again.describe(queued)->frames_done, 0);
  again.submit(orbit_job(1));
  EXPECT_EQ(renders.tasks.back().owner, 3u) << "numbers (the scheduler's owners) are not reused";
}

TEST(JobManager, RestoredJobsBeyondTheLimitAreForgottenOldestFirst) {
  TempDir dir;
  std::vector<std::string> ids;
  for (int number : {7, 3, 5}) {
    ids.push_back(random_hex_id());
    nlohmann::json m = valid_manifest(ids.back());
    m["number"] = number;
    plant(dir.path(), ids.back(), m.dump());
  }
  FakeRenderService renders;
  JobManager jobs(renders, JobFixture::make_limits(), dir.path());  // max_jobs 2
  EXPECT_TRUE(jobs.describe(ids[0]));
  EXPECT_FALSE(jobs.describe(ids[1])) << "number 3 is the oldest";
  EXPECT_FALSE(fs::exists(dir.path() / ids[1]));
  EXPECT_TRUE(jobs.describe(ids[2]));
  jobs.submit(orbit_job(1));  // a restored finished job makes room, as a finished one does
  EXPECT_EQ(renders.tasks.back().owner, 8u);
  EXPECT_FALSE(jobs.describe(ids[2]));
}

TEST(JobManager, HostileManifestsAreSkippedAndLeftAlone) {
  TempDir dir;
  const auto with = [](const std::string& id, const std::string& key, const nlohmann::json& value) {
    nlohmann::json m = valid_manifest(id);
    if (value.is_discarded()) {
      m.erase(key);
    } else {
      m[key] = value;
    }
    return m.dump();
  };
  const nlohmann::json missing = nlohmann::json::value_t::discarded;
  // Each case gets a folder named like a job; what its job.json holds.
  std::vector<std::pair<std::string, std::function<std::string(const std::string&)>>> cases = {
      {"garbage", [](const std::string&) { return std::string("{\"id\": \x01\xff nonsense"); }},
      {"empty", [](const std::string&) { return std::string(); }},
      {"not an object", [](const std::string&) { return std::string("[1, 2, 3]"); }},
      {"deep nesting", [](const std::string&) { return std::string(20000, '[') + std::string(20000, ']'); }},
      {"too big", [&](const std::string& id) { return with(id, "error", std::string(kMaxJobManifestBytes, 'x')); }},
      {"id of another folder", [&](const std::string& id) { return with(id, "id", random_hex_id()); }},
      {"a path in the id", [&](const std::string& id) { return with(id, "id", "../" + id); }},
      {"id missing", [&](const std::string& id) { return with(id, "id", missing); }},
      {"id a number", [&](const std::string& id) { return with(id, "id", 42); }},
      {"state unknown", [&](const std::string& id) { return with(id, "state", "exploded\nfake log line"); }},
      {"state a number", [&](const std::string& id) { return with(id, "state", 2); }},
      {"frames_total a string", [&](const std::string& id) { return with(id, "frames_total", "3"); }},
      {"frames_total huge", [&](const std::string& id) { return with(id, "frames_total", 1e300); }},
      {"frames_total zero", [&](const std::string& id) { return with(id, "frames_total", 0); }},
      {"frames_done past the total", [&](const std::string& id) { return with(id, "frames_done", 4); }},
      {"frames_done negative", [&](const std::string& id) { return with(id, "frames_done", -1); }},
      {"number beyond 64 bits", [&](const std::string& id) { return with(id, "number", 18446744073709551615ull); }},
      {"number zero", [&](const std::string& id) { return with(id, "number", 0); }},
      {"number fractional", [&](const std::string& id) { return with(id, "number", 2.5); }},
      {"render_ms negative", [&](const std::string& id) { return with(id, "render_ms", -1); }},
      {"created negative", [&](const std::string& id) { return with(id, "created", -1); }},
      {"format not served", [&](const std::string& id) { return with(id, "format", "tiff"); }},
      {"format a path", [&](const std::string& id) { return with(id, "format", "../../png"); }},
      {"dataset empty", [&](const std::string& id) { return with(id, "dataset", ""); }},
      {"error an object", [&](const std::string& id) { return with(id, "error", nlohmann::json::object()); }},
      {"done without frames",
       [&](const std::string& id) {
         nlohmann::json m = valid_manifest(id);
         m["state"] = "done";
         m["frames_done"] = 3;
         return m.dump();
       }},
  };
  std::vector<std::string> folders;
  for (const auto& [what, manifest] : cases) {
    folders.push_back(random_hex_id());
    plant(dir.path(), folders.back(), manifest(folders.back()));
  }
  // Not job folders at all: a name that is no id, a job.json that is a folder, no job.json, a
  // link to a job folder elsewhere; and one good job among them.
  plant(dir.path(), "notes", valid_manifest("notes").dump());
  const std::string folder_manifest = random_hex_id();
  fs::create_directories(dir.path() / folder_manifest / "job.json");
  const std::string no_manifest = random_hex_id();
  fs::create_directories(dir.path() / no_manifest);
  const std::string stale = temporary_path_beside((dir.path() / no_manifest / "frame_00000.png").string());
  write_text(stale, "half");
  TempDir elsewhere;
  const std::string real = random_hex_id();
  plant(elsewhere.path(), real, valid_manifest(real).dump());
  fs::create_directory_symlink(elsewhere.path() / real, dir.path() / real);
  const std::string good = random_hex_id();
  plant(dir.path(), good, valid_manifest(good).dump());

  FakeRenderService renders;
  ServerLimits limits = JobFixture::make_limits();
  limits.max_jobs = 100;
  testing::internal::CaptureStderr();
  JobManager jobs(renders, limits, dir.path());
  const std::string log = testing::internal::GetCapturedStderr();

  const auto listed = jobs.list();
  ASSERT_EQ(listed.size(), 1u) << log;
  EXPECT_EQ(listed[0].id, good);
  EXPECT_EQ(listed[0].state, "cancelled");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_TRUE(fs::exists(dir.path() / folders[i] / "job.json")) << cases[i].first << ": left alone";
    EXPECT_NE(log.find("'" + folders[i] + "'"), std::string::npos) << cases[i].first << " is not named in:\n" << log;
  }
  for (const std::string& other : {std::string("notes"), folder_manifest, no_manifest, real})
    EXPECT_NE(log.find("'" + other + "'"), std::string::npos) << other << " is not named in:\n" << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), std::ptrdiff_t(cases.size() + 4)) << "one line each:\n" << log;
  EXPECT_FALSE(fs::exists(stale)) << "a job folder loses its temporaries even without a manifest";
  EXPECT_TRUE(fs::exists(elsewhere.path() / real / "job.json")) << "a link is not followed";
  jobs.submit(orbit_job(1));
  EXPECT_EQ(renders.tasks.back().owner, 42u) << "after the good job's number; the bad ones' do not count";
}

TEST(JobState, NamesAreTheContractsWords) {
  EXPECT_STREQ(job_state_name(JobState::queued), "queued");
  EXPECT_STREQ(job_state_name(JobState::running), "running");
  EXPECT_STREQ(job_state_name(JobState::done), "done");
  EXPECT_STREQ(job_state_name(JobState::failed), "failed");
  EXPECT_STREQ(job_state_name(JobState::cancelled), "cancelled");
  EXPECT_STREQ(job_state_name(JobState::interrupted), "interrupted");
  EXPECT_FALSE(is_final(JobState::queued));
  EXPECT_FALSE(is_final(JobState::running));
  EXPECT_TRUE(is_final(JobState::cancelled));
}

}  // namespace
}  // namespace de
