#include "protocol/cpp/session_messages.h"

namespace de {

namespace {

void parse_session_settings(JsonFields& f, SessionSettings& s) {
  parse_render_settings(f, s.render);
  s.quality = int(f.integer("quality", 1, 100, s.quality));
  s.moving_quality = int(f.integer("moving_quality", 1, 100, s.moving_quality));
  s.max_accumulation = int(f.integer("max_accumulation", 1, kMaxAccumulation, s.max_accumulation));
  s.moving_scale = f.number("moving_scale", 0.05, 1.0, s.moving_scale);
  s.moving_budget_ms = f.number("moving_budget_ms", 0, SessionSettings::kMaxMovingBudgetMs, s.moving_budget_ms);
  s.depth = f.boolean("depth", s.depth);
}

}  // namespace

void parse_session_fields(JsonFields& f, std::optional<SceneRequest>& scene, CameraChoice& camera, SessionSettings& settings) {
  if (f.has("dataset")) scene = parse_scene_fields(f);
  else if (f.has("elements")) throw RequestError("elements", "needs a 'dataset'");
  if (f.has("camera")) camera = parse_camera_choice(f.raw("camera"), "camera");
  parse_session_settings(f, settings);
}

ClientMessage parse_client_message(const std::string& text, const SessionSettings& current) {
  const nlohmann::json body = parse_json_body(text);
  JsonFields f(body, "");
  const std::string type = f.choice("type", {"camera", "scene", "settings", "close"});
  ClientMessage m;
  if (type == "camera") {
    m.kind = ClientMessage::Kind::camera;
    m.seq = std::uint64_t(f.integer("seq", 0, kMaxCameraSeq));
    m.camera = parse_camera_choice(f.raw("camera"), "camera");
  } else if (type == "scene") {
    m.kind = ClientMessage::Kind::scene;
    m.scene = parse_scene_fields(f);
  } else if (type == "settings") {
    m.kind = ClientMessage::Kind::settings;
    SessionSettings s = current;
    parse_session_settings(f, s);
    m.settings = s;
  } else {
    m.kind = ClientMessage::Kind::close;
  }
  f.finish();
  return m;
}

nlohmann::json header_json(const FrameHeader& h) {
  nlohmann::json j{{"type", "frame"},
                   {"seq", h.seq},
                   {"frame", h.frame},
                   {"render_ms", h.render_ms},
                   {"encode_ms", h.encode_ms},
                   {"quality", h.quality},
                   {"width", h.width},
                   {"height", h.height},
                   {"accumulated", h.accumulated},
                   {"still", h.still},
                   {"final", h.final},
                   {"camera", camera_json(h.camera)}};
  if (h.color_range) j["color"] = color_json(h.color_by, *h.color_range);
  return j;
}

std::string pack_frame(const FrameHeader& h, const std::vector<unsigned char>& jpeg, const FrameDepth* depth) {
  nlohmann::json j = header_json(h);
  j["jpeg_bytes"] = jpeg.size();
  if (depth)
    j["depth"] = {{"width", depth->width}, {"height", depth->height}, {"block", kDepthBlock},
                  {"near", depth->near},   {"far", depth->far},       {"bytes", 2 * depth->values.size()}};
  const std::string header = json_text(j);
  const auto n = std::uint32_t(header.size());
  std::string out;
  out.reserve(4 + header.size() + jpeg.size() + (depth ? 2 * depth->values.size() : 0));
  for (int i = 0; i < 4; ++i) out.push_back(char((n >> (8 * i)) & 0xFF));
  out += header;
  out.append(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  if (depth)
    for (const std::uint16_t v : depth->values) {
      out.push_back(char(v & 0xFF));
      out.push_back(char(v >> 8));
    }
  return out;
}

std::string hello_message(const std::string& session_id) {
  return json_text(nlohmann::json{{"type", "hello"}, {"session", session_id}});
}

std::string error_message(const std::string& field, const std::string& message) {
  return json_text(nlohmann::json{{"type", "error"}, {"field", field}, {"message", message}});
}

}  // namespace de
