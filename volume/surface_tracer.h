// The surfaces' ray queries for R_M: Embree's BVH over every mesh's triangles (one geometry per
// surface, its index the surface's). No Embree type appears here.
#pragma once

#include <memory>
#include <vector>

#include "volume/surface_mesh.h"

namespace vol {

struct SurfaceHit {
  double t = 0;          // ray parameter of the hit (camera depth for R_M's rays)
  uint32_t surface = 0;  // index into meshes()
  Vec3 normal{0, 0, 0};  // unit, interpolated from the vertex normals (the face's if none)
};

class SurfaceTracer {
 public:
  // Fails on an invalid mesh (ValidateSurface) or when Embree cannot start.
  static ibr::StatusOr<std::unique_ptr<SurfaceTracer>> Create(std::vector<SurfaceMesh> meshes);
  ~SurfaceTracer();
  SurfaceTracer(const SurfaceTracer&) = delete;
  SurfaceTracer& operator=(const SurfaceTracer&) = delete;

  // The nearest hit of origin + t dir with tNear < t < tFar (strictly after tNear, so a query
  // from the last hit's t finds the next surface); false when there is none. Thread-safe.
  bool Intersect(const Vec3& origin, const Vec3& dir, double tNear, double tFar,
                 SurfaceHit* hit) const;
  const std::vector<SurfaceMesh>& meshes() const { return meshes_; }
  Box3 Bounds() const;
  size_t TriangleCount() const;

 private:
  struct Impl;
  explicit SurfaceTracer(std::vector<SurfaceMesh> meshes);
  std::vector<SurfaceMesh> meshes_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vol
