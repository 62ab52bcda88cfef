// Synthetic phantoms generated in code: analytic shapes for tests, a CT-like head, and a
// Visible-Human-scale CT body (docs/phantoms.md gives their exact definitions).
#pragma once

#include <string>
#include <vector>

#include "ibr/status.h"
#include "volume/volume.h"

namespace vol {

enum class PhantomKind {
  kSphere,  // uint8: 255 inside a centred sphere of radius 0.35 * the smallest extent, 0 outside,
            // a one-voxel linear ramp so the 127.5 isosurface is the analytic sphere
  kSlab,    // uint8: 100 inside z in [0.25, 0.75] of the extent, 0 elsewhere
  kNotch,   // uint8: 200 in a box filling the middle 60%, with a groove 1/4 box deep cut into
            // its anterior (-y) face, 0 elsewhere
  kHead,    // int16 HU: skin, skull, brain, ventricles, air sinuses, eye-socket concavities
  kVisibleHumanCt,  // int16 HU, 512x512x1871 by default: a body with skin, fat, muscle, spine
};

struct PhantomSpec {
  PhantomKind kind = PhantomKind::kSphere;
  std::array<int, 3> dims{64, 64, 64};
  Vec3 spacing{1, 1, 1};
  Mat3 direction;  // rotate the grid (an oblique acquisition); the shape stays fixed in world
};

// The shape is defined in world space around the grid's centre, so a rotated or anisotropic
// grid samples the same object. Fails as Volume::Allocate does.
ibr::StatusOr<Volume> MakePhantom(const PhantomSpec& spec);
ibr::StatusOr<PhantomKind> ParsePhantomKind(const std::string& name);
std::vector<std::string> PhantomNames();

// World centre and radius of the sphere phantom, for analytic tests.
void SpherePhantomGeometry(const PhantomSpec& spec, Vec3* center, double* radius);
// An oblique direction matrix (rotations of 20, 10 and 30 degrees about x, y, z).
Mat3 ObliqueDirection();

}  // namespace vol
