#include "protocol/cpp/render_request.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

namespace {

// Three numbers within ±bound: positions (a camera's, a clipping plane's point) within
// kMaxCameraCoordinate, directions within 1e30 (they are normalised).
Vec3d parse_vec3(const nlohmann::json& v, const std::string& path, double bound) {
  if (!v.is_array() || v.size() != 3) throw RequestError(path, "expected an array of 3 numbers");
  double c[3];
  for (int i = 0; i < 3; ++i) c[i] = json_number(v[i], path + "[" + std::to_string(i) + "]", -bound, bound);
  return {c[0], c[1], c[2]};
}
constexpr double kMaxDirectionComponent = 1e30;

ImageFormat parse_format(JsonFields& f) {
  std::set<std::string> names;
  for (const ImageFormatInfo& i : image_formats())
    if (i.served) names.insert(i.name);
  return served_format_named(f.choice("format", names, "jpeg")).value_or(ImageFormat::jpeg);
}

// The fields of a render request other than the camera.
void parse_frame_fields(JsonFields& f, RenderRequest& r) {
  r.scene = parse_scene_fields(f);
  parse_render_settings(f, r.settings);
  r.accumulate = int(f.integer("accumulate", 1, kMaxAccumulation, 1));
  r.format = parse_format(f);
  r.quality = int(f.integer("quality", 1, 100, 90));
}

}  // namespace

Camera parse_camera(const nlohmann::json& v, const std::string& path) {
  JsonFields f(v, path);
  Camera c;
  c.position = parse_vec3(f.raw("position"), f.path_of("position"), kMaxCameraCoordinate);
  c.target = parse_vec3(f.raw("target"), f.path_of("target"), kMaxCameraCoordinate);
  if (f.has("up")) c.up = parse_vec3(f.raw("up"), f.path_of("up"), kMaxCameraCoordinate);
  c.fovy_degrees = f.number("fovy", kMinFovyDegrees, kMaxFovyDegrees, 45.0);
  f.finish();
  if (const std::string bad = check_camera(c); !bad.empty()) throw RequestError(path, bad);
  return c;
}

PlaneBand parse_clip(const nlohmann::json& v, const std::string& path) {
  JsonFields f(v, path);
  const Vec3d point = parse_vec3(f.raw("point"), f.path_of("point"), kMaxCameraCoordinate);
  const Vec3d normal = parse_vec3(f.raw("normal"), f.path_of("normal"), kMaxDirectionComponent);
  if (!(length(normal) > 1e-30) || !std::isfinite(length(normal)))
    throw RequestError(f.path_of("normal"), "must be a non-zero vector");
  const double thickness = f.number("thickness", 0, 1e30, std::numeric_limits<double>::infinity());
  if (!(thickness > 0)) throw RequestError(f.path_of("thickness"), "must be greater than 0");
  f.finish();
  return clip_band(point, normal, thickness);
}

CameraChoice parse_camera_choice(const nlohmann::json& v, const std::string& path) {
  if (v.is_string()) {
    if (v.get<std::string>() != "fit") throw RequestError(path, "expected \"fit\" or a camera object");
    return {};
  }
  return {false, parse_camera(v, path)};
}

ElementSelection parse_element_selection(const nlohmann::json& v, const std::string& path) {
  if (v.is_string()) {
    if (v.get<std::string>() != "all") throw RequestError(path, "expected \"all\" or an array of element ids");
    return {};
  }
  if (!v.is_array()) throw RequestError(path, "expected \"all\" or an array of element ids");
  if (v.empty()) throw RequestError(path, "selects no element");
  if (std::int64_t(v.size()) > kMaxSelectedElements)
    throw RequestError(path, "selects more than " + std::to_string(kMaxSelectedElements) + " elements");
  ElementSelection s{false, {}};
  s.ids.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    s.ids.push_back(std::uint64_t(json_integer(v[i], path + "[" + std::to_string(i) + "]", 0, INT64_MAX)));
  std::sort(s.ids.begin(), s.ids.end());
  s.ids.erase(std::unique(s.ids.begin(), s.ids.end()), s.ids.end());
  return s;
}

SceneRequest parse_scene_fields(JsonFields& f) {
  SceneRequest s;
  s.dataset = f.string("dataset");
  if (s.dataset.empty()) throw RequestError(f.path_of("dataset"), "is empty");
  if (f.has("elements")) s.elements = parse_element_selection(f.raw("elements"), f.path_of("elements"));
  const std::string joints = f.choice("joints", {"gap", "miter", "round"}, std::string(joint_mode_name(kDefaultJoints)));
  s.tubelets.joints = parse_joint_mode(joints).value_or(kDefaultJoints);
  s.tubelets.closed_ends = f.choice("ends", {"closed", "open"}, "closed") == "closed";
  if (f.choice("context", {"hidden", "faint"}, "hidden") == "faint" && !s.elements.all) {
    s.in_focus = std::make_shared<const std::vector<std::uint64_t>>(std::move(s.elements.ids));
    s.elements = {};
  }
  return s;
}

void parse_render_settings(JsonFields& f, RenderSettings& s) {
  s.width = int(f.integer("width", 1, kMaxImageSide, s.width));
  s.height = int(f.integer("height", 1, kMaxImageSide, s.height));
  s.shadows = f.boolean("shadows", s.shadows);
  s.ao_samples = int(f.integer("ao_samples", 0, kMaxAoSamples, s.ao_samples));
  s.ao_distance = float(f.number("ao_distance", 0, 1e30, s.ao_distance));
  std::set<std::string> names;
  for (const ColorByName& n : color_by_names()) names.insert(n.name);
  s.color_by = parse_color_by(f.choice("color_by", names, color_by_name(s.color_by))).value_or(s.color_by);
  s.seed = std::uint64_t(f.integer("seed", 0, INT64_MAX, std::int64_t(s.seed)));
  if (f.null("clip")) s.clip.reset();
  else if (f.has("clip")) s.clip = parse_clip(f.raw("clip"), f.path_of("clip"));
  if (f.null("highlight")) s.highlight.reset();
  else if (f.has("highlight"))
    s.highlight = std::uint64_t(json_integer(f.raw("highlight"), f.path_of("highlight"), 0, INT64_MAX));
  if (const std::string bad = check_settings(s); !bad.empty()) throw RequestError("", bad);
}

RenderRequest parse_render_request(const nlohmann::json& body) {
  JsonFields f(body, "");
  RenderRequest r;
  parse_frame_fields(f, r);
  if (f.has("camera")) r.camera = parse_camera_choice(f.raw("camera"), "camera");
  f.finish();
  return r;
}

PickRequest parse_pick_request(const nlohmann::json& body) {
  JsonFields f(body, "");
  PickRequest p;
  p.scene = parse_scene_fields(f);
  if (f.has("camera")) p.camera = parse_camera_choice(f.raw("camera"), "camera");
  p.width = int(f.integer("width", 1, kMaxImageSide, p.width));
  p.height = int(f.integer("height", 1, kMaxImageSide, p.height));
  p.x = f.number("x", 0, p.width);
  p.y = f.number("y", 0, p.height);
  if (!f.null("clip") && f.has("clip")) p.clip = parse_clip(f.raw("clip"), f.path_of("clip"));
  f.finish();
  return p;
}

JobRequest parse_job_request(const nlohmann::json& body) {
  JsonFields f(body, "");
  JobRequest j;
  parse_frame_fields(f, j.frame);
  const bool has_orbit = f.has("orbit"), has_list = f.has("cameras");
  if (has_orbit == has_list) throw RequestError("", "give either 'orbit' or 'cameras'");
  if (has_orbit) {
    JsonFields o(f.raw("orbit"), "orbit");
    j.orbit_frames = int(o.integer("frames", 1, kMaxJobFrames));
    if (o.has("camera")) j.orbit_start = parse_camera_choice(o.raw("camera"), "orbit.camera");
    o.finish();
  } else {
    const nlohmann::json& list = f.raw("cameras");
    if (!list.is_array() || list.empty()) throw RequestError("cameras", "expected a non-empty array of cameras");
    if (list.size() > std::size_t(kMaxJobFrames))
      throw RequestError("cameras", "has more than " + std::to_string(kMaxJobFrames) + " cameras");
    for (std::size_t i = 0; i < list.size(); ++i)
      j.cameras.push_back(parse_camera_choice(list[i], "cameras[" + std::to_string(i) + "]"));
  }
  f.finish();
  return j;
}

nlohmann::json color_json(ColorBy by, const ColorRange& range) {
  return {{"by", color_by_name(by)}, {"lo", range.lo}, {"hi", range.hi}};
}

nlohmann::json camera_json(const Camera& c) {
  return {{"position", {c.position[0], c.position[1], c.position[2]}},
          {"target", {c.target[0], c.target[1], c.target[2]}},
          {"up", {c.up[0], c.up[1], c.up[2]}},
          {"fovy", c.fovy_degrees}};
}

}  // namespace de
