// Test scenes shared by the prediction and video-coding tests: the head phantom and an orbit.
#pragma once

#include <vector>

#include "ibr/camera.h"
#include "ibr/camera_path.h"
#include "volume/phantom.h"

// The head phantom, n voxels a side over 220 mm.
inline vol::Volume HeadPhantom(int n = 64) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {n, n, n};
  spec.spacing = {220.0 / n, 220.0 / n, 220.0 / n};
  return vol::MakePhantom(spec).value();
}

// n cameras of a generated orbit around `b` turning `degrees`, size x size.
inline std::vector<ibr::Camera> OrbitCameras(const ibr::Box3& b, int n, double degrees, int size,
                                             double dist = 2.5) {
  ibr::OrbitParams p;
  p.frames = n;
  p.degrees = degrees;
  p.distance = dist;
  auto path = ibr::GenerateOrbit(p, b, size, size).value();
  std::vector<ibr::Camera> cams;
  for (const auto& pose : path.poses) cams.push_back(ibr::Camera::FromPose(pose).value());
  return cams;
}
