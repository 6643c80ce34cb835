// The C++ side of the REST and session contracts (protocol/openapi.yaml, protocol/session.md):
// what a client asks the server to render, parsed from JSON with every field checked (the
// answers are built in responses.h). One parser per request kind; all share the scene and image
// fields below so a camera or a colour setting means the same thing everywhere.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/render/camera.h"
#include "core/render/element_colors.h"
#include "core/render/image_format.h"
#include "core/render/renderer.h"
#include "protocol/cpp/json_fields.h"

namespace de {

// Limits a request may not exceed, whatever the server's own (lower) caps.
inline constexpr std::int64_t kMaxSelectedElements = 1'000'000;
inline constexpr int kMaxAccumulation = 1024;
inline constexpr int kMaxJobFrames = 100'000;

// Which elements of a data set: all, or these ids (sorted, unique).
struct ElementSelection {
  bool all = true;
  std::vector<std::uint64_t> ids;
  bool operator==(const ElementSelection&) const = default;
};

// A camera, or "fit": the server fits one to the scene's bounds (protocol/camera.md).
struct CameraChoice {
  bool fit = true;
  Camera camera;
};

// How elements become tubelets (protocol/openapi.yaml: `joints` and `ends`; core/geometry/tubelet.h).
struct TubeletOptions {
  JointMode joints = kDefaultJoints;
  bool closed_ends = true;  // "ends": "closed" or "open"
  bool operator==(const TubeletOptions&) const = default;
};

// What every image request shares: the scene and how to shade it.
struct SceneRequest {
  std::string dataset;
  ElementSelection elements;  // what the scene holds: all of them when the context is shown faint
  TubeletOptions tubelets;
  // "context": "faint": the elements asked for (sorted ids) in full colour among the others,
  // drawn faint; null for "hidden" (the default: the scene holds the elements asked for only).
  std::shared_ptr<const std::vector<std::uint64_t>> in_focus;
};

// POST /render.
struct RenderRequest {
  SceneRequest scene;
  CameraChoice camera;
  RenderSettings settings;  // width, height and shading
  int accumulate = 1;       // frames averaged into the image
  ImageFormat format = ImageFormat::jpeg;
  int quality = 90;  // JPEG quality
};
RenderRequest parse_render_request(const nlohmann::json& body);

// POST /pick: which element is under pixel (x, y) of the image a render request would make.
struct PickRequest {
  SceneRequest scene;
  CameraChoice camera;
  int width = 1024, height = 768;
  double x = 0, y = 0;            // image position in pixels (protocol/camera.md); a pixel's centre is (i + ½, j + ½)
  std::optional<PlaneBand> clip;  // the render's clipping band, if any: a pick sees what the image shows
};
PickRequest parse_pick_request(const nlohmann::json& body);

// POST /jobs: a render request for each camera of a path.
struct JobRequest {
  RenderRequest frame;                // camera ignored: the path gives them
  std::vector<CameraChoice> cameras;  // a list ...
  int orbit_frames = 0;               // ... or an orbit of this many frames around `orbit_start`
  CameraChoice orbit_start;
};
JobRequest parse_job_request(const nlohmann::json& body);

// Readers of the shared parts, for the session messages too.
SceneRequest parse_scene_fields(JsonFields& f);
ElementSelection parse_element_selection(const nlohmann::json& v, const std::string& path);
CameraChoice parse_camera_choice(const nlohmann::json& v, const std::string& path);
Camera parse_camera(const nlohmann::json& v, const std::string& path);
// width, height, shadows, ao_samples, ao_distance, color_by, highlight (an element id, or null),
// clip (a plane or slab, or null), seed; missing fields keep `s`'s values.
void parse_render_settings(JsonFields& f, RenderSettings& s);

// {"point": [x, y, z], "normal": [x, y, z], "thickness": w (optional: a slab)}: the band the
// renderer keeps (spatial_region.h).
PlaneBand parse_clip(const nlohmann::json& v, const std::string& path);

nlohmann::json camera_json(const Camera& c);
// What an image's colour map spans, for a legend: {"by", "lo", "hi"}.
nlohmann::json color_json(ColorBy by, const ColorRange& range);

}  // namespace de
