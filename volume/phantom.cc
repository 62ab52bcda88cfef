#include "volume/phantom.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

namespace vol {

using ibr::Status;
using ibr::StatusCode;

namespace {

// World extent of the grid along each voxel axis, and the grid's world centre.
Vec3 Extent(const PhantomSpec& s) {
  return {s.dims[0] * s.spacing.x, s.dims[1] * s.spacing.y, s.dims[2] * s.spacing.z};
}

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

// Signed value 1 inside an ellipsoid with semi-axes r, ramping to 0 over `edge` mm.
double Ellipsoid(Vec3 p, Vec3 c, Vec3 r, double edge) {
  Vec3 q{(p.x - c.x) / r.x, (p.y - c.y) / r.y, (p.z - c.z) / r.z};
  double len = ibr::Length(q);
  double minR = std::min({r.x, r.y, r.z});
  return Clamp01(0.5 - (len - 1.0) * minR / edge);
}

double HeadValue(Vec3 p, double scale) {
  // p relative to the head centre, in mm for a head of nominal size; scale shrinks it.
  Vec3 q = (1.0 / scale) * p;
  double edge = 1.5;
  double head = Ellipsoid(q, {0, 0, 0}, {72, 88, 95}, edge);
  if (head <= 0) return -1000;
  double skullOuter = Ellipsoid(q, {0, 0, 5}, {66, 82, 88}, edge);
  double skullInner = Ellipsoid(q, {0, 0, 5}, {60, 76, 82}, edge);
  double brain = skullInner;
  double hu = -1000 + head * (1040);              // soft tissue 40 HU
  hu += (skullOuter - skullInner) * (1000 - 40);  // bone shell
  hu += brain * (30 - 40);                        // brain 30 HU
  double ventricles = std::max(Ellipsoid(q, {12, 5, 15}, {7, 22, 12}, edge),
                               Ellipsoid(q, {-12, 5, 15}, {7, 22, 12}, edge));
  hu += ventricles * (5 - 30);  // CSF
  // Air sinuses behind the forehead and in the maxilla.
  double sinus = std::max(Ellipsoid(q, {0, -62, 35}, {18, 8, 10}, edge),
                          Ellipsoid(q, {0, -55, -40}, {25, 14, 16}, edge));
  hu = hu * (1 - sinus) + (-1000) * sinus;
  // Eye sockets: concavities carved into the anterior face down to the skull.
  double sockets = std::max(Ellipsoid(q, {30, -86, 5}, {16, 22, 14}, edge),
                            Ellipsoid(q, {-30, -86, 5}, {16, 22, 14}, edge));
  hu = hu * (1 - sockets) + (-1000) * sockets;
  return hu;
}

double BodyValue(Vec3 q) {
  // q in mm relative to the body axis (z along the body).
  double edge = 1.0;
  double body = Ellipsoid({q.x, q.y, 0}, {0, 0, 0}, {170, 115, 1}, edge);
  if (body <= 0) return -1000;
  double muscle = Ellipsoid({q.x, q.y, 0}, {0, 0, 0}, {155, 100, 1}, edge);
  double hu = -1000 + body * (1000 - 100);  // fat -100
  hu += muscle * (50 + 100);                // muscle 50
  // Vertebrae: one every 30 mm along z, behind the centre.
  double zc = std::round(q.z / 30.0) * 30.0;
  double vert = Ellipsoid(q, {0, 55, zc}, {22, 18, 12}, edge);
  double disc = Ellipsoid({q.x, q.y, 0}, {0, 55, 0}, {20, 16, 1}, edge);
  hu += disc * (80 - 50) + vert * (700 - 80);
  // Lungs: two air ellipsoids in the upper half.
  double lungs = std::max(Ellipsoid(q, {70, -5, 450}, {55, 70, 160}, edge),
                          Ellipsoid(q, {-70, -5, 450}, {55, 70, 160}, edge));
  hu = hu * (1 - lungs) + (-850) * lungs;
  return hu;
}

}  // namespace

Mat3 ObliqueDirection() {
  auto rot = [](int axis, double deg) {
    double a = deg * std::numbers::pi / 180.0, c = std::cos(a), s = std::sin(a);
    Mat3 m;
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    m.m[i][i] = c;
    m.m[i][j] = -s;
    m.m[j][i] = s;
    m.m[j][j] = c;
    return m;
  };
  return rot(2, 30) * rot(1, 10) * rot(0, 20);
}

void SpherePhantomGeometry(const PhantomSpec& spec, Vec3* center, double* radius) {
  Vec3 e = Extent(spec);
  *center = {0, 0, 0};
  *radius = 0.35 * std::min({e.x, e.y, e.z});
}

std::vector<std::string> PhantomNames() { return {"sphere", "slab", "notch", "head", "vhct"}; }

ibr::StatusOr<PhantomKind> ParsePhantomKind(const std::string& name) {
  if (name == "sphere") return PhantomKind::kSphere;
  if (name == "slab") return PhantomKind::kSlab;
  if (name == "notch") return PhantomKind::kNotch;
  if (name == "head") return PhantomKind::kHead;
  if (name == "vhct") return PhantomKind::kVisibleHumanCt;
  return Status(StatusCode::kInvalidArgument,
                "unknown phantom \"" + name + "\" (sphere, slab, notch, head, vhct)");
}

ibr::StatusOr<Volume> MakePhantom(const PhantomSpec& spec) {
  VolumeGeometry g;
  g.dims = spec.dims;
  g.spacing = spec.spacing;
  g.direction = spec.direction;
  // Centre the grid on the world origin: origin = -direction * (spacing .* (dims - 1) / 2).
  Vec3 halfIdx{(g.dims[0] - 1) * 0.5 * g.spacing.x, (g.dims[1] - 1) * 0.5 * g.spacing.y,
               (g.dims[2] - 1) * 0.5 * g.spacing.z};
  g.origin = -(g.direction * halfIdx);
  bool hu = spec.kind == PhantomKind::kHead || spec.kind == PhantomKind::kVisibleHumanCt;
  auto vol = Volume::Allocate(g, hu ? ScalarType::kInt16 : ScalarType::kUInt8);
  if (!vol.ok()) return vol.status();
  Volume& v = *vol;
  const Affine3 worldFromVoxel = g.WorldFromVoxel();
  const Vec3 e = Extent(spec);
  const double minExtent = std::min({e.x, e.y, e.z});
  const double minSpacing = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
  Vec3 sphereCenter;
  double sphereRadius;
  SpherePhantomGeometry(spec, &sphereCenter, &sphereRadius);
  const double headScale = minExtent / 220.0;
  const double bodyLength = e.z;

  tbb::parallel_for(0, g.dims[2], [&](int k) {
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        Vec3 p = worldFromVoxel(Vec3(i, j, k));
        double value = 0;
        switch (spec.kind) {
          case PhantomKind::kSphere: {
            double dist = ibr::Length(p - sphereCenter);
            value = 255.0 * Clamp01(0.5 - (dist - sphereRadius) / minSpacing);
            break;
          }
          case PhantomKind::kSlab:
            value = std::fabs(p.z) <= 0.25 * e.z ? 100 : 0;
            break;
          case PhantomKind::kNotch: {
            Vec3 h = 0.3 * e;
            bool inBox = std::fabs(p.x) <= h.x && std::fabs(p.y) <= h.y && std::fabs(p.z) <= h.z;
            bool inGroove = std::fabs(p.x) <= 0.25 * h.x && p.y < -h.y + 0.5 * h.y;
            value = inBox && !inGroove ? 200 : 0;
            break;
          }
          case PhantomKind::kHead:
            value = HeadValue(p, headScale);
            break;
          case PhantomKind::kVisibleHumanCt:
            value = BodyValue({p.x, p.y, p.z + 0.5 * bodyLength});
            break;
        }
        size_t idx = (static_cast<size_t>(k) * g.dims[1] + j) * g.dims[0] + i;
        if (hu)
          v.data<int16_t>()[idx] = static_cast<int16_t>(std::lround(value));
        else
          v.data<uint8_t>()[idx] = static_cast<uint8_t>(std::lround(value));
      }
  });
  v.UpdateRange();
  return std::move(vol).value();
}

}  // namespace vol
