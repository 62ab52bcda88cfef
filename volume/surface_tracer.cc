#include "volume/surface_tracer.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

namespace vol {

using ibr::Status;
using ibr::StatusCode;

struct SurfaceTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

SurfaceTracer::SurfaceTracer(std::vector<SurfaceMesh> meshes)
    : meshes_(std::move(meshes)), impl_(std::make_unique<Impl>()) {}
SurfaceTracer::~SurfaceTracer() = default;

ibr::StatusOr<std::unique_ptr<SurfaceTracer>> SurfaceTracer::Create(
    std::vector<SurfaceMesh> meshes) {
  for (const SurfaceMesh& m : meshes) IBR_RETURN_IF_ERROR(ValidateSurface(m));
  std::unique_ptr<SurfaceTracer> t(new SurfaceTracer(std::move(meshes)));
  Impl& m = *t->impl_;
  m.device = rtcNewDevice("verbose=0");
  if (!m.device) return Status(StatusCode::kInternal, "surfaces: Embree did not start");
  m.scene = rtcNewScene(m.device);
  // Robust: watertight triangle tests, so a ray through a shared edge never slips between.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  for (size_t s = 0; s < t->meshes_.size(); ++s) {
    const SurfaceMesh& mesh = t->meshes_[s];
    RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    auto* i = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                             mesh.triangles.size()));
    if (!v || !i) {
      rtcReleaseGeometry(g);
      return Status(StatusCode::kTooLarge, "surfaces: no memory for " + mesh.name);
    }
    for (size_t k = 0; k < mesh.vertices.size(); ++k)
      for (int c = 0; c < 3; ++c) v[3 * k + c] = mesh.vertices[k][c];
    for (size_t k = 0; k < mesh.triangles.size(); ++k)
      for (int c = 0; c < 3; ++c) i[3 * k + c] = mesh.triangles[k][c];
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(m.scene, g, static_cast<unsigned>(s));
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(m.scene);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE)
    return Status(StatusCode::kInternal, "surfaces: Embree could not build the scene");
  return t;
}

bool SurfaceTracer::Intersect(const Vec3& origin, const Vec3& dir, double tNear, double tFar,
                              SurfaceHit* hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x), rh.ray.org_y = static_cast<float>(origin.y),
  rh.ray.org_z = static_cast<float>(origin.z);
  rh.ray.dir_x = static_cast<float>(dir.x), rh.ray.dir_y = static_cast<float>(dir.y),
  rh.ray.dir_z = static_cast<float>(dir.z);
  // Strictly after tNear: the next float up, so the surface just hit is not found again.
  const float from = static_cast<float>(std::max(tNear, 0.0));
  rh.ray.tnear = tNear > 0 ? std::nextafter(from, std::numeric_limits<float>::infinity()) : 0.0f;
  rh.ray.tfar = tFar >= 3e38 ? std::numeric_limits<float>::infinity() : static_cast<float>(tFar);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  const SurfaceMesh& mesh = meshes_[rh.hit.geomID];
  const auto& tri = mesh.triangles[rh.hit.primID];
  const double u = rh.hit.u, w = rh.hit.v, b0 = 1.0 - u - w;
  Vec3 n(0, 0, 0);
  for (int c = 0; c < 3; ++c)
    n[c] = b0 * mesh.normals[tri[0]][c] + u * mesh.normals[tri[1]][c] + w * mesh.normals[tri[2]][c];
  double l = ibr::Length(n);
  if (!(l > 1e-12)) n = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), l = ibr::Length(n);
  hit->t = rh.ray.tfar;
  hit->surface = rh.hit.geomID;
  hit->normal = l > 0 ? (1.0 / l) * n : Vec3(0, 0, 1);
  return true;
}

Box3 SurfaceTracer::Bounds() const {
  Box3 b;
  for (const SurfaceMesh& m : meshes_) {
    const Box3 mb = m.Bounds();
    if (!mb.Empty()) b.Extend(mb.lo), b.Extend(mb.hi);
  }
  return b;
}

size_t SurfaceTracer::TriangleCount() const {
  size_t n = 0;
  for (const SurfaceMesh& m : meshes_) n += m.triangles.size();
  return n;
}

}  // namespace vol
