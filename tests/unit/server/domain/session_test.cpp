// The session's state machine (protocol/session.md, frame pacing) with a fake render service,
// sink and clock: one frame in flight, cameras that arrive meanwhile coalesce to the newest; a
// still camera accumulates up to the limit, then the session is silent until something changes;
// a failed render waits for a new message; close stops everything.
#include "server/domain/session.h"

#include <gtest/gtest.h>

#include "server/domain/session_manager.h"
#include "tests/unit/server/domain/test_doubles.h"

namespace de {
namespace {

struct SessionFixture {
  FakeRenderService renders;
  Metrics metrics;
  FakeClock clock;
  std::shared_ptr<FakeFrameSink> sink = std::make_shared<FakeFrameSink>();
  std::shared_ptr<Session> session;

  explicit SessionFixture(SessionSettings settings = small_settings()) {
    SceneRequest scene;
    scene.dataset = "helix";
    session = std::make_shared<Session>("s1", 1, renders, metrics, clock, scene, CameraChoice{}, settings);
  }
  static SessionSettings small_settings() {
    SessionSettings s;
    s.render.width = 64;
    s.render.height = 48;
    s.max_accumulation = 4;
    return s;
  }
  void camera(std::uint64_t seq) {
    ClientMessage m;
    m.kind = ClientMessage::Kind::camera;
    m.seq = seq;
    session->handle(m);
  }
  // Renders what is queued and lets each frame be written, until the session stops asking.
  void settle() {
    for (;;) {
      renders.run_all();
      if (sink->unwritten.empty()) return;
      sink->write_one();
    }
  }
};

TEST(Session, RendersNothingWithoutASink) {
  SessionFixture f;
  f.camera(1);
  EXPECT_TRUE(f.renders.tasks.empty());
  f.session->attach(f.sink);
  ASSERT_EQ(f.renders.tasks.size(), 1u);
  EXPECT_EQ(f.renders.tasks.front().priority, Priority::interactive);
  EXPECT_EQ(f.renders.tasks.front().owner, 1u);
}

TEST(Session, FirstFrameIsMovingThenStillFramesRefine) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.renders.run_all();
  ASSERT_EQ(f.sink->frames.size(), 1u);
  const FrameHeader& first = f.sink->frames[0];
  EXPECT_EQ(first.frame, 1u);
  EXPECT_EQ(first.accumulated, 1);
  EXPECT_EQ(first.quality, 60);  // moving_quality
  EXPECT_TRUE(first.still);
  EXPECT_TRUE(f.renders.orders[0].reset);
  // One frame in flight: nothing more until it is written.
  EXPECT_TRUE(f.renders.tasks.empty());
  f.sink->write_one();
  ASSERT_EQ(f.renders.tasks.size(), 1u);
  EXPECT_EQ(f.renders.tasks.front().priority, Priority::refine);
  f.renders.run_all();
  ASSERT_EQ(f.sink->frames.size(), 2u);
  EXPECT_EQ(f.sink->frames[1].accumulated, 2);
  EXPECT_EQ(f.sink->frames[1].quality, 85);  // a still frame's quality
  EXPECT_FALSE(f.renders.orders[1].reset);
}

TEST(Session, StillCameraAccumulatesUpToTheLimitThenGoesSilent) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.settle();
  ASSERT_EQ(f.sink->frames.size(), 4u);  // max_accumulation
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(f.sink->frames[std::size_t(i)].accumulated, i + 1);
    EXPECT_EQ(f.sink->frames[std::size_t(i)].final, i == 3) << i;  // only the last says it is
  }
  EXPECT_TRUE(f.renders.tasks.empty());
  EXPECT_EQ(f.session->describe().accumulated, 4);
  EXPECT_EQ(f.session->describe().frames_sent, 4u);
}

TEST(Session, NewCameraAfterSilenceStartsANewImage) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.settle();
  f.camera(7);
  ASSERT_EQ(f.renders.tasks.size(), 1u);
  EXPECT_EQ(f.renders.tasks.front().priority, Priority::interactive);
  f.renders.run_all();
  const FrameHeader& h = f.sink->frames.back();
  EXPECT_EQ(h.seq, 7u);
  EXPECT_EQ(h.accumulated, 1);
  EXPECT_EQ(h.quality, 60);
  EXPECT_TRUE(f.renders.orders.back().reset);
  f.sink->write_one();
  f.settle();
  EXPECT_EQ(f.sink->frames.size(), 8u);  // four of each image
}

TEST(Session, CamerasArrivingWhileAFrameIsInFlightCoalesceToTheNewest) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.renders.run_all();  // frame 1 in flight
  f.camera(1);
  f.camera(2);
  f.camera(3);
  EXPECT_TRUE(f.renders.tasks.empty());
  EXPECT_EQ(f.metrics.cameras_coalesced(), 2u);  // 1 and 2 were replaced before being rendered
  f.sink->write_one();
  f.renders.run_all();
  ASSERT_EQ(f.sink->frames.size(), 2u);
  EXPECT_EQ(f.sink->frames[1].seq, 3u);
  EXPECT_EQ(f.sink->frames[1].accumulated, 1);
  EXPECT_EQ(f.session->describe().cameras_received, 3u);
}

TEST(Session, AnOlderCameraIsDropped) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.camera(5);
  f.settle();
  const std::size_t frames = f.sink->frames.size();
  f.camera(4);
  EXPECT_TRUE(f.renders.tasks.empty());
  EXPECT_EQ(f.sink->frames.size(), frames);
  EXPECT_EQ(f.session->describe().seq, 5u);
  EXPECT_EQ(f.metrics.cameras_coalesced(), 2u);  // 5 replaced the first image's camera, 4 was stale
}

TEST(Session, ACameraDuringTheRenderMakesTheFrameNotStill) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.renders.during_next_render = [&] { f.camera(9); };
  f.renders.run_next();
  ASSERT_EQ(f.sink->frames.size(), 1u);
  EXPECT_FALSE(f.sink->frames[0].still);
  f.sink->write_one();
  f.renders.run_all();
  EXPECT_EQ(f.sink->frames.back().seq, 9u);
}

TEST(Session, SmallMovingFramesThenAFullSizeImageAfresh) {
  SessionSettings s = SessionFixture::small_settings();
  s.moving_scale = 0.5;
  SessionFixture f(s);
  f.session->attach(f.sink);
  f.renders.run_all();
  EXPECT_EQ(f.sink->frames[0].width, 32);
  EXPECT_EQ(f.sink->frames[0].height, 24);
  EXPECT_EQ(f.renders.orders[0].view_width, 64);  // "fit" fits the full view
  f.sink->write_one();
  f.renders.run_all();
  EXPECT_EQ(f.sink->frames[1].width, 64);
  EXPECT_EQ(f.sink->frames[1].accumulated, 1);
  EXPECT_TRUE(f.renders.orders[1].reset);
  f.settle();
  EXPECT_EQ(f.sink->frames.size(), 5u);  // the small one, then four full-size ones
}

// With a budget, moving frames shrink to the scale that fits it (in sixteenths) and lower their
// JPEG quality with it; still frames stay full size; without a budget moving frames keep
// moving_scale.
TEST(Session, MovingFramesShrinkToFitTheBudget) {
  SessionSettings s;  // 1024 x 768, budget 33 ms, moving quality 60
  for (const double budget : {33.0, 0.0}) {
    s.moving_budget_ms = budget;
    SessionFixture f(s);
    f.renders.ms_per_megapixel = 132 / (1024 * 768 * 1e-6);  // a full frame takes 132 ms
    f.session->attach(f.sink);
    f.renders.run_all();  // nothing measured yet: the largest scale
    ASSERT_EQ(f.sink->frames.size(), 1u);
    EXPECT_EQ(f.sink->frames[0].width, 1024);
    f.sink->write_one();
    f.camera(1);
    f.renders.run_all();
    ASSERT_EQ(f.sink->frames.size(), 2u);
    const FrameHeader& moving = f.sink->frames[1];
    if (budget > 0) {
      EXPECT_EQ(moving.width, 512);  // √(33/132) = 1/2
      EXPECT_EQ(moving.height, 384);
      EXPECT_EQ(moving.quality, 60 - 11);  // (1 − 1/2)/(1 − 1/8) of the 20 it may drop
    } else {
      EXPECT_EQ(moving.width, 1024);
      EXPECT_EQ(moving.quality, 60);
    }
    f.sink->write_one();
    f.renders.run_all();
    ASSERT_EQ(f.sink->frames.size(), 3u);
    EXPECT_EQ(f.sink->frames[2].width, 1024);  // still: full size, still quality
    EXPECT_EQ(f.sink->frames[2].quality, 85);
  }
}

// A moving frame that waited in the queue (for other sessions' frames) leaves less of the
// budget to the next one.
TEST(Session, WaitingInTheQueueShrinksTheNextMovingFrame) {
  SessionFixture f(SessionSettings{});  // 1024 x 768, budget 33 ms
  f.renders.ms_per_megapixel = 132 / (1024 * 768 * 1e-6);
  f.session->attach(f.sink);
  f.renders.run_all();  // full size, waited 0
  f.sink->write_one();
  f.camera(1);
  f.clock.advance(std::chrono::milliseconds(25));  // the task waits 25 ms
  f.renders.run_all();
  EXPECT_EQ(f.sink->frames[1].width, 512);  // chosen before its wait was known
  f.sink->write_one();
  f.camera(2);
  f.renders.run_all();
  EXPECT_EQ(f.sink->frames[2].width, 384);  // wait ≈ 12.5 ms: √(20.5/132) ≈ 6/16
}

// A camera that arrives while a moving frame is less than half done (by the time that frame is
// expected to take) stops it: no frame answers the stale camera, the newer one is rendered at
// once, and the metrics count it. Later than half way, the frame finishes.
TEST(Session, ANewerCameraPreemptsAMovingFrameNotYetHalfDone) {
  for (const int arrives_after_ms : {10, 30}) {
    SessionFixture f;
    f.renders.ms_per_megapixel = 40 / (64 * 48 * 1e-6);  // a frame takes 40 ms
    f.session->attach(f.sink);
    f.renders.run_all();
    f.sink->write_one();
    f.camera(2);
    f.renders.during_next_render = [&] {
      f.clock.advance(std::chrono::milliseconds(arrives_after_ms));
      f.camera(3);
    };
    f.renders.run_all();
    const bool preempted = arrives_after_ms < 20;
    EXPECT_EQ(f.metrics.moving_frames_preempted(), preempted ? 1u : 0u);
    EXPECT_EQ(f.metrics.cameras_coalesced(), preempted ? 1u : 0u);  // camera 2 is never answered
    if (preempted) {
      ASSERT_EQ(f.sink->frames.size(), 2u);
      EXPECT_EQ(f.sink->frames[1].seq, 3u);
      EXPECT_TRUE(f.renders.orders.back().reset);
    } else {
      ASSERT_EQ(f.sink->frames.size(), 2u);
      EXPECT_EQ(f.sink->frames[1].seq, 2u);
      EXPECT_FALSE(f.sink->frames[1].still);
      f.sink->write_one();
      f.renders.run_all();
      EXPECT_EQ(f.sink->frames.back().seq, 3u);
    }
    EXPECT_TRUE(f.sink->texts.empty());  // a preempted frame is no error
  }
}

// Frames carry a depth section (a quarter of their size) only when the settings ask for it.
TEST(Session, DepthSectionsWhenAskedFor) {
  for (const bool depth : {false, true}) {
    SessionSettings s = SessionFixture::small_settings();  // 64 x 48
    s.depth = depth;
    SessionFixture f(s);
    f.session->attach(f.sink);
    f.renders.run_all();
    ASSERT_EQ(f.sink->depths.size(), 1u);
    if (!depth) {
      EXPECT_EQ(f.sink->depths[0], nullptr);
      continue;
    }
    ASSERT_NE(f.sink->depths[0], nullptr);
    EXPECT_EQ(f.sink->depths[0]->width, 16);
    EXPECT_EQ(f.sink->depths[0]->height, 12);
    for (const std::uint16_t v : f.sink->depths[0]->values) EXPECT_EQ(v, kDepthNone);  // the fake hits nothing
  }
}

// Cameras faster than frames: after one preempted frame the next runs to its end.
TEST(Session, AFrameAfterAPreemptedOneRunsToItsEnd) {
  SessionFixture f;
  f.renders.ms_per_megapixel = 40 / (64 * 48 * 1e-6);
  f.session->attach(f.sink);
  f.renders.run_all();
  f.sink->write_one();
  f.camera(2);
  auto early_camera = [&](std::uint64_t seq) {
    return [&f, seq] {
      f.clock.advance(std::chrono::milliseconds(5));
      f.camera(seq);
    };
  };
  // Runs queued tasks (stale ones do nothing) until one has rendered.
  auto render_one = [&] {
    while (f.renders.during_next_render) ASSERT_TRUE(f.renders.run_next());
  };
  f.renders.during_next_render = early_camera(3);
  render_one();  // camera 2: preempted
  EXPECT_EQ(f.metrics.moving_frames_preempted(), 1u);
  f.renders.during_next_render = early_camera(4);
  render_one();  // camera 3 runs to its end
  EXPECT_EQ(f.metrics.moving_frames_preempted(), 1u);
  ASSERT_EQ(f.sink->frames.size(), 2u);
  EXPECT_EQ(f.sink->frames[1].seq, 3u);
  f.sink->write_one();
  f.renders.during_next_render = early_camera(5);
  f.renders.run_all();  // camera 4's frame may be preempted again
  EXPECT_EQ(f.metrics.moving_frames_preempted(), 2u);
  EXPECT_EQ(f.sink->frames.back().seq, 5u);
}

// A camera that arrives during a refinement stops it at once, whatever its progress (it shows
// a camera that is no longer the newest, and other sessions' frames run between its parts, so
// it may take long): the next frame answers the camera, in a framebuffer started afresh.
TEST(Session, ACameraStopsARefinement) {
  SessionFixture f;
  f.renders.ms_per_megapixel = 40 / (64 * 48 * 1e-6);
  f.session->attach(f.sink);
  f.renders.run_all();
  f.sink->write_one();
  f.renders.during_next_render = [&] {  // during the first refinement
    f.clock.advance(std::chrono::milliseconds(35));
    f.camera(5);
  };
  f.renders.run_all();
  EXPECT_EQ(f.metrics.moving_frames_preempted(), 0u);  // not a moving frame
  ASSERT_EQ(f.sink->frames.size(), 2u);
  EXPECT_EQ(f.sink->frames[1].seq, 5u);
  EXPECT_EQ(f.sink->frames[1].accumulated, 1);
  EXPECT_TRUE(f.renders.orders.back().reset);
  EXPECT_TRUE(f.sink->texts.empty());
}

TEST(Session, AFailedRenderWaitsForANewMessage) {
  SessionFixture f;
  f.renders.failure = [] { throw NotFound("elements", "no element with id 9 in data set 'helix'"); };
  f.session->attach(f.sink);
  f.renders.run_all();
  EXPECT_TRUE(f.sink->frames.empty());
  ASSERT_EQ(f.sink->texts.size(), 1u);
  EXPECT_EQ(f.sink->texts[0], error_message("elements", "elements: no element with id 9 in data set 'helix'"));
  EXPECT_TRUE(f.renders.tasks.empty());  // no retry on its own
  f.renders.failure = nullptr;
  f.camera(1);
  f.renders.run_all();
  ASSERT_EQ(f.sink->frames.size(), 1u);
  EXPECT_EQ(f.sink->frames[0].seq, 1u);
}

TEST(Session, OtherFailuresNameNoField) {
  SessionFixture f;
  f.renders.failure = [] { throw std::runtime_error("out of memory"); };
  f.session->attach(f.sink);
  f.renders.run_all();
  ASSERT_EQ(f.sink->texts.size(), 1u);
  EXPECT_EQ(f.sink->texts[0], error_message("", "out of memory"));
}

TEST(Session, CloseStopsEverything) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.session->close("closed by DELETE");
  EXPECT_EQ(f.sink->closed, "closed by DELETE");
  EXPECT_TRUE(f.session->closed());
  EXPECT_FALSE(f.session->has_sink());
  f.renders.run_all();  // the task queued before the close
  EXPECT_TRUE(f.sink->frames.empty());
  f.camera(1);
  EXPECT_TRUE(f.renders.tasks.empty());
}

// A still frame can take minutes (1920×1080 with 200 AO samples on 20,000 elements): closing
// the session, or losing its client, stops it within a tile instead of rendering on for no one.
TEST(Session, CloseAndDetachStopTheFrameBeingRendered) {
  for (const bool by_detach : {false, true}) {
    SessionFixture f;
    f.session->attach(f.sink);
    f.renders.run_all();
    f.sink->write_one();  // the first frame is out; a refinement is queued
    f.renders.during_next_render = [&] {
      if (by_detach) f.session->detach(f.sink.get());
      else f.session->close("closed by DELETE");
    };
    f.renders.run_all();
    ASSERT_FALSE(f.renders.orders.empty());
    ASSERT_NE(f.renders.orders.back().cancel, nullptr);
    EXPECT_TRUE(f.renders.orders.back().cancel->load()) << (by_detach ? "detach" : "close");
    EXPECT_EQ(f.sink->frames.size(), 1u) << "nothing more is sent";
    EXPECT_TRUE(f.renders.tasks.empty());
  }
}

TEST(Session, ACloseMessageClosesTheSession) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.renders.run_all();
  ClientMessage m;
  m.kind = ClientMessage::Kind::close;
  f.session->handle(m);
  EXPECT_TRUE(f.session->closed());
  f.sink->write_one();
  EXPECT_TRUE(f.renders.tasks.empty());
}

TEST(Session, ANewSinkTakesOverAndTheOldOnesFramesNoLongerCount) {
  SessionFixture f;
  f.session->attach(f.sink);
  f.renders.run_all();  // a frame in flight on the first sink
  auto second = std::make_shared<FakeFrameSink>();
  f.session->attach(second);
  EXPECT_EQ(f.sink->closed, "another client took over this session");
  f.renders.run_all();
  ASSERT_EQ(second->frames.size(), 1u);
  EXPECT_EQ(second->frames[0].frame, 2u);
  f.sink->write_one();  // the old sink's late "written" changes nothing
  EXPECT_TRUE(f.renders.tasks.empty());
  second->write_one();
  EXPECT_EQ(f.renders.tasks.size(), 1u);
}

TEST(Session, RefusesUnknownDataSetsAndOversizedImages) {
  FakeRenderService renders;
  Metrics metrics;
  FakeClock clock;
  SceneRequest nope;
  nope.dataset = "nope";
  EXPECT_THROW(Session("s", 1, renders, metrics, clock, nope, {}, {}), NotFound);
  SessionSettings huge;
  huge.render.width = 4096;
  huge.render.height = 4096;
  EXPECT_THROW(Session("s", 1, renders, metrics, clock, std::nullopt, {}, huge), TooLarge);
  SessionFixture f;
  ClientMessage m;
  m.kind = ClientMessage::Kind::scene;
  m.scene = nope;
  EXPECT_THROW(f.session->handle(m), NotFound);
  EXPECT_EQ(f.session->describe().dataset, "helix");  // nothing changed
}

TEST(Session, SchedulerStoppedMeansNoFrame) {
  SessionFixture f;
  f.renders.stopped = true;
  f.session->attach(f.sink);
  EXPECT_TRUE(f.renders.tasks.empty());
  f.renders.stopped = false;
  f.camera(1);  // it tries again on the next message
  EXPECT_EQ(f.renders.tasks.size(), 1u);
}

TEST(SessionManager, ClosesSessionsLeftWithoutAClientForTheIdleLimit) {
  FakeRenderService renders;
  Metrics metrics;
  FakeClock clock;
  ServerLimits limits;
  limits.idle_session_seconds = 60;
  limits.max_sessions = 2;
  SessionManager m(renders, metrics, clock, limits);
  const auto idle = m.create(std::nullopt, {}, {});
  const auto watched = m.create(std::nullopt, {}, {});
  EXPECT_THROW(m.create(std::nullopt, {}, {}), Busy);
  watched->attach(std::make_shared<FakeFrameSink>());
  clock.advance(std::chrono::seconds(59));
  EXPECT_EQ(m.expire_idle(), 0u);
  clock.advance(std::chrono::seconds(2));
  EXPECT_EQ(m.expire_idle(), 1u);
  EXPECT_TRUE(idle->closed());
  EXPECT_FALSE(watched->closed());
  EXPECT_EQ(m.count(), 1u);
  EXPECT_EQ(m.find(watched->id()), watched);
  EXPECT_EQ(m.find(idle->id()), nullptr);
}

}  // namespace
}  // namespace de
