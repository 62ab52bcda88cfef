#include "volume/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using nlohmann::json;

TransferFunction TransferFunction::Resolved(double lo, double hi) const {
  TransferFunction r = *this;
  if (!relative) return r;
  double span = hi - lo;
  for (auto& p : r.opacity) p.x = lo + p.x * span;
  for (auto& p : r.color) p.x = lo + p.x * span;
  r.relative = false;
  return r;
}

double EvalOpacity(const std::vector<OpacityPoint>& pts, double x) {
  if (pts.empty()) return 0.0;
  if (x <= pts.front().x) return pts.front().a;
  if (x >= pts.back().x) return pts.back().a;
  auto it = std::upper_bound(pts.begin(), pts.end(), x,
                             [](double v, const OpacityPoint& p) { return v < p.x; });
  const OpacityPoint& b = *it;
  const OpacityPoint& a = *(it - 1);
  double t = (b.x > a.x) ? (x - a.x) / (b.x - a.x) : 1.0;
  return a.a + t * (b.a - a.a);
}

void EvalColor(const std::vector<ColorPoint>& pts, double x, double rgb[3]) {
  if (pts.empty()) {
    rgb[0] = rgb[1] = rgb[2] = 1.0;
    return;
  }
  const ColorPoint* a = &pts.front();
  const ColorPoint* b = a;
  if (x >= pts.back().x) {
    a = b = &pts.back();
  } else if (x > pts.front().x) {
    auto it = std::upper_bound(pts.begin(), pts.end(), x,
                               [](double v, const ColorPoint& p) { return v < p.x; });
    b = &*it;
    a = &*(it - 1);
  }
  double t = (b->x > a->x) ? (x - a->x) / (b->x - a->x) : 0.0;
  rgb[0] = a->r + t * (b->r - a->r);
  rgb[1] = a->g + t * (b->g - a->g);
  rgb[2] = a->b + t * (b->b - a->b);
}

double MaxOpacity(const std::vector<OpacityPoint>& pts, double lo, double hi) {
  double m = std::max(EvalOpacity(pts, lo), EvalOpacity(pts, hi));
  for (const auto& p : pts)
    if (p.x > lo && p.x < hi) m = std::max(m, p.a);
  return m;
}

Status ValidateTransferFunction(const TransferFunction& tf) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  if (tf.opacity.empty()) return bad("transfer function has no opacity points");
  for (size_t i = 0; i < tf.opacity.size(); ++i) {
    const auto& p = tf.opacity[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.a) || p.a < 0 || p.a > 1)
      return bad("opacity point " + std::to_string(i) + " must be finite with opacity in [0, 1]");
    if (i && p.x < tf.opacity[i - 1].x) return bad("opacity points must be sorted by value");
  }
  for (size_t i = 0; i < tf.color.size(); ++i) {
    const auto& p = tf.color[i];
    for (double c : {p.r, p.g, p.b})
      if (!std::isfinite(c) || c < 0 || c > 1) return bad("colour components must be in [0, 1]");
    if (!std::isfinite(p.x) || (i && p.x < tf.color[i - 1].x))
      return bad("colour points must be finite and sorted by value");
  }
  for (size_t i = 0; i < tf.gradientOpacity.size(); ++i) {
    const auto& p = tf.gradientOpacity[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.a) || p.a < 0 || p.a > 1 ||
        (i && p.x < tf.gradientOpacity[i - 1].x))
      return bad("gradient opacity points must be sorted, finite, opacity in [0, 1]");
  }
  if (!(tf.opacityUnitDistance > 0) || !std::isfinite(tf.opacityUnitDistance))
    return bad("opacityUnitDistance must be positive");
  const Shading& s = tf.shading;
  for (double v : {s.ambient, s.diffuse, s.specular, s.specularPower})
    if (!std::isfinite(v) || v < 0 || v > 1000)
      return bad("shading parameters must be in [0, 1000]");
  return Status::Ok();
}

std::vector<std::string> PresetNames() {
  return {"mr-skin", "mr-brain", "ct-bone", "ct-soft", "ct-skin", "ct-lung", "ct-angio"};
}

ibr::StatusOr<TransferFunction> PresetTransferFunction(const std::string& name) {
  TransferFunction tf;
  tf.name = name;
  if (name == "mr-skin") {
    // T1 MR: skin and scalp are the first tissue above the dark background.
    tf.relative = true;
    tf.opacity = {{0.0, 0.0}, {0.16, 0.0}, {0.26, 0.6}, {1.0, 0.8}};
    tf.color = {{0.0, 0.55, 0.35, 0.3}, {0.26, 0.93, 0.72, 0.62}, {1.0, 1.0, 0.92, 0.85}};
  } else if (name == "mr-brain") {
    // Skin faint, bright tissue (white matter, fat) opaque.
    tf.relative = true;
    tf.opacity = {{0.0, 0.0}, {0.2, 0.0}, {0.3, 0.02}, {0.55, 0.02}, {0.7, 0.7}, {1.0, 0.9}};
    tf.color = {{0.0, 0.5, 0.3, 0.3},
                {0.4, 0.8, 0.55, 0.5},
                {0.7, 0.95, 0.85, 0.75},
                {1.0, 1.0, 1.0, 0.95}};
  } else if (name == "ct-bone") {
    tf.opacity = {{-1024, 0.0}, {150, 0.0}, {400, 0.5}, {1200, 0.9}, {3071, 0.9}};
    tf.color = {{150, 0.85, 0.75, 0.6}, {400, 0.95, 0.9, 0.8}, {1200, 1.0, 1.0, 0.97}};
  } else if (name == "ct-soft") {
    tf.opacity = {{-1024, 0.0}, {-120, 0.0}, {0, 0.08}, {100, 0.3}, {300, 0.9}, {3071, 0.9}};
    tf.color = {{-120, 0.6, 0.3, 0.25}, {40, 0.85, 0.45, 0.4}, {300, 1.0, 0.95, 0.9}};
  } else if (name == "ct-skin") {
    tf.opacity = {{-1024, 0.0}, {-500, 0.0}, {-200, 0.7}, {3071, 0.9}};
    tf.color = {{-500, 0.75, 0.5, 0.4}, {0, 0.93, 0.72, 0.62}, {1000, 1.0, 0.95, 0.9}};
  } else if (name == "ct-lung") {
    // Lung parenchyma (-900..-500 HU) faint, air and soft tissue transparent (Slicer's CT-Lung).
    tf.opacity = {{-1024, 0.0}, {-900, 0.0}, {-750, 0.12}, {-500, 0.12}, {-350, 0.0}, {3071, 0.0}};
    tf.color = {{-900, 0.75, 0.45, 0.4}, {-600, 0.95, 0.7, 0.65}, {-350, 1.0, 0.85, 0.8}};
  } else if (name == "ct-angio") {
    // Contrast-filled vessels (150..500 HU) red and opaque, soft tissue clear, bone white (as
    // Slicer's CT-AAA).
    tf.opacity = {{-1024, 0.0}, {120, 0.0}, {220, 0.6}, {500, 0.8}, {3071, 0.9}};
    tf.color = {{120, 0.6, 0.1, 0.08}, {250, 0.9, 0.25, 0.18}, {500, 1.0, 0.85, 0.75},
                {1200, 1.0, 1.0, 0.97}};
  } else {
    std::string names;
    for (const auto& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    return Status(StatusCode::kNotFound,
                  "unknown transfer-function preset \"" + name + "\" (presets: " + names + ")");
  }
  return tf;
}

ibr::StatusOr<TransferFunction> ParseTransferFunction(const std::string& text) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return bad("transfer function is not a JSON object");
  TransferFunction tf;
  try {
    tf.name = j.value("name", "");
    std::string units = j.value("units", "value");
    if (units != "value" && units != "fraction")
      return bad("\"units\" must be \"value\" or \"fraction\"");
    tf.relative = units == "fraction";
    auto readPairs = [&](const char* key, std::vector<OpacityPoint>* out) -> Status {
      if (!j.contains(key)) return Status::Ok();
      const json& a = j.at(key);
      if (!a.is_array() || a.size() > 4096) return bad(std::string(key) + " must be an array");
      for (const json& p : a) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          return bad(std::string(key) + " entries must be [value, opacity]");
        out->push_back({p[0].get<double>(), p[1].get<double>()});
      }
      return Status::Ok();
    };
    IBR_RETURN_IF_ERROR(readPairs("opacity", &tf.opacity));
    IBR_RETURN_IF_ERROR(readPairs("gradientOpacity", &tf.gradientOpacity));
    if (j.contains("color")) {
      const json& a = j.at("color");
      if (!a.is_array() || a.size() > 4096) return bad("color must be an array");
      for (const json& p : a) {
        if (!p.is_array() || p.size() != 4 || !p[0].is_number() || !p[1].is_number() ||
            !p[2].is_number() || !p[3].is_number())
          return bad("color entries must be [value, r, g, b]");
        tf.color.push_back(
            {p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>()});
      }
    }
    tf.opacityUnitDistance = j.value("opacityUnitDistance", 1.0);
    if (j.contains("shading")) {
      const json& s = j.at("shading");
      if (!s.is_object()) return bad("shading must be an object");
      tf.shading.enabled = s.value("enabled", true);
      tf.shading.ambient = s.value("ambient", tf.shading.ambient);
      tf.shading.diffuse = s.value("diffuse", tf.shading.diffuse);
      tf.shading.specular = s.value("specular", tf.shading.specular);
      tf.shading.specularPower = s.value("specularPower", tf.shading.specularPower);
    }
  } catch (const json::exception& e) {
    return bad(std::string("transfer function: ") + e.what());
  }
  IBR_RETURN_IF_ERROR(ValidateTransferFunction(tf));
  return tf;
}

std::string TransferFunctionToJson(const TransferFunction& tf) {
  json j;
  j["ibrac_tf"] = 1;
  j["name"] = tf.name;
  j["units"] = tf.relative ? "fraction" : "value";
  j["opacity"] = json::array();
  for (const auto& p : tf.opacity) j["opacity"].push_back({p.x, p.a});
  j["color"] = json::array();
  for (const auto& p : tf.color) j["color"].push_back({p.x, p.r, p.g, p.b});
  if (!tf.gradientOpacity.empty()) {
    j["gradientOpacity"] = json::array();
    for (const auto& p : tf.gradientOpacity) j["gradientOpacity"].push_back({p.x, p.a});
  }
  j["opacityUnitDistance"] = tf.opacityUnitDistance;
  j["shading"] = {{"enabled", tf.shading.enabled},
                  {"ambient", tf.shading.ambient},
                  {"diffuse", tf.shading.diffuse},
                  {"specular", tf.shading.specular},
                  {"specularPower", tf.shading.specularPower}};
  return j.dump(1) + "\n";
}

ibr::StatusOr<TransferFunction> LoadTransferFunction(const std::string& presetOrFile) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(presetOrFile, ec)) {
    if (presetOrFile.ends_with(".json"))
      return Status(StatusCode::kNotFound, "cannot open transfer function " + presetOrFile);
    return PresetTransferFunction(presetOrFile);
  }
  std::ifstream in(presetOrFile, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  auto tf = ParseTransferFunction(ss.str());
  if (!tf.ok()) return Status(tf.status().code(), presetOrFile + ": " + tf.status().message());
  return tf;
}

uint64_t Fingerprint(const TransferFunction& tf) {
  std::string s = TransferFunctionToJson(tf);
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace vol
