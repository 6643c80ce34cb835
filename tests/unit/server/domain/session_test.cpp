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
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.sink->frames[std::size_t(i)].accumulated, i + 1);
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
