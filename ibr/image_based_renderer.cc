#include "ibr/image_based_renderer.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace ibr {

ImageBasedRenderer::ImageBasedRenderer(const Frame& iframe, const Box3& bounds,
                                       const PredictionSettings& settings)
    : iframe_(iframe), bounds_(bounds), settings_(settings) {
  // Points closer than this to the reference camera are treated as unseen by it.
  nearDepth_ = std::max(1e-6, 1e-4 * bounds.Radius());
  // Guard depths: a sample only tells what lies on the ray through its pixel's centre. Next to a
  // nearer neighbour (a silhouette against the background, or an occluding edge, by more than
  // the concavity threshold) the nearer surface may reach into this pixel between the centres,
  // so a walk that gets behind that neighbour's depth here is only a possible hit.
  const int W = iframe.width(), H = iframe.height();
  invDepth_.resize(iframe.PixelCount());
  invGuard_.assign(iframe.PixelCount(), 0.0f);
  tbb::parallel_for(0, H, [&](int y) {
    for (int x = 0; x < W; ++x) {
      const size_t i = static_cast<size_t>(y) * W + x;
      float nearest = iframe.depth[i];
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int nx = x + dx, ny = y + dy;
          if (nx >= 0 && nx < W && ny >= 0 && ny < H)
            nearest = std::min(nearest, iframe.depth[static_cast<size_t>(ny) * W + nx]);
        }
      // Inverse depths in float: both sides compute them identically from the same I-frame.
      invDepth_[i] = std::isfinite(iframe.depth[i]) ? 1.0f / iframe.depth[i] : 0.0f;
      if (!(static_cast<double>(iframe.depth[i]) - nearest < settings.concavityThreshold))
        invGuard_[i] = 1.0f / nearest;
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

template <typename TargetDepth>
ImageBasedRenderer::Result ImageBasedRenderer::InterpolateHit(int pixel, double qx, double qy,
                                                              double threshold,
                                                              TargetDepth targetDepth) const {
  const Camera& ref = iframe_.camera;
  const int W = ref.width(), H = ref.height();
  const double center = iframe_.depth[pixel];
  // The four sample centres around (qx, qy); a neighbour not connected to the hit pixel (a
  // depth gap over the threshold, background, or outside the image) is replaced by it.
  const double fx = qx - 0.5, fy = qy - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double wx = std::clamp(fx - x0, 0.0, 1.0), wy = std::clamp(fy - y0, 0.0, 1.0);
  double r = 0, g = 0, b = 0, a = 0, depth = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const double w = (i ? wx : 1 - wx) * (j ? wy : 1 - wy);
      int x = x0 + i, y = y0 + j;
      int n = (x >= 0 && x < W && y >= 0 && y < H) ? y * W + x : pixel;
      if (n != pixel && !(std::fabs(iframe_.depth[n] - center) < threshold)) n = pixel;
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

ImageBasedRenderer::Result ImageBasedRenderer::PredictPixel(const Camera& target, int x, int y,
                                                            uint64_t* steps) const {
  const Camera& ref = iframe_.camera;
  const int W = ref.width(), H = ref.height();
  Result miss{PixelClass::kDefiniteMiss, settings_.background, kBackgroundDepth, 0.0f};

  // 1. The target ray, clipped to the scene's bounding volume. t is target camera depth.
  const Vec3 e = target.eye();
  const Vec3 d = target.RayDirection(x + 0.5, y + 0.5);
  double tA, tB;
  if (!ClipToBox(e, d, bounds_, &tA, &tB)) return miss;  // never enters the scene

  // 2. Clip to the front of the reference camera: its depth along the ray is affine in t.
  const Vec3 f = ref.forward();
  const double zE = Dot(e - ref.eye(), f), zD = Dot(d, f);
  double ta = tA, tb = tB;
  if (zD > 0) {
    ta = std::max(ta, (nearDepth_ - zE) / zD);
  } else if (zD < 0) {
    tb = std::min(tb, (nearDepth_ - zE) / zD);
  } else if (zE <= nearDepth_) {
    ta = tb + 1;  // parallel to the near plane and behind it
  }
  const float startHint = static_cast<float>(tA);
  Result possible{PixelClass::kPossibleHit, {0, 0, 0, 0}, kBackgroundDepth, startHint};
  // A part of the ray in the scene that lies behind the reference camera comes first: unseen.
  if (ta > tA || !(ta < tb)) return possible;
  const bool farEndSeen = tb >= tB;  // the visible segment reaches the bounding volume's exit

  // 3. Project the segment's ends into the I-frame. 1/z interpolates linearly in screen space.
  //    A segment that starts outside the image has an unseen first part: a possible hit.
  double xa, ya, xb, yb;
  const Vec3 pa = e + ta * d, pb = e + tb * d;
  if (!ref.Project(pa, &xa, &ya) || !ref.Project(pb, &xb, &yb)) return possible;
  const double za = zE + ta * zD, zb = zE + tb * zD;
  double s0 = 0.0, s1 = 1.0;
  if (!ClipToImage(xa, ya, xb, yb, W, H, &s0, &s1)) return possible;  // never inside the image
  if (s0 > 0.0) return possible;  // starts outside the image: its first part is unseen
  const bool farEndInImage = s1 >= 1.0;

  // Ray depth seen from the reference camera at screen parameter s.
  const double invZa = 1.0 / za, invZb = 1.0 / zb;
  auto rayDepth = [&](double s) { return 1.0 / (invZa + s * (invZb - invZa)); };
  // Target depth t of the ray point whose reference depth is z.
  auto targetDepth = [&](double z) { return zD != 0.0 ? (z - zE) / zD : ta; };

  // 4. Walk the pixels whose areas the projected line crosses (a 2D DDA, 4-connected), from
  // the near end. The ray's reference depth is monotonic along the line, so comparing it with
  // the stored depth where the line enters and where it leaves each pixel finds every pixel
  // the ray passes behind. Comparisons use inverse depth, which is linear in s: no division
  // per step (1/z <= 1/D is z >= D for positive depths; background has 1/D = 0).
  const double threshold = settings_.concavityThreshold;
  const double lx = xb - xa, ly = yb - ya;
  const double dInv = invZb - invZa;
  auto invDepthAt = [&](double s) { return invZa + s * dInv; };
  int ix = std::clamp(static_cast<int>(std::floor(xa + s0 * lx)), 0, W - 1);
  int iy = std::clamp(static_cast<int>(std::floor(ya + s0 * ly)), 0, H - 1);
  const int stepX = lx > 0 ? 1 : (lx < 0 ? -1 : 0);
  const int stepY = ly > 0 ? 1 : (ly < 0 ? -1 : 0);
  const double invLx = stepX ? 1.0 / lx : 0.0, invLy = stepY ? 1.0 / ly : 0.0;
  // Parameter s where the line crosses the next pixel border along x and along y, computed
  // afresh from the border's coordinate at every step (no accumulated error).
  auto borderX = [&](int cx) {
    return stepX == 0 ? 2.0 : ((stepX > 0 ? cx + 1.0 : static_cast<double>(cx)) - xa) * invLx;
  };
  auto borderY = [&](int cy) {
    return stepY == 0 ? 2.0 : ((stepY > 0 ? cy + 1.0 : static_cast<double>(cy)) - ya) * invLy;
  };
  double nextX = borderX(ix), nextY = borderY(iy);
  int prevPixel = -1;
  double sIn = s0, invIn = invDepthAt(s0);
  const int64_t maxSteps = static_cast<int64_t>(W) + H + 4;
  bool reachedEnd = false;
  const float* invStoredPlane = invDepth_.data();
  const float* invGuardPlane = invGuard_.data();
  for (int64_t step = 0; step < maxSteps; ++step) {
    const int pixel = iy * W + ix;
    const double sOut = std::min({nextX, nextY, s1});
    const double invOut = invDepthAt(sOut);
    const double invStored = invStoredPlane[pixel];
    ++*steps;
    const double invGuard = invGuardPlane[pixel];
    if (invGuard > 0 && std::min(invIn, invOut) <= invGuard) {
      // Behind a nearer neighbour's depth off this pixel's centre (a walk that stays on the
      // centre, as for a camera that did not move, knows exactly what is there).
      const double cx = ix + 0.5, cy = iy + 0.5;
      auto offCentre = [&](double sv) {
        return std::fabs(xa + sv * lx - cx) > 1e-3 || std::fabs(ya + sv * ly - cy) > 1e-3;
      };
      if (offCentre(sIn) || offCentre(sOut)) {
        possible.hint = static_cast<float>(targetDepth(1.0 / std::max(invIn, invGuard)));
        return possible;
      }
    }
    if (invIn <= invStored) {
      // Behind this pixel's surface where the line enters it.
      const double zIn = 1.0 / invIn;
      if (prevPixel < 0) {
        // Behind a surface it was never in front of.
        possible.hint = static_cast<float>(targetDepth(zIn));
        return possible;
      }
      const double stored = iframe_.depth[pixel], prevStored = iframe_.depth[prevPixel];
      if (!(std::isfinite(prevStored) && std::fabs(stored - prevStored) < threshold)) {
        // Crossing between unconnected samples: the surface between them is unknown.
        possible.hint = static_cast<float>(targetDepth(zIn));
        return possible;
      }
      // Definite hit on the border of two connected samples: interpolate where the ray meets
      // the surface linearly joining them.
      const double g0 = prevStored - zIn, g1 = stored - zIn;  // g0 > 0 >= g1
      const double alpha = g0 > g1 ? g0 / (g0 - g1) : 1.0;
      const Rgba8 c0 = iframe_.color[prevPixel], c1 = iframe_.color[pixel];
      Result hit;
      hit.cls = PixelClass::kDefiniteHit;
      hit.color = {Lerp8(c0.r, c1.r, alpha), Lerp8(c0.g, c1.g, alpha), Lerp8(c0.b, c1.b, alpha),
                   Lerp8(c0.a, c1.a, alpha)};
      hit.depth = static_cast<float>(targetDepth(prevStored + alpha * (stored - prevStored)));
      hit.hint = 0.0f;
      return hit;
    }
    if (invOut <= invStored) {
      // Definite hit inside this pixel: the ray meets its surface sample. Colour and depth are
      // interpolated bilinearly at the crossing point from the neighbours connected to it.
      const double sHit = dInv != 0 ? (invStored - invZa) / dInv : sIn;
      return InterpolateHit(pixel, xa + sHit * lx, ya + sHit * ly, threshold, targetDepth);
    }
    if (sOut >= s1) {
      reachedEnd = true;
      break;
    }
    prevPixel = pixel;
    sIn = sOut;
    invIn = invOut;
    if (nextX <= nextY) {
      ix += stepX;
      nextX = borderX(ix);
    } else {
      iy += stepY;
      nextY = borderY(iy);
    }
    if (ix < 0 || ix >= W || iy < 0 || iy >= H) {  // reached the image border
      reachedEnd = true;
      break;
    }
  }
  // In front of every sample it passed.
  if (reachedEnd && farEndSeen && farEndInImage) return miss;
  // It leaves the image, or meets the reference near plane, while still inside the scene.
  possible.hint = static_cast<float>(targetDepth(rayDepth(s1)));
  return possible;
}

void ImageBasedRenderer::Extract(ExtractedImage* out, PredictionStats* stats) const {
  const Camera& target = out->frame.camera;
  const int W = target.width();
  tbb::parallel_for(tbb::blocked_range<int>(0, target.height(), 4),
                    [&](const tbb::blocked_range<int>& rows) {
                      uint64_t steps = 0, counts[3] = {0, 0, 0};
                      for (int y = rows.begin(); y != rows.end(); ++y)
                        for (int x = 0; x < W; ++x) {
                          const size_t i = static_cast<size_t>(y) * W + x;
                          Result r = PredictPixel(target, x, y, &steps);
                          out->classes[i] = r.cls;
                          out->frame.color[i] = r.color;
                          out->frame.depth[i] = r.depth;
                          out->hints[i] = r.hint;
                          ++counts[static_cast<int>(r.cls)];
                        }
                      if (stats) {
                        for (int c = 0; c < 3; ++c) stats->pixels[c] += counts[c];
                        stats->walkSteps += steps;
                      }
                    });
}

}  // namespace ibr
