// The request contracts (protocol/): every field checked and named, unknown fields rejected,
// defaults as documented; the session frame's byte layout; and no input that crashes the parser.
#include "protocol/cpp/render_request.h"
#include "protocol/cpp/session_messages.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

using json = nlohmann::json;

std::string field_of(const json& body) {
  try {
    parse_render_request(body);
  } catch (const RequestError& e) {
    return e.field();
  }
  return "<accepted>";
}

TEST(RenderRequest, DefaultsAreTheDocumentedOnes) {
  const RenderRequest r = parse_render_request({{"dataset", "d"}});
  EXPECT_EQ(r.scene.dataset, "d");
  EXPECT_TRUE(r.scene.elements.all);
  EXPECT_TRUE(r.camera.fit);
  EXPECT_EQ(r.settings.width, 1024);
  EXPECT_EQ(r.settings.height, 768);
  EXPECT_FALSE(r.settings.shadows);
  EXPECT_EQ(r.settings.ao_samples, 0);
  EXPECT_EQ(r.accumulate, 1);
  EXPECT_EQ(r.format, ImageFormat::jpeg);
  EXPECT_EQ(r.quality, 90);
}

TEST(RenderRequest, EveryBadFieldIsNamed) {
  EXPECT_EQ(field_of(json::object()), "dataset");
  EXPECT_EQ(field_of({{"dataset", ""}}), "dataset");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"width", 0}}), "width");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"width", 1.5}}), "width");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"height", kMaxImageSide + 1}}), "height");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"width", 18446744073709551615ull}}), "width");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"ao_distance", -1}}), "ao_distance");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"elements", json::array({1, "2"})}}), "elements[1]");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"camera", {{"position", {0, 0, 0}}, {"target", {1, 0, 0}}, {"zoom", 2}}}}),
            "camera.zoom");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"camera", {{"position", {0, 0, 0}}, {"target", {0, 0, 0}}}}}), "camera");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"camera", {{"position", {0, 0, 0}}, {"target", {1, 0, 0}}, {"up", {1, 0, 0}}}}}),
            "camera");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"extra", true}}), "extra");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"format", "bmp"}}), "format");
}

TEST(RenderRequest, SelectionsAreSortedAndUnique) {
  const RenderRequest r = parse_render_request({{"dataset", "d"}, {"elements", {5, 3, 5, 1}}});
  EXPECT_FALSE(r.scene.elements.all);
  EXPECT_EQ(r.scene.elements.ids, (std::vector<std::uint64_t>{1, 3, 5}));
}

TEST(RenderRequest, ClipIsAPlaneOrASlabOrNull) {
  const RenderRequest plane = parse_render_request({{"dataset", "d"}, {"clip", {{"point", {1, 2, 3}}, {"normal", {0, 3, 0}}}}});
  ASSERT_TRUE(plane.settings.clip.has_value());
  EXPECT_EQ(plane.settings.clip->normal, (Vec3d{0, 1, 0}));
  EXPECT_EQ(plane.settings.clip->lo, 0);
  EXPECT_EQ(plane.settings.clip->hi, std::numeric_limits<double>::infinity());
  const RenderRequest slab =
      parse_render_request({{"dataset", "d"}, {"clip", {{"point", {0, 0, 0}}, {"normal", {1, 0, 0}}, {"thickness", 4}}}});
  EXPECT_EQ(slab.settings.clip->lo, -2);
  EXPECT_EQ(slab.settings.clip->hi, 2);
  EXPECT_FALSE(parse_render_request({{"dataset", "d"}, {"clip", nullptr}}).settings.clip.has_value());
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", {{"point", {0, 0, 0}}, {"normal", {0, 0, 0}}}}}), "clip.normal");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", {{"point", {0, 0}}, {"normal", {0, 0, 1}}}}}), "clip.point");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", {{"normal", {0, 0, 1}}}}}), "clip.point");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", {{"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"thickness", 0}}}}),
            "clip.thickness");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", {{"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"side", 1}}}}), "clip.side");
  EXPECT_EQ(field_of({{"dataset", "d"}, {"clip", "front"}}), "clip");
  const PickRequest pick = parse_pick_request(
      {{"dataset", "d"}, {"x", 1}, {"y", 1}, {"clip", {{"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"thickness", 2}}}});
  ASSERT_TRUE(pick.clip.has_value());
  EXPECT_EQ(pick.clip->hi, 1);
  EXPECT_FALSE(parse_pick_request({{"dataset", "d"}, {"x", 1}, {"y", 1}, {"clip", nullptr}}).clip.has_value());
}

TEST(RenderRequest, AFaintContextHoldsEveryElementAndFocusesOnTheSelection) {
  const RenderRequest faint = parse_render_request({{"dataset", "d"}, {"elements", {9, 2, 9}}, {"context", "faint"}});
  EXPECT_TRUE(faint.scene.elements.all);
  ASSERT_TRUE(faint.scene.in_focus != nullptr);
  EXPECT_EQ(*faint.scene.in_focus, (std::vector<std::uint64_t>{2, 9}));
  const RenderRequest hidden = parse_render_request({{"dataset", "d"}, {"elements", {9, 2}}, {"context", "hidden"}});
  EXPECT_FALSE(hidden.scene.elements.all);
  EXPECT_EQ(hidden.scene.in_focus, nullptr);
  EXPECT_EQ(parse_render_request({{"dataset", "d"}, {"context", "faint"}}).scene.in_focus, nullptr) << "all: nothing faint";
  EXPECT_EQ(field_of({{"dataset", "d"}, {"context", "dim"}}), "context");
}

TEST(JobRequest, NeedsExactlyOnePath) {
  EXPECT_THROW(parse_job_request({{"dataset", "d"}}), RequestError);
  EXPECT_THROW(parse_job_request({{"dataset", "d"}, {"orbit", {{"frames", 2}}}, {"cameras", {"fit"}}}), RequestError);
  const JobRequest j = parse_job_request({{"dataset", "d"}, {"orbit", {{"frames", 12}}}, {"format", "png"}});
  EXPECT_EQ(j.orbit_frames, 12);
  EXPECT_EQ(j.frame.format, ImageFormat::png);
  EXPECT_EQ(parse_job_request({{"dataset", "d"}, {"cameras", {"fit", "fit"}}}).cameras.size(), 2u);
}

TEST(ClientMessage, SettingsKeepWhatTheyDoNotName) {
  SessionSettings current;
  current.render.width = 300;
  current.quality = 70;
  const ClientMessage m = parse_client_message(R"({"type": "settings", "height": 200})", current);
  ASSERT_EQ(m.kind, ClientMessage::Kind::settings);
  EXPECT_EQ(m.settings->render.width, 300);
  EXPECT_EQ(m.settings->render.height, 200);
  EXPECT_EQ(m.settings->quality, 70);
  EXPECT_THROW(parse_client_message(R"({"type": "dance"})", current), RequestError);
  EXPECT_THROW(parse_client_message(R"({"type": "camera", "seq": -1, "camera": "fit"})", current), RequestError);
}

TEST(ClientMessage, HighlightIsAnElementIdOrNull) {
  SessionSettings current;
  const ClientMessage on = parse_client_message(R"({"type": "settings", "highlight": 1042})", current);
  EXPECT_EQ(on.settings->render.highlight, std::optional<std::uint64_t>(1042));
  const ClientMessage kept = parse_client_message(R"({"type": "settings", "height": 20})", on.settings.value());
  EXPECT_EQ(kept.settings->render.highlight, std::optional<std::uint64_t>(1042));
  const ClientMessage off = parse_client_message(R"({"type": "settings", "highlight": null})", on.settings.value());
  EXPECT_FALSE(off.settings->render.highlight.has_value());
  for (const char* bad : {R"({"type": "settings", "highlight": -1})", R"({"type": "settings", "highlight": "7"})",
                          R"({"type": "settings", "highlight": 1.5})", R"({"type": "settings", "highlight": [7]})"}) {
    try {
      parse_client_message(bad, current);
      ADD_FAILURE() << bad;
    } catch (const RequestError& e) {
      EXPECT_EQ(e.field(), "highlight") << bad;
    }
  }
}

TEST(FrameHeader, PackedAsLengthHeaderAndJpeg) {
  FrameHeader h;
  h.seq = 9;
  h.frame = 2;
  h.width = 4;
  const std::vector<unsigned char> jpeg = {0xFF, 0xD8, 0xFF, 0xD9};
  const std::string packed = pack_frame(h, jpeg);
  const std::uint32_t n = std::uint32_t(std::uint8_t(packed[0])) | std::uint32_t(std::uint8_t(packed[1])) << 8 |
                          std::uint32_t(std::uint8_t(packed[2])) << 16 | std::uint32_t(std::uint8_t(packed[3])) << 24;
  ASSERT_EQ(packed.size(), 4 + n + jpeg.size());
  const json header = json::parse(packed.substr(4, n));
  EXPECT_EQ(header["seq"], 9);
  EXPECT_EQ(header["frame"], 2);
  EXPECT_EQ(packed.substr(4 + n), std::string("\xFF\xD8\xFF\xD9", 4));
}

TEST(RequestParsing, RandomBytesAndMutatedRequestsNeverCrash) {
  std::mt19937_64 rng(test_seed());
  const std::string valid =
      R"({"dataset":"d","elements":[1,2],"camera":{"position":[1,2,3],"target":[0,0,0],"fovy":40},"width":64,"height":48,"shadows":true,"format":"png"})";
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string s = valid;
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = char(rng() % 256); break;
        case 1: s.erase(at, 1 + rng() % 8); break;
        default: s.insert(at, 1, "{}[],:\"0-e."[rng() % 11]); break;
      }
      if (s.empty()) s = "x";
    }
    try {
      parse_render_request(parse_json_body(s));
      ++accepted;
    } catch (const RequestError& e) {
      EXPECT_NE(std::string(e.what()), "");
    }
  }
  EXPECT_LT(accepted, 20000);
}

}  // namespace
TEST(RequestParsing, BodiesNestedTooDeepAreRefusedWhileParsing) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  try {
    parse_json_body(deep);
    FAIL() << "a body nested 100,000 deep was accepted";
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("nests deeper than 64 levels"), std::string::npos) << e.what();
  }
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_NO_THROW(parse_json_body(ok));
  EXPECT_THROW(parse_client_message(R"({"type": "camera", "seq": 1, "camera": )" + deep + "}", SessionSettings{}), RequestError);
}

TEST(RequestParsing, NumbersBeyondDoubleRangeNameTheirField) {
  // {"width": 1e400} used to escape as the library's out_of_range: a 500 with its text.
  try {
    parse_render_request(parse_json_body(R"({"dataset": "d", "width": 1e400})"));
    FAIL() << "accepted 1e400";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.field(), "width");
    EXPECT_NE(std::string(e.what()).find("beyond the range of a double"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_client_message(R"({"type": "settings", "ao_distance": -1e999})", SessionSettings{}), RequestError);
}

}  // namespace de
