// Batch jobs' states with a fake render service: queued → running → done (frames, then the
// archive), cancelled while queued, failed, interrupted by the server's stop; and the limits.
#include "server/domain/job_manager.h"

#include <gtest/gtest.h>

#include <numbers>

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
  FakeClock clock;
  ServerLimits limits = make_limits();
  JobManager jobs{renders, clock, limits, dir.path()};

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
  f.renders.failure = [] { throw std::runtime_error("disk on fire"); };
  f.renders.run_all();
  const JobDescription d = *f.jobs.describe(id);
  EXPECT_EQ(d.state, "failed");
  EXPECT_EQ(d.error, "disk on fire");
  EXPECT_TRUE(f.renders.tasks.empty());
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
  f.clock.advance(std::chrono::seconds(1));
  const std::string second = f.jobs.submit(orbit_job(1));
  f.renders.run_all();
  f.clock.advance(std::chrono::seconds(1));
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
