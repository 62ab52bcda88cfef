#include "ibr/image_based_renderer.h"

#include "ibr/ray_projection.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace ibr {

uint8_t PredictionRuleBits(const PredictionSettings& s) {
  return static_cast<uint8_t>((s.connectivity == Connectivity::kSurface ? 1 : 0) |
                              (s.frontRule ? 2 : 0) | (s.objectIds ? 4 : 0));
}

Status SetPredictionRuleBits(uint8_t bits, PredictionSettings* s) {
  if (bits & ~7u) return Status(StatusCode::kCorrupt, "unknown prediction rules");
  s->connectivity = (bits & 1) ? Connectivity::kSurface : Connectivity::kPaper;
  s->frontRule = (bits & 2) != 0;
  s->objectIds = (bits & 4) != 0;
  return Status::Ok();
}

const char* PossibleHitRuleName(PossibleHitRule rule) {
  switch (rule) {
    case PossibleHitRule::kNone:
      return "none";
    case PossibleHitRule::kUnseenStart:
      return "unseen start";
    case PossibleHitRule::kBehindFirst:
      return "behind at the first pixel";
    case PossibleHitRule::kUnconnected:
      return "unconnected crossing";
    case PossibleHitRule::kGuard:
      return "silhouette guard";
    case PossibleHitRule::kLeavesImage:
      return "leaves the image";
    case PossibleHitRule::kFront:
      return "front of the depth";
    case PossibleHitRule::kCount:
      break;
  }
  return "?";
}

namespace {
// The eight neighbours, as bit positions of ImageBasedRenderer::links_.
constexpr int kNeighbourX[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kNeighbourY[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int NeighbourBit(int dx, int dy) {
  constexpr int kTable[9] = {5, 6, 7, 4, -1, 0, 3, 2, 1};  // index (dy + 1) * 3 + dx + 1
  return kTable[(dy + 1) * 3 + dx + 1];
}
}  // namespace

ImageBasedRenderer::ImageBasedRenderer(const Frame& iframe, const Box3& bounds,
                                       const PredictionSettings& settings)
    : iframe_(iframe), bounds_(bounds), settings_(settings) {
  // Points closer than this to the reference camera are treated as unseen by it.
  nearDepth_ = std::max(1e-6, 1e-4 * bounds.Radius());
  BuildPlanes(iframe);
  if (settings_.skipFreeBlocks) BuildPyramid();
}

void ImageBasedRenderer::BuildPyramid() {
  const int W = iframe_.width(), H = iframe_.height();
  const bool guard = settings_.silhouetteGuard, front = !invFront_.empty();
  for (int l = 0; l < kLevels; ++l) {
    const int shift = kBlockShift[l], bw = ((W - 1) >> shift) + 1, bh = ((H - 1) >> shift) + 1;
    blocksX_[l] = bw;
    blockMax_[l].assign(static_cast<size_t>(bw) * bh, 0.0f);
  }
  // What a walk must stay above to pass a pixel undecided: its inverse depth, and the front's
  // and the guard's where those rules apply (Walk's three tests).
  std::vector<float>& level0 = blockMax_[0];
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      float v = invDepth_[i];
      if (front) v = std::max(v, invFront_[i]);
      if (guard) v = std::max(v, invGuard_[i]);
      float& b =
          level0[static_cast<size_t>(y >> kBlockShift[0]) * blocksX_[0] + (x >> kBlockShift[0])];
      b = std::max(b, v);
    }
  for (int l = 1; l < kLevels; ++l) {
    const int ratio = kBlockShift[l] - kBlockShift[l - 1];
    const int fw = blocksX_[l - 1], fh = static_cast<int>(blockMax_[l - 1].size()) / fw;
    for (int y = 0; y < fh; ++y)
      for (int x = 0; x < fw; ++x) {
        float& b = blockMax_[l][static_cast<size_t>(y >> ratio) * blocksX_[l] + (x >> ratio)];
        b = std::max(b, blockMax_[l - 1][static_cast<size_t>(y) * fw + x]);
      }
  }
}

bool ImageBasedRenderer::Connected(int p, int dx, int dy) const {
  return (links_[p] >> NeighbourBit(dx, dy)) & 1;
}

const uint16_t* ImageBasedRenderer::ObjectIds(const Frame& iframe) const {
  // Only when the rules use them and the I-frame carries them: an id boundary is then a possible
  // hit, whatever the depths.
  return settings_.objectIds && iframe.objectId.size() == iframe.PixelCount()
             ? iframe.objectId.data()
             : nullptr;
}

namespace {

// The connectivity test between neighbouring samples of an I-frame (BuildPlanes).
struct SampleLinks {
  const float* depth;
  const uint16_t* ids;  // another object is never connected; null: ids ignored
  int W, H;
  double threshold;
  bool surface;
  double At(int x, int y) const {
    return x >= 0 && x < W && y >= 0 && y < H ? static_cast<double>(depth[y * W + x])
                                              : static_cast<double>(kBackgroundDepth);
  }
  // At, or (kInside: every sample read lies in the image) the sample without the bounds test.
  template <bool kInside>
  double Read(int x, int y) const {
    if constexpr (kInside) return static_cast<double>(depth[y * W + x]);
    return At(x, y);
  }
  // Connected when the gap is under the threshold or (kSurface) continues the slope on either
  // side: a second difference under the threshold (infinite depths never pass). Symmetric:
  // (x, y) to (x + dx, y + dy) is the same test as back, operand for operand.
  template <bool kInside>
  bool Connected(int x, int y, int dx, int dy) const {
    const double p = Read<kInside>(x, y), q = Read<kInside>(x + dx, y + dy);
    if (!std::isfinite(p) || !std::isfinite(q)) return false;
    if (ids && ids[y * W + x] != ids[(y + dy) * W + x + dx]) return false;
    if (std::fabs(q - p) < threshold) return true;
    if (!surface) return false;
    // A plane's inverse depth is linear across the image: each sample extrapolated from the two
    // on its other side must land within the threshold, from both sides (a one-sample ramp
    // across a step does not pass for a surface).
    auto extrapolated = [](double a, double b) {  // the depth after b on the line through a, b
      const double inv = 2.0 / b - 1.0 / a;
      return inv > 0 ? 1.0 / inv : static_cast<double>(kBackgroundDepth);
    };
    const double before = Read<kInside>(x - dx, y - dy),
                 after = Read<kInside>(x + 2 * dx, y + 2 * dy);
    return std::isfinite(before) && std::isfinite(after) &&
           std::fabs(q - extrapolated(before, p)) < threshold &&
           std::fabs(p - extrapolated(after, q)) < threshold;
  }
  // Every sample's links to its neighbours (kNeighbourX/Y order): bits 0-3 tested, bits 4-7
  // (the opposite directions) the neighbour's bit 0-3, each pair tested once.
  std::vector<uint8_t> All() const {
    std::vector<uint8_t> forward(static_cast<size_t>(W) * H), links(forward.size());
    tbb::parallel_for(0, H, [&](int y) {
      const bool innerRow = y >= 2 && y < H - 2;  // the tests read up to 2 samples away
      for (int x = 0; x < W; ++x) {
        const bool inside = innerRow && x >= 2 && x < W - 2;
        uint8_t bits = 0;
        for (int k = 0; k < 4; ++k) {
          const int dx = kNeighbourX[k], dy = kNeighbourY[k];
          if (inside ? Connected<true>(x, y, dx, dy) : Connected<false>(x, y, dx, dy))
            bits |= 1u << k;
        }
        forward[static_cast<size_t>(y) * W + x] = bits;
      }
    });
    tbb::parallel_for(0, H, [&](int y) {
      for (int x = 0; x < W; ++x) {
        const size_t i = static_cast<size_t>(y) * W + x;
        uint8_t bits = forward[i];
        for (int k = 4; k < 8; ++k) {
          const int nx = x + kNeighbourX[k], ny = y + kNeighbourY[k];
          if (nx >= 0 && nx < W && ny >= 0 && ny < H &&
              (forward[static_cast<size_t>(ny) * W + nx] >> (k - 4) & 1))
            bits |= 1u << k;
        }
        links[i] = bits;
      }
    });
    return links;
  }
};

}  // namespace

void ImageBasedRenderer::BuildPlanes(const Frame& iframe) {
  const int W = iframe.width(), H = iframe.height();
  const double threshold = settings_.concavityThreshold;
  const float* depth = iframe.depth.data();
  const SampleLinks sample{
      depth, ObjectIds(iframe), W, H, threshold, settings_.connectivity == Connectivity::kSurface};
  auto frontAt = [&](int x, int y) {  // the front plane, or the depth where there is none
    const double d = sample.At(x, y);
    return iframe.front.empty() || !std::isfinite(d) ? d
                                                     : static_cast<double>(iframe.front[y * W + x]);
  };
  links_ = sample.All();
  invDepth_.resize(iframe.PixelCount());
  const bool front = settings_.frontRule, guard = settings_.silhouetteGuard;
  invGuard_.assign(guard ? iframe.PixelCount() : 0, 0.0f);
  invFront_.assign(front ? iframe.PixelCount() : 0, 0.0f);
  if (!guard && !front) {  // the neighbours' planes are not read (the video coding's warp)
    tbb::parallel_for(0, H, [&](int y) {
      for (size_t i = static_cast<size_t>(y) * W, end = i + W; i < end; ++i)
        invDepth_[i] = std::isfinite(depth[i]) ? 1.0f / depth[i] : 0.0f;
    });
    return;
  }
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      const double d = depth[i];
      // Guard depth: a sample only tells what lies on the ray through its pixel's centre. Next
      // to a nearer neighbour it is not connected to (a silhouette against the background, or
      // an occluding edge), the nearer surface may reach into this pixel between the centres,
      // so a walk that gets behind that neighbour's depth here is only a possible hit.
      double nearest = kBackgroundDepth, nearestFront = kBackgroundDepth;
      bool edge = false;  // next to a farther unconnected neighbour, the background or the border
      for (int k = 0; k < 8; ++k) {
        if (links_[i] >> k & 1) continue;
        const int nx = x + kNeighbourX[k], ny = y + kNeighbourY[k];
        const double n = sample.At(nx, ny);
        if (n < d) {
          nearest = std::min(nearest, n);
          nearestFront = std::min(nearestFront, frontAt(nx, ny));
        }
        if (!(n < d)) edge = true;  // the image border too: beyond it is unknown
      }
      // Inverse depths in float: both sides compute them identically from the same I-frame.
      invDepth_[i] = std::isfinite(depth[i]) ? 1.0f / depth[i] : 0.0f;
      if (guard && std::isfinite(nearest)) invGuard_[i] = 1.0f / static_cast<float>(nearest);
      if (front) {
        // Where a passing ray must stay in front to be a miss: the sample's own front, one
        // threshold nearer beside a discontinuity, and a nearer unconnected neighbour's front
        // one threshold nearer (its matter may reach into this pixel between the centres).
        double near = edge ? frontAt(x, y) - threshold : frontAt(x, y);
        near = std::min(near, nearestFront - threshold);
        if (std::isfinite(near))
          invFront_[i] = static_cast<float>(1.0 / std::max(nearDepth_, near));
      }
    }
  });
}

namespace {

// Clips the ray eye + t dir (t > 0) to an axis-aligned box; false when it misses.
bool ClipToBox(Vec3 eye, Vec3 dir, const Box3& box, double* t0, double* t1) {
  double a = 0.0, b = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (dir[i] == 0.0) {
      if (eye[i] < box.lo[i] || eye[i] > box.hi[i]) return false;
      continue;
    }
    double inv = 1.0 / dir[i];
    double ta = (box.lo[i] - eye[i]) * inv, tb = (box.hi[i] - eye[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    a = std::max(a, ta);
    b = std::min(b, tb);
  }
  *t0 = a;
  *t1 = b;
  return a < b;
}

// Liang-Barsky clip of the 2D segment p0 + s (p1 - p0), s in [s0, s1], to [0, w] x [0, h].
bool ClipToImage(double x0, double y0, double x1, double y1, double w, double h, double* s0,
                 double* s1) {
  // A projection that overflowed says nothing about the image (an unseen part).
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1))
    return false;
  double dx = x1 - x0, dy = y1 - y0;
  double p[4] = {-dx, dx, -dy, dy};
  double q[4] = {x0, w - x0, y0, h - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0) return false;
      continue;
    }
    double r = q[i] / p[i];
    if (p[i] < 0) {
      if (r > *s1) return false;
      if (r > *s0) *s0 = r;
    } else {
      if (r < *s0) return false;
      if (r < *s1) *s1 = r;
    }
  }
  return *s0 <= *s1;
}

uint8_t Lerp8(uint8_t a, uint8_t b, double t) {
  double v = a + t * (static_cast<double>(b) - a);
  return static_cast<uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));
}

}  // namespace

ImageBasedRenderer::Result ImageBasedRenderer::Possible(double hint, PossibleHitRule rule) {
  return {PixelClass::kPossibleHit, {0, 0, 0, 0}, kBackgroundDepth, static_cast<float>(hint), rule};
}

template <typename TargetDepth>
ImageBasedRenderer::Result ImageBasedRenderer::InterpolateHit(int pixel, double qx, double qy,
                                                              TargetDepth targetDepth) const {
  const Camera& ref = iframe_.camera;
  const int W = ref.width(), H = ref.height();
  // The four sample centres around (qx, qy); a neighbour not connected to the hit pixel (a
  // depth gap over the threshold, background, or outside the image) is replaced by it.
  const double fx = qx - 0.5, fy = qy - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double wx = std::clamp(fx - x0, 0.0, 1.0), wy = std::clamp(fy - y0, 0.0, 1.0);
  double r = 0, g = 0, b = 0, a = 0, depth = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const double w = (i ? wx : 1 - wx) * (j ? wy : 1 - wy);
      const int x = x0 + i, y = y0 + j;
      const int dx = x - pixel % W, dy = y - pixel / W;
      int n = (x >= 0 && x < W && y >= 0 && y < H) ? y * W + x : pixel;
      if (n != pixel && !Connected(pixel, dx, dy)) n = pixel;
      const Rgba8 c = iframe_.color[n];
      r += w * c.r;
      g += w * c.g;
      b += w * c.b;
      a += w * c.a;
      depth += w * iframe_.depth[n];
    }
  auto to8 = [](double v) { return static_cast<uint8_t>(std::clamp(v + 0.5, 0.0, 255.0)); };
  Result hit;
  hit.cls = PixelClass::kDefiniteHit;
  hit.color = {to8(r), to8(g), to8(b), to8(a)};
  hit.depth = static_cast<float>(targetDepth(depth));
  hit.hint = 0.0f;
  return hit;
}

// The part of a target ray R_I walks: its projection into the I-frame from screen parameter
// s0 to s1, with the ray's inverse reference depth linear in s.
struct ImageBasedRenderer::Segment {
  double xa, ya, lx, ly;  // screen point at s = 0 and the line's direction
  double s0, s1;
  double invZa, dInv;  // 1 / reference depth at s = 0, and its change per unit s
  double zE, zD, ta;   // reference depth along the ray is zE + t zD; ta: t at s = 0
  bool farEndSeen, farEndInImage;
  double InvDepthAt(double s) const { return invZa + s * dInv; }
  // Target depth t of the ray point whose reference depth is z.
  double TargetDepth(double z) const { return zD != 0.0 ? (z - zE) / zD : ta; }
};

// What every ray of one target camera shares: its eye, the eye's reference depth, and
// Camera::RayDirection's terms per column (with forward() added; by component, padded to a
// multiple of kRayPadding for ProjectRow) and per row, so that Direction(x, y) is
// RayDirection(x + 0.5, y + 0.5) bit for bit.
struct ImageBasedRenderer::TargetRays {
  Vec3 eye;
  double zE;  // reference depth of the target eye
  size_t padded;
  std::vector<double> column[3];
  std::vector<Vec3> row;
  RayProjection shared{};
  TargetRays(const Camera& target, const Camera& ref, const Box3& box, double nearDepth)
      : eye(target.eye()), zE(Dot(target.eye() - ref.eye(), ref.forward())) {
    const int w = target.width();
    padded = (static_cast<size_t>(w) + kRayPadding - 1) / kRayPadding * kRayPadding;
    for (auto& c : column) c.resize(padded);
    for (size_t x = 0; x < padded; ++x) {
      const Vec3 c = target.forward() + target.RayOffsetX(std::min<int>(x, w - 1) + 0.5);
      for (int i = 0; i < 3; ++i) column[i][x] = c[i];
    }
    row.resize(static_cast<size_t>(target.height()));
    for (int y = 0; y < target.height(); ++y) row[y] = target.RayOffsetY(y + 0.5);
    for (int i = 0; i < 3; ++i) {
      shared.column[i] = column[i].data();
      shared.eye[i] = eye[i], shared.lo[i] = box.lo[i], shared.hi[i] = box.hi[i];
      shared.refEye[i] = ref.eye()[i], shared.refForward[i] = ref.forward()[i];
      shared.refRight[i] = ref.right()[i], shared.refUp[i] = ref.up()[i];
    }
    shared.zE = zE;
    shared.tanHalfFovX = ref.tanHalfFovX(), shared.tanHalfFovY = ref.tanHalfFovY();
    shared.refWidth = ref.width(), shared.refHeight = ref.height();
    shared.nearDepth = nearDepth;
  }
  Vec3 Direction(int x, int y) const {
    return Vec3{column[0][x], column[1][x], column[2][x]} + row[y];
  }
  RayProjection Row(int y) const {
    RayProjection p = shared;
    for (int i = 0; i < 3; ++i) p.row[i] = row[y][i];
    return p;
  }
};

// Steps 1-3 (docs/prediction.md): clip the ray, project it. False with `*out` set when the pixel
// is decided before any walk (a definite miss, or an unseen first part).
bool ImageBasedRenderer::ProjectRay(const TargetRays& rays, int x, int y, Segment* seg,
                                    Result* out) const {
  const Camera& ref = iframe_.camera;
  *out = {PixelClass::kDefiniteMiss, settings_.background, kBackgroundDepth, 0.0f};
  // 1. The target ray, clipped to the scene's bounding volume. t is target camera depth.
  const Vec3 e = rays.eye;
  const Vec3 d = rays.Direction(x, y);
  double tA, tB;
  if (!ClipToBox(e, d, bounds_, &tA, &tB)) return false;  // never enters the scene
  // 2. Clip to the front of the reference camera: its depth along the ray is affine in t.
  const Vec3 f = ref.forward();
  const double zE = rays.zE, zD = Dot(d, f);
  double ta = tA, tb = tB;
  if (zD > 0) {
    ta = std::max(ta, (nearDepth_ - zE) / zD);
  } else if (zD < 0) {
    tb = std::min(tb, (nearDepth_ - zE) / zD);
  } else if (zE <= nearDepth_) {
    ta = tb + 1;  // parallel to the near plane and behind it
  }
  *out = {PixelClass::kPossibleHit,
          {0, 0, 0, 0},
          kBackgroundDepth,
          static_cast<float>(tA),
          PossibleHitRule::kUnseenStart};
  // A part of the ray in the scene that lies behind the reference camera comes first: unseen.
  if (ta > tA || !(ta < tb)) return false;
  // 3. Project the segment's ends into the I-frame. 1/z interpolates linearly in screen space.
  //    A segment that starts outside the image has an unseen first part: a possible hit.
  double xa, ya, xb, yb;
  if (!ref.Project(e + ta * d, &xa, &ya) || !ref.Project(e + tb * d, &xb, &yb)) return false;
  double s0 = 0.0, s1 = 1.0;
  if (!ClipToImage(xa, ya, xb, yb, ref.width(), ref.height(), &s0, &s1)) return false;
  if (s0 > 0.0) return false;  // starts outside the image: its first part is unseen
  const double invZa = 1.0 / (zE + ta * zD), invZb = 1.0 / (zE + tb * zD);
  *seg = {xa, ya, xb - xa, yb - ya, s0, s1, invZa, invZb - invZa, zE, zD, ta, tb >= tB, s1 >= 1.0};
  return true;
}

ImageBasedRenderer::Result ImageBasedRenderer::PredictPixel(const TargetRays& rays, int x, int y,
                                                            uint64_t* steps) const {
  Segment seg;
  Result decided;
  if (!ProjectRay(rays, x, y, &seg, &decided)) return decided;
  return Walk(seg, steps);
}

ImageBasedRenderer::Result ImageBasedRenderer::PredictProjected(const ProjectedRow& row, size_t x,
                                                                double zE, uint64_t* steps) const {
  const double decision = row.decision[x];  // a ProjectedRow::Decision, as a double
  if (decision == static_cast<double>(ProjectedRow::kMiss))
    return {PixelClass::kDefiniteMiss, settings_.background, kBackgroundDepth, 0.0f};
  if (decision == static_cast<double>(ProjectedRow::kUnseenStart))
    return Possible(row.tA[x], PossibleHitRule::kUnseenStart);
  const double xa = row.xa[x], ya = row.ya[x], s1 = row.s1[x], invZa = row.invZa[x];
  const Segment seg{xa,        ya,        row.xb[x] - xa, row.yb[x] - ya,
                    row.s0[x], s1,        invZa,          row.invZb[x] - invZa,
                    zE,        row.zD[x], row.ta[x],      row.tb[x] >= row.tB[x],
                    s1 >= 1.0};
  return Walk(seg, steps);
}

ImageBasedRenderer::Result ImageBasedRenderer::CrossBorder(const Segment& seg, int prevPixel,
                                                           int pixel, double invIn) const {
  Result possible{PixelClass::kPossibleHit, {0, 0, 0, 0}, kBackgroundDepth, 0.0f};
  const double zIn = 1.0 / invIn;
  possible.hint = static_cast<float>(seg.TargetDepth(zIn));
  if (prevPixel < 0) {  // behind a surface it was never in front of
    possible.rule = PossibleHitRule::kBehindFirst;
    return possible;
  }
  const int W = iframe_.width();
  if (!Connected(prevPixel, pixel % W - prevPixel % W, pixel / W - prevPixel / W)) {
    // Crossing between unconnected samples: the surface between them is unknown.
    possible.rule = PossibleHitRule::kUnconnected;
    return possible;
  }
  // Definite hit on the border of two connected samples: interpolate where the ray meets the
  // surface linearly joining them.
  const double stored = iframe_.depth[pixel], prevStored = iframe_.depth[prevPixel];
  const double g0 = prevStored - zIn, g1 = stored - zIn;  // g0 > 0 >= g1
  const double alpha = g0 > g1 ? g0 / (g0 - g1) : 1.0;
  const Rgba8 c0 = iframe_.color[prevPixel], c1 = iframe_.color[pixel];
  Result hit;
  hit.cls = PixelClass::kDefiniteHit;
  hit.color = {Lerp8(c0.r, c1.r, alpha), Lerp8(c0.g, c1.g, alpha), Lerp8(c0.b, c1.b, alpha),
               Lerp8(c0.a, c1.a, alpha)};
  hit.depth = static_cast<float>(seg.TargetDepth(prevStored + alpha * (stored - prevStored)));
  hit.hint = 0.0f;
  return hit;
}

// The 2D DDA along a segment's projected line (4-connected, from the near end): the pixel it
// is in, the parameter s where the line crosses the next pixel border along x and along y
// (computed afresh from the border's coordinate at every step: no accumulated error), and where
// it entered the pixel.
struct ImageBasedRenderer::Dda {
  const Segment& seg;
  int W, H, stepX, stepY;
  double invLx, invLy;
  int ix, iy;
  double nextX, nextY;
  int prevPixel = -1;
  double sIn, invIn;

  Dda(const Segment& s, int w, int h)
      : seg(s),
        W(w),
        H(h),
        stepX(s.lx > 0 ? 1 : (s.lx < 0 ? -1 : 0)),
        stepY(s.ly > 0 ? 1 : (s.ly < 0 ? -1 : 0)),
        invLx(stepX ? 1.0 / s.lx : 0.0),
        invLy(stepY ? 1.0 / s.ly : 0.0),
        ix(std::clamp(static_cast<int>(std::floor(s.xa + s.s0 * s.lx)), 0, w - 1)),
        iy(std::clamp(static_cast<int>(std::floor(s.ya + s.s0 * s.ly)), 0, h - 1)),
        nextX(BorderX(ix)),
        nextY(BorderY(iy)),
        sIn(s.s0),
        invIn(s.InvDepthAt(s.s0)) {}
  double BorderX(int cx) const {
    return stepX == 0 ? 2.0 : ((stepX > 0 ? cx + 1.0 : static_cast<double>(cx)) - seg.xa) * invLx;
  }
  double BorderY(int cy) const {
    return stepY == 0 ? 2.0 : ((stepY > 0 ? cy + 1.0 : static_cast<double>(cy)) - seg.ya) * invLy;
  }
  // Leaves pixel (ix, iy) at s = sOut across the nearer border (x first on a tie); false when
  // that is the image border.
  bool Step(double sOut, double invOut) {
    prevPixel = iy * W + ix;
    sIn = sOut;
    invIn = invOut;
    if (nextX <= nextY) {
      ix += stepX;
      nextX = BorderX(ix);
    } else {
      iy += stepY;
      nextY = BorderY(iy);
    }
    return ix >= 0 && ix < W && iy >= 0 && iy < H;
  }
};

// The largest pyramid block around the DDA's pixel whose every sample the line passes in front
// of (its inverse depth above the block's maximum from where it is to where it leaves the block
// or ends: 1 / depth is linear in s, and its rounded evaluation monotonic) is passed in one go:
// the DDA moves to the pixel after the block with the state the pixel-by-pixel walk reaches
// there (the row or column where it leaves found from the same border formulas). kEnd: the
// segment ends inside the block or the next pixel is outside the image.
ImageBasedRenderer::Skip ImageBasedRenderer::SkipFreeBlock(Dda* d) const {
  // A block that can be skipped lies in front of the ray's whole way through it; so does every
  // smaller block around the pixel (a part of that way, a maximum no larger): try them smallest
  // first and stop at the first that cannot.
  int xLast = 0, yLast = 0;
  double sx = 0, sy = 0;
  bool any = false;
  for (int l = 0; l < kLevels; ++l) {
    const int shift = kBlockShift[l], bx = d->ix >> shift, by = d->iy >> shift;
    const int x0 = bx << shift, y0 = by << shift;
    const int xl = d->stepX > 0 ? std::min(d->W, x0 + (1 << shift)) - 1 : x0;
    const int yl = d->stepY > 0 ? std::min(d->H, y0 + (1 << shift)) - 1 : y0;
    const double bsx = d->BorderX(xl), bsy = d->BorderY(yl);
    const double sEnd = std::min({bsx, bsy, d->seg.s1});
    const double rayMin = std::min(d->invIn, d->seg.InvDepthAt(sEnd));
    if (!(rayMin > blockMax_[l][static_cast<size_t>(by) * blocksX_[l] + bx])) break;
    xLast = xl, yLast = yl, sx = bsx, sy = bsy, any = true;
    if (std::min(bsx, bsy) >= d->seg.s1) return Skip::kEnd;  // ends inside: no larger block
  }
  if (!any) return Skip::kNone;
  const double sLeave = std::min(sx, sy);
  int x = d->ix, y = d->iy;
  if (sx <= sy) {  // leaves across the x border; the y borders before it are crossed first
    while (y != yLast && d->BorderY(y) < sx) y += d->stepY;
    x = xLast;
    d->nextY = d->BorderY(y);
    d->nextX = sx;
  } else {  // across the y border; x borders at or before it come first (ties go to x)
    while (x != xLast && d->BorderX(x) <= sy) x += d->stepX;
    y = yLast;
    d->nextX = d->BorderX(x);
    d->nextY = sy;
  }
  d->ix = x, d->iy = y;
  return d->Step(sLeave, d->seg.InvDepthAt(sLeave)) ? Skip::kSkipped : Skip::kEnd;
}

// Step 4: walk the pixels whose areas the projected line crosses (Dda), from the near end. The
// ray's reference depth is monotonic along the line, so comparing it with the stored depth
// where the line enters and where it leaves each pixel finds every pixel the ray passes behind.
// Comparisons use inverse depth, which is linear in s: no division per step (1/z <= 1/D is
// z >= D for positive depths; background has 1/D = 0).
ImageBasedRenderer::Result ImageBasedRenderer::Walk(const Segment& seg, uint64_t* steps) const {
  const int W = iframe_.width();
  Dda d(seg, W, iframe_.height());
  const double xa = seg.xa, ya = seg.ya, lx = seg.lx, ly = seg.ly, s1 = seg.s1;
  const int64_t maxSteps = static_cast<int64_t>(W) + iframe_.height() + 4;
  bool reachedEnd = false, touchedFront = false;
  const float* invFront = invFront_.empty() ? nullptr : invFront_.data();
  const bool skip = !blockMax_[0].empty();
  int tested = -1;  // the smallest block a skip was last tried from
  for (int64_t step = 0; step < maxSteps; ++step) {
    ++*steps;
    const int block = (d.iy >> kBlockShift[0]) * blocksX_[0] + (d.ix >> kBlockShift[0]);
    if (skip && block != tested) {
      tested = block;
      const Skip s = SkipFreeBlock(&d);
      if (s == Skip::kEnd) {
        reachedEnd = true;
        break;
      }
      if (s == Skip::kSkipped) continue;
    }
    const int pixel = d.iy * W + d.ix;
    const double sIn = d.sIn, invIn = d.invIn;
    const double sOut = std::min({d.nextX, d.nextY, s1});
    const double invOut = seg.InvDepthAt(sOut);
    const double invStored = invDepth_[pixel];
    if (invFront && std::min(invIn, invOut) <= invFront[pixel]) touchedFront = true;
    const double invGuard = settings_.silhouetteGuard ? invGuard_[pixel] : 0.0;
    if (invGuard > 0 && std::min(invIn, invOut) <= invGuard) {
      // Behind a nearer neighbour's depth off this pixel's centre (a walk that stays on the
      // centre, as for a camera that did not move, knows exactly what is there).
      const double cx = d.ix + 0.5, cy = d.iy + 0.5;
      auto offCentre = [&](double sv) {
        return std::fabs(xa + sv * lx - cx) > 1e-3 || std::fabs(ya + sv * ly - cy) > 1e-3;
      };
      if (offCentre(sIn) || offCentre(sOut))
        return Possible(seg.TargetDepth(1.0 / std::max(invIn, invGuard)), PossibleHitRule::kGuard);
    }
    // Behind this pixel's surface where the line enters it.
    if (invIn <= invStored) return CrossBorder(seg, d.prevPixel, pixel, invIn);
    if (invOut <= invStored) {
      // Definite hit inside this pixel: the ray meets its surface sample. Colour and depth are
      // interpolated bilinearly at the crossing point from the neighbours connected to it.
      const double sHit = seg.dInv != 0 ? (invStored - seg.invZa) / seg.dInv : sIn;
      return InterpolateHit(pixel, xa + sHit * lx, ya + sHit * ly,
                            [&](double z) { return seg.TargetDepth(z); });
    }
    reachedEnd = sOut >= s1 || !d.Step(sOut, invOut);  // the segment's end or the image border
    if (reachedEnd) break;
  }
  return WalkEnd(seg, reachedEnd, touchedFront);
}

// The walk passed in front of every sample: a miss where it saw the whole segment, unless it went
// through the faint matter in front of a sample's depth (the front rule); else a possible hit.
ImageBasedRenderer::Result ImageBasedRenderer::WalkEnd(const Segment& seg, bool reachedEnd,
                                                       bool touchedFront) const {
  const double endHint = seg.TargetDepth(1.0 / seg.InvDepthAt(seg.s1));
  if (reachedEnd && seg.farEndSeen && seg.farEndInImage)
    return touchedFront
               ? Possible(endHint, PossibleHitRule::kFront)
               : Result{PixelClass::kDefiniteMiss, settings_.background, kBackgroundDepth, 0.0f};
  // It leaves the image, or meets the reference near plane, while still inside the scene.
  return Possible(endHint, PossibleHitRule::kLeavesImage);
}

void ImageBasedRenderer::Extract(ExtractedImage* out, PredictionStats* stats) const {
  const Camera& target = out->frame.camera;
  const int W = target.width();
  const TargetRays rays(target, iframe_.camera, bounds_, nearDepth_);
  const bool lanes = settings_.vectorProjection;
  tbb::parallel_for(tbb::blocked_range<int>(0, target.height(), 4),
                    [&](const tbb::blocked_range<int>& rows) {
                      uint64_t steps = 0, counts[3] = {0, 0, 0};
                      uint64_t byRule[static_cast<int>(PossibleHitRule::kCount)] = {};
                      ProjectedRow projected;
                      for (int y = rows.begin(); y != rows.end(); ++y) {
                        if (lanes) ProjectRow(rays.Row(y), rays.padded, &projected);
                        for (int x = 0; x < W; ++x) {
                          const size_t i = static_cast<size_t>(y) * W + x;
                          Result r = lanes ? PredictProjected(projected, x, rays.zE, &steps)
                                           : PredictPixel(rays, x, y, &steps);
                          out->classes[i] = r.cls;
                          out->frame.color[i] = r.color;
                          out->frame.depth[i] = r.depth;
                          out->hints[i] = r.hint;
                          out->rules[i] = r.rule;
                          ++counts[static_cast<int>(r.cls)];
                          ++byRule[static_cast<int>(r.rule)];
                        }
                      }
                      if (stats) {
                        for (int c = 0; c < 3; ++c) stats->pixels[c] += counts[c];
                        for (int c = 1; c < static_cast<int>(PossibleHitRule::kCount); ++c)
                          stats->possibleByRule[c] += byRule[c];
                        stats->walkSteps += steps;
                      }
                    });
}

void ImageBasedRenderer::Refine(ExtractedImage* out, PredictionStats* stats) const {
  const Camera& target = out->frame.camera;
  const int W = target.width();
  const TargetRays rays(target, iframe_.camera, bounds_, nearDepth_);
  tbb::parallel_for(tbb::blocked_range<int>(0, target.height(), 4),
                    [&](const tbb::blocked_range<int>& rows) {
                      uint64_t steps = 0;
                      for (int y = rows.begin(); y != rows.end(); ++y)
                        for (int x = 0; x < W; ++x) {
                          const size_t i = static_cast<size_t>(y) * W + x;
                          if (out->classes[i] != PixelClass::kPossibleHit) continue;
                          Result r = PredictPixel(rays, x, y, &steps);
                          if (r.cls == PixelClass::kPossibleHit) continue;
                          out->classes[i] = r.cls;
                          out->frame.color[i] = r.color;
                          out->frame.depth[i] = r.depth;
                          out->hints[i] = r.hint;
                          out->rules[i] = PossibleHitRule::kNone;
                        }
                      if (stats) stats->walkSteps += steps;
                    });
}

}  // namespace ibr
