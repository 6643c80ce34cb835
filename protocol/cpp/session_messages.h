// The interactive session's messages (protocol/session.md): what a client sends over the
// WebSocket (or POSTs on the MJPEG fallback), and the binary frame the server sends back.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/render/element_colors.h"
#include "protocol/cpp/frame_depth.h"
#include "protocol/cpp/render_request.h"

namespace de {

// Interactive image settings: the shading of RenderSettings plus how frames are sent.
struct SessionSettings {
  RenderSettings render;      // width 1024 x height 768 unless set
  int quality = 85;           // JPEG quality of a still (sharpened) frame
  int moving_quality = 60;    // JPEG quality while the camera moves
  int max_accumulation = 16;  // frames accumulated once the camera is still, then none are sent
  double moving_scale = 1.0;  // moving frames are rendered at this fraction of width and height, at most
  // A moving frame's time budget (render and encoding): the session lowers the moving frame's
  // scale (down to a quarter) and JPEG quality to fit it (moving_quality.h). 0: always moving_scale.
  double moving_budget_ms = kDefaultMovingBudgetMs;
  bool depth = false;  // frames carry a depth section (frame_depth.h), for reprojection
  static constexpr double kDefaultMovingBudgetMs = 33, kMaxMovingBudgetMs = 10000;
};

// A camera message's seq: 0 to 2⁵³ − 1, the integers a browser's numbers hold exactly.
inline constexpr std::int64_t kMaxCameraSeq = (std::int64_t(1) << 53) - 1;

struct ClientMessage {
  enum class Kind { camera, scene, settings, close } kind = Kind::close;
  std::uint64_t seq = 0;                    // camera
  CameraChoice camera;                      // camera
  std::optional<SceneRequest> scene;        // scene
  std::optional<SessionSettings> settings;  // settings: the full new settings
};

// Parses one client message; `current` supplies the values a settings message leaves out.
ClientMessage parse_client_message(const std::string& text, const SessionSettings& current);
// The session fields of POST /sessions (scene, camera, settings: all optional).
void parse_session_fields(JsonFields& f, std::optional<SceneRequest>& scene, CameraChoice& camera, SessionSettings& settings);

// What precedes each JPEG in a frame.
struct FrameHeader {
  std::uint64_t seq = 0;    // the camera message this frame answers
  std::uint64_t frame = 0;  // frames sent by this session so far (1, 2, ...)
  double render_ms = 0, encode_ms = 0;
  int quality = 0, width = 0, height = 0;
  int accumulated = 1;  // frames averaged into this image
  bool still = false;   // no newer camera arrived while it was rendered
  bool final = false;   // still and as sharp as the session accumulates: the last frame until something changes
  Camera camera;        // the camera used (the fitted one for "fit")
  ColorBy color_by = ColorBy::id;
  std::optional<ColorRange> color_range;  // what the colour map spans (not for colour by id)
};
nlohmann::json header_json(const FrameHeader& h);

// The binary WebSocket frame: 4-byte little-endian header length, header JSON (with
// "jpeg_bytes", and "depth" when there is one), the JPEG, then the depth section's values as
// 16-bit little-endian.
std::string pack_frame(const FrameHeader& h, const std::vector<unsigned char>& jpeg, const FrameDepth* depth = nullptr);

// The text messages the server sends: {"type": "hello", "session"} once connected, and
// {"type": "error", "field", "message"} for a message (or a render) that could not be used.
std::string hello_message(const std::string& session_id);
std::string error_message(const std::string& field, const std::string& message);

}  // namespace de
