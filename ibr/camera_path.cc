#include "ibr/camera_path.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

namespace ibr {
namespace {

using nlohmann::json;

Status BadPath(const std::string& what) { return Status(StatusCode::kInvalidArgument, what); }

Status CheckCommon(int frames, const Box3& bounds) {
  if (frames < 1 || frames > kMaxPathFrames)
    return BadPath("frame count must be in 1.." + std::to_string(kMaxPathFrames));
  if (bounds.Empty() || !std::isfinite(bounds.Radius()) || !(bounds.Radius() > 0))
    return BadPath("scene bounds are empty");
  return Status::Ok();
}

StatusOr<CameraPath> Finish(CameraPath path) {
  for (size_t i = 0; i < path.poses.size(); ++i) {
    auto cam = Camera::FromPose(path.poses[i]);
    if (!cam.ok()) return BadPath("frame " + std::to_string(i) + ": " + cam.status().message());
  }
  return path;
}

Vec3 CatmullRom(Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, double t) {
  double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-1.0 * p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-1.0 * p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

StatusOr<Vec3> ReadVec(const json& j, const char* key, Vec3 fallback, bool required) {
  if (!j.contains(key)) {
    if (required) return BadPath(std::string("missing \"") + key + "\"");
    return fallback;
  }
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
    return BadPath(std::string("\"") + key + "\" must be an array of 3 numbers");
  return Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
}

template <typename T>
StatusOr<T> ReadNumber(const json& j, const char* key, T fallback) {
  if (!j.contains(key)) return fallback;
  if (!j.at(key).is_number()) return BadPath(std::string("\"") + key + "\" must be a number");
  double v = j.at(key).get<double>();
  if (!std::isfinite(v)) return BadPath(std::string("\"") + key + "\" is not finite");
  if constexpr (std::is_integral_v<T>) {
    if (v != std::floor(v) || v < -2e9 || v > 2e9)
      return BadPath(std::string("\"") + key + "\" must be an integer");
  }
  return static_cast<T>(v);
}

#define ASSIGN_OR_RETURN(lhs, expr)   \
  do {                                \
    auto _r = (expr);                 \
    if (!_r.ok()) return _r.status(); \
    lhs = std::move(_r).value();      \
  } while (0)

StatusOr<CameraPath> ParseJson(const json& root, const Box3& bounds, int width, int height) {
  if (!root.is_object()) return BadPath("path file must hold a JSON object");
  int w = 512, h = 512;
  if (root.contains("size")) {
    const json& s = root.at("size");
    if (!s.is_array() || s.size() != 2 || !s[0].is_number_integer() || !s[1].is_number_integer())
      return BadPath("\"size\" must be [width, height]");
    w = s[0].get<int>();
    h = s[1].get<int>();
  }
  if (width > 0) w = width;
  if (height > 0) h = height;

  if (root.contains("frames")) {
    const json& frames = root.at("frames");
    if (!frames.is_array()) return BadPath("\"frames\" must be an array");
    if (frames.empty() || frames.size() > static_cast<size_t>(kMaxPathFrames))
      return BadPath("\"frames\" must hold 1.." + std::to_string(kMaxPathFrames) + " entries");
    CameraPath path;
    path.poses.reserve(frames.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      const json& f = frames[i];
      if (!f.is_object()) return BadPath("frame " + std::to_string(i) + " is not an object");
      CameraPose pose;
      ASSIGN_OR_RETURN(pose.eye, ReadVec(f, "eye", {}, true));
      ASSIGN_OR_RETURN(pose.target, ReadVec(f, "target", {}, true));
      ASSIGN_OR_RETURN(pose.up, ReadVec(f, "up", {0, 0, 1}, false));
      ASSIGN_OR_RETURN(pose.fovYDegrees, ReadNumber<double>(f, "fov", 30.0));
      pose.width = w;
      pose.height = h;
      path.poses.push_back(pose);
    }
    return Finish(std::move(path));
  }
  if (!root.contains("generator") || !root.at("generator").is_object())
    return BadPath("path file needs \"frames\" or a \"generator\" object");
  const json& g = root.at("generator");
  std::string type = g.value("type", "");
  if (type == "orbit") {
    OrbitParams p;
    ASSIGN_OR_RETURN(p.frames, ReadNumber<int>(g, "frames", p.frames));
    ASSIGN_OR_RETURN(p.degrees, ReadNumber<double>(g, "degrees", p.degrees));
    ASSIGN_OR_RETURN(p.axis, ReadVec(g, "axis", p.axis, false));
    ASSIGN_OR_RETURN(p.elevationDegrees, ReadNumber<double>(g, "elevation", p.elevationDegrees));
    ASSIGN_OR_RETURN(p.distance, ReadNumber<double>(g, "distance", p.distance));
    ASSIGN_OR_RETURN(p.fovYDegrees, ReadNumber<double>(g, "fov", p.fovYDegrees));
    return GenerateOrbit(p, bounds, w, h);
  }
  if (type == "zoom") {
    ZoomParams p;
    ASSIGN_OR_RETURN(p.frames, ReadNumber<int>(g, "frames", p.frames));
    ASSIGN_OR_RETURN(p.start, ReadNumber<double>(g, "start", p.start));
    ASSIGN_OR_RETURN(p.end, ReadNumber<double>(g, "end", p.end));
    ASSIGN_OR_RETURN(p.direction, ReadVec(g, "direction", p.direction, false));
    ASSIGN_OR_RETURN(p.up, ReadVec(g, "up", p.up, false));
    ASSIGN_OR_RETURN(p.fovYDegrees, ReadNumber<double>(g, "fov", p.fovYDegrees));
    return GenerateZoom(p, bounds, w, h);
  }
  if (type == "keyframes") {
    KeyframeParams p;
    ASSIGN_OR_RETURN(p.frames, ReadNumber<int>(g, "frames", p.frames));
    ASSIGN_OR_RETURN(p.fovYDegrees, ReadNumber<double>(g, "fov", p.fovYDegrees));
    if (!g.contains("keys") || !g.at("keys").is_array())
      return BadPath("keyframes generator needs a \"keys\" array");
    if (g.at("keys").size() > 10000) return BadPath("too many keys");
    for (const json& k : g.at("keys")) {
      if (!k.is_object()) return BadPath("each key must be an object");
      KeyframeParams::Key key;
      ASSIGN_OR_RETURN(key.eye, ReadVec(k, "eye", {}, true));
      ASSIGN_OR_RETURN(key.target, ReadVec(k, "target", key.target, false));
      ASSIGN_OR_RETURN(key.up, ReadVec(k, "up", key.up, false));
      p.keys.push_back(key);
    }
    return GenerateKeyframes(p, bounds, w, h);
  }
  return BadPath("unknown generator type \"" + type + "\" (orbit, zoom, keyframes)");
}

}  // namespace

StatusOr<CameraPath> GenerateOrbit(const OrbitParams& p, const Box3& bounds, int width,
                                   int height) {
  IBR_RETURN_IF_ERROR(CheckCommon(p.frames, bounds));
  if (!(Length(p.axis) > 0)) return BadPath("orbit axis is zero");
  if (!(p.distance > 0)) return BadPath("orbit distance must be positive");
  Vec3 axis = Normalize(p.axis);
  // Start in front of the patient (anterior, -y in LPS) unless the axis is anterior itself.
  Vec3 ref{0, -1, 0};
  if (std::fabs(Dot(ref, axis)) > 0.99) ref = {1, 0, 0};
  Vec3 s0 = Normalize(ref - Dot(ref, axis) * axis);
  Vec3 s1 = Cross(axis, s0);
  double elev = p.elevationDegrees * std::numbers::pi / 180.0;
  double r = bounds.Radius() * p.distance;
  CameraPath path;
  for (int i = 0; i < p.frames; ++i) {
    double theta = p.degrees * std::numbers::pi / 180.0 * i / p.frames;
    Vec3 dir =
        std::cos(elev) * (std::cos(theta) * s0 + std::sin(theta) * s1) + std::sin(elev) * axis;
    CameraPose pose;
    pose.target = bounds.Center();
    pose.eye = bounds.Center() + r * dir;
    pose.up = axis;
    pose.fovYDegrees = p.fovYDegrees;
    pose.width = width;
    pose.height = height;
    path.poses.push_back(pose);
  }
  return Finish(std::move(path));
}

StatusOr<CameraPath> GenerateZoom(const ZoomParams& p, const Box3& bounds, int width, int height) {
  IBR_RETURN_IF_ERROR(CheckCommon(p.frames, bounds));
  if (!(Length(p.direction) > 0)) return BadPath("zoom direction is zero");
  Vec3 dir = Normalize(p.direction);
  CameraPath path;
  for (int i = 0; i < p.frames; ++i) {
    double s = p.frames == 1 ? 0.0 : static_cast<double>(i) / (p.frames - 1);
    double d = (p.start + (p.end - p.start) * s) * bounds.Radius();
    CameraPose pose;
    pose.target = bounds.Center();
    pose.eye = bounds.Center() + d * dir;
    pose.up = p.up;
    pose.fovYDegrees = p.fovYDegrees;
    pose.width = width;
    pose.height = height;
    path.poses.push_back(pose);
  }
  return Finish(std::move(path));
}

StatusOr<CameraPath> GenerateKeyframes(const KeyframeParams& p, const Box3& bounds, int width,
                                       int height) {
  IBR_RETURN_IF_ERROR(CheckCommon(p.frames, bounds));
  if (p.keys.size() < 2) return BadPath("a keyframe path needs at least two keys");
  Vec3 c = bounds.Center();
  double r = bounds.Radius();
  const int n = static_cast<int>(p.keys.size());
  CameraPath path;
  for (int i = 0; i < p.frames; ++i) {
    double u = p.frames == 1 ? 0.0 : static_cast<double>(i) * (n - 1) / (p.frames - 1);
    int k = std::min(static_cast<int>(u), n - 2);
    double t = u - k;
    auto key = [&](int j) { return p.keys[std::clamp(j, 0, n - 1)]; };
    CameraPose pose;
    pose.eye = c + r * CatmullRom(key(k - 1).eye, key(k).eye, key(k + 1).eye, key(k + 2).eye, t);
    pose.target = c + r * ((1 - t) * key(k).target + t * key(k + 1).target);
    pose.up = (1 - t) * key(k).up + t * key(k + 1).up;
    pose.fovYDegrees = p.fovYDegrees;
    pose.width = width;
    pose.height = height;
    path.poses.push_back(pose);
  }
  return Finish(std::move(path));
}

StatusOr<CameraPath> ParseCameraPath(const std::string& text, const Box3& bounds, int width,
                                     int height) {
  json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return BadPath("path file is not valid JSON");
  try {
    return ParseJson(root, bounds, width, height);
  } catch (const json::exception& e) {
    return BadPath(std::string("path file: ") + e.what());
  }
}

StatusOr<CameraPath> LoadCameraPath(const std::string& file, const Box3& bounds, int width,
                                    int height) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot open path file " + file);
  std::stringstream ss;
  ss << in.rdbuf();
  auto path = ParseCameraPath(ss.str(), bounds, width, height);
  if (!path.ok()) return Status(path.status().code(), file + ": " + path.status().message());
  return path;
}

std::string CameraPathToJson(const CameraPath& path) {
  json root;
  root["ibrac_path"] = 1;
  if (!path.poses.empty()) root["size"] = {path.poses[0].width, path.poses[0].height};
  json frames = json::array();
  for (const CameraPose& p : path.poses) {
    frames.push_back({{"eye", {p.eye.x, p.eye.y, p.eye.z}},
                      {"target", {p.target.x, p.target.y, p.target.z}},
                      {"up", {p.up.x, p.up.y, p.up.z}},
                      {"fov", p.fovYDegrees}});
  }
  root["frames"] = frames;
  return root.dump(1) + "\n";
}

}  // namespace ibr
