#include "volume/surface_mesh.h"

#include <cmath>
#include <cstdlib>

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using ibr::StatusOr;

Box3 SurfaceMesh::Bounds() const {
  Box3 b;
  for (const auto& v : vertices) b.Extend(Vec3(v[0], v[1], v[2]));
  return b;
}

Status ValidateSurface(const SurfaceMesh& mesh) {
  const std::string who = "surface " + mesh.name + ": ";
  if (mesh.triangles.empty()) return Status(StatusCode::kInvalidArgument, who + "no triangles");
  if (mesh.triangles.size() > (size_t{1} << 28))
    return Status(StatusCode::kInvalidArgument, who + "more than 2^28 triangles");
  for (const auto& v : mesh.vertices)
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
      return Status(StatusCode::kInvalidArgument, who + "a vertex is not finite");
  for (const auto& t : mesh.triangles)
    for (uint32_t i : t)
      if (i >= mesh.vertices.size())
        return Status(StatusCode::kInvalidArgument, who + "a triangle names a missing vertex");
  if (mesh.normals.size() != mesh.vertices.size())
    return Status(StatusCode::kInvalidArgument, who + "one normal per vertex is needed");
  for (float c : mesh.colour)
    if (!(c >= 0.0f && c <= 1.0f))
      return Status(StatusCode::kInvalidArgument, who + "colour channels must be in [0, 1]");
  if (!(mesh.opacity > 0.0f && mesh.opacity <= 1.0f))
    return Status(StatusCode::kInvalidArgument, who + "opacity must be in (0, 1]");
  return Status::Ok();
}

void ComputeVertexNormals(SurfaceMesh* mesh) {
  std::vector<Vec3> sum(mesh->vertices.size(), Vec3(0, 0, 0));
  auto at = [&](uint32_t i) {
    const auto& v = mesh->vertices[i];
    return Vec3(v[0], v[1], v[2]);
  };
  for (const auto& t : mesh->triangles) {
    if (t[0] >= sum.size() || t[1] >= sum.size() || t[2] >= sum.size()) continue;
    const Vec3 n = ibr::Cross(at(t[1]) - at(t[0]), at(t[2]) - at(t[0]));  // length: twice the area
    for (uint32_t i : t) sum[i] = sum[i] + n;
  }
  mesh->normals.resize(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double l = ibr::Length(sum[i]);
    const Vec3 n = l > 0 ? (1.0 / l) * sum[i] : Vec3(0, 0, 0);
    mesh->normals[i] = {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
  }
}

namespace {

bool NamedColour(const std::string& name, std::array<float, 3>* c) {
  struct Named {
    const char* name;
    std::array<float, 3> rgb;
  };
  static constexpr Named kNames[] = {
      {"red", {0.90f, 0.25f, 0.20f}},    {"green", {0.30f, 0.75f, 0.35f}},
      {"blue", {0.30f, 0.45f, 0.90f}},   {"yellow", {0.95f, 0.85f, 0.30f}},
      {"white", {1.0f, 1.0f, 1.0f}},     {"bone", {0.93f, 0.88f, 0.80f}},
      {"vessel", {0.80f, 0.15f, 0.15f}}, {"tumour", {0.60f, 0.85f, 0.30f}}};
  for (const Named& n : kNames)
    if (name == n.name) return *c = n.rgb, true;
  if (name.size() != 7 || name[0] != '#') return false;
  for (int k = 0; k < 3; ++k) {
    const std::string hex = name.substr(1 + 2 * k, 2);
    char* end = nullptr;
    const long v = std::strtol(hex.c_str(), &end, 16);
    if (end != hex.c_str() + 2) return false;
    (*c)[k] = static_cast<float>(v) / 255.0f;
  }
  return true;
}

}  // namespace

StatusOr<SurfaceSpec> ParseSurfaceSpec(const std::string& text) {
  SurfaceSpec spec;
  // The colour follows the last ':' when what follows is a colour (a path may hold ':').
  const size_t colon = text.rfind(':');
  std::string path = text, rest;
  if (colon != std::string::npos && colon + 1 < text.size() &&
      text.find('/', colon) == std::string::npos)
    path = text.substr(0, colon), rest = text.substr(colon + 1);
  if (path.empty()) return Status(StatusCode::kInvalidArgument, "surface: no file named");
  spec.path = path;
  if (rest.empty()) return spec;
  std::string colour = rest;
  const size_t at = rest.find('@');
  if (at != std::string::npos) {
    colour = rest.substr(0, at);
    const std::string o = rest.substr(at + 1);
    char* end = nullptr;
    const double v = std::strtod(o.c_str(), &end);
    if (o.empty() || end != o.c_str() + o.size() || !(v > 0 && v <= 1))
      return Status(StatusCode::kInvalidArgument, "surface: opacity '" + o + "' is not in (0, 1]");
    spec.opacity = static_cast<float>(v);
  }
  if (!colour.empty()) {
    if (!NamedColour(colour, &spec.colour))
      return Status(
          StatusCode::kInvalidArgument,
          "surface: colour '" + colour +
              "' is not #rrggbb or red, green, blue, yellow, white, bone, vessel, tumour");
    spec.colourGiven = true;
  }
  return spec;
}

}  // namespace vol
