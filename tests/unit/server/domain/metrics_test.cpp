// The metrics page: counters by kind and status, the render-time histogram with its buckets, and
// values read from their owners at each scrape, all in Prometheus' text format.
#include "server/domain/metrics.h"

#include <gtest/gtest.h>

#include <sstream>

namespace de {
namespace {

bool has_line(const std::string& text, const std::string& line) {
  return ("\n" + text).find("\n" + line + "\n") != std::string::npos;
}

TEST(Metrics, CountsFramesAbandonedFramesRaysAndCoalescedCamerasAsCounters) {
  Metrics m;
  RayCounts rays;
  rays.primary = 100;
  rays.shadow = 40;
  m.frame_rendered(FrameKind::rest, 3.0, rays);
  m.frame_rendered(FrameKind::interactive, 30.0, rays);
  m.camera_coalesced(2);
  m.frame_abandoned(FrameKind::rest);
  EXPECT_EQ(m.frames(FrameKind::rest), 1u);
  EXPECT_EQ(m.frames_abandoned(FrameKind::rest), 1u);
  EXPECT_EQ(m.frames_abandoned(FrameKind::interactive), 0u);
  EXPECT_EQ(m.frames(FrameKind::batch), 0u);
  EXPECT_EQ(m.cameras_coalesced(), 2u);
  const std::string text = m.prometheus_text();
  EXPECT_TRUE(has_line(text, "# TYPE de_frames_total counter")) << text;
  EXPECT_TRUE(has_line(text, R"(de_frames_total{kind="rest"} 1)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_frames_total{kind="batch"} 0)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_frames_abandoned_total{kind="rest"} 1)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_frames_abandoned_total{kind="batch"} 0)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_rays_total{kind="primary"} 200)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_rays_total{kind="ao"} 0)")) << text;
  EXPECT_TRUE(has_line(text, "# TYPE de_camera_messages_coalesced_total counter")) << text;
  EXPECT_TRUE(has_line(text, "de_camera_messages_coalesced_total 2")) << text;
}

TEST(Metrics, RenderTimeHistogramKeepsItsBuckets) {
  Metrics m;
  m.frame_rendered(FrameKind::batch, 5.0, {});  // on a bound: counted in le="5"
  m.frame_rendered(FrameKind::batch, 7000.0, {});
  const std::string text = m.prometheus_text();
  EXPECT_TRUE(has_line(text, "# TYPE de_render_milliseconds histogram")) << text;
  EXPECT_TRUE(has_line(text, R"(de_render_milliseconds_bucket{le="2"} 0)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_render_milliseconds_bucket{le="5"} 1)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_render_milliseconds_bucket{le="5000"} 1)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_render_milliseconds_bucket{le="+Inf"} 2)")) << text;
  EXPECT_TRUE(has_line(text, "de_render_milliseconds_count 2")) << text;
  EXPECT_TRUE(has_line(text, "de_render_milliseconds_sum 7005")) << text;
  for (double bound : Metrics::kRenderMsBuckets) {
    std::ostringstream le;
    le << bound;
    EXPECT_NE(text.find("de_render_milliseconds_bucket{le=\"" + le.str() + "\"}"), std::string::npos) << bound;
  }
}

TEST(Metrics, RequestsByStatus) {
  Metrics m;
  m.request(200);
  m.request(200);
  m.request(404);
  const std::string text = m.prometheus_text();
  EXPECT_TRUE(has_line(text, "# TYPE de_http_requests_total counter")) << text;
  EXPECT_TRUE(has_line(text, R"(de_http_requests_total{status="200"} 2)")) << text;
  EXPECT_TRUE(has_line(text, R"(de_http_requests_total{status="404"} 1)")) << text;
}

TEST(Metrics, ReadingsAreTakenAtEachScrape) {
  Metrics m;
  double sessions = 3, builds = 7;
  m.add_reading({Metrics::ReadingType::gauge, "de_sessions", "Open interactive sessions.", [&] { return sessions; }});
  m.add_reading({Metrics::ReadingType::counter, "de_scene_builds", "Scenes built since start.", [&] { return builds; }});
  std::string text = m.prometheus_text();
  EXPECT_TRUE(has_line(text, "# HELP de_sessions Open interactive sessions.")) << text;
  EXPECT_TRUE(has_line(text, "# TYPE de_sessions gauge")) << text;
  EXPECT_TRUE(has_line(text, "de_sessions 3")) << text;
  EXPECT_TRUE(has_line(text, "# TYPE de_scene_builds counter")) << text;
  EXPECT_TRUE(has_line(text, "de_scene_builds 7")) << text;
  sessions = 1;
  builds = 8;
  text = m.prometheus_text();
  EXPECT_TRUE(has_line(text, "de_sessions 1")) << text;
  EXPECT_TRUE(has_line(text, "de_scene_builds 8")) << text;
}

}  // namespace
}  // namespace de
