// R_I and the encoder/decoder pair on analytic scenes (issue 3, item 5).
#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/decoder.h"
#include "ibr/encoder.h"
#include "ibr/image_based_renderer.h"
#include "ibr/image_metrics.h"
#include "ibr/path_encoder.h"
#include "ibr/references.h"
#include "scene_util.h"
#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

using ibr::Camera;
using ibr::CameraPose;
using ibr::Frame;
using ibr::PixelClass;
using ibr::Vec3;

vol::TransferFunction Opaque(double threshold) {
  vol::TransferFunction tf;
  tf.opacity = {{threshold - 0.5, 0.0}, {threshold + 0.5, 1.0}};
  tf.color = {{0, 0.2, 0.5, 0.9}, {255, 1.0, 0.8, 0.3}};
  return tf;
}

struct Scene {
  vol::Volume volume;
  std::unique_ptr<vol::RayCaster> caster;
  ibr::Box3 bounds;
  double voxel;
  Scene(vol::Volume v, const vol::TransferFunction& tf, vol::RenderSettings s = {})
      : volume(std::move(v)) {
    caster = vol::RayCaster::Create(volume, tf, s).value();
    bounds = caster->visibleBounds();
    const auto& sp = volume.geometry().spacing;
    voxel = std::min({sp.x, sp.y, sp.z});
  }
  Frame Render(const Camera& cam) const {
    Frame f(cam);
    caster->RenderFrame(&f);
    return f;
  }
  ibr::ExtractedImage Predict(const Frame& iframe, const Camera& target, double threshold,
                              ibr::Connectivity connectivity = ibr::Connectivity::kPaper,
                              bool frontRule = false) const {
    ibr::PredictionSettings ps;
    ps.concavityThreshold = threshold;
    ps.connectivity = connectivity;
    ps.frontRule = frontRule;
    ps.background = caster->background();
    ibr::ImageBasedRenderer ri(iframe, bounds, ps);
    ibr::ExtractedImage out(target);
    ri.Extract(&out);
    return out;
  }
};

vol::Volume Sphere(int n = 64) {
  vol::PhantomSpec spec;
  spec.dims = {n, n, n};
  return vol::MakePhantom(spec).value();
}

vol::Volume Head(int n = 64) { return HeadPhantom(n); }

int Count(const ibr::ExtractedImage& e, PixelClass c) {
  int n = 0;
  for (PixelClass k : e.classes) n += k == c;
  return n;
}

TEST(Prediction, CameraThatDoesNotMoveGivesNoResidualAndTheIFrameItself) {
  for (bool head : {false, true}) {
    Scene scene(head ? Head() : Sphere(),
                head ? vol::PresetTransferFunction("ct-skin").value() : Opaque(127.5));
    Camera cam =
        LookAt(scene.bounds.Center() + Vec3(60, -250, 40), scene.bounds.Center(), 96, 80, 40);
    Frame iframe = scene.Render(cam);
    auto e = scene.Predict(iframe, cam, scene.voxel);
    EXPECT_EQ(Count(e, PixelClass::kPossibleHit), 0) << head;
    for (size_t i = 0; i < iframe.PixelCount(); ++i) {
      ASSERT_EQ(e.frame.color[i].r, iframe.color[i].r) << i;
      ASSERT_EQ(e.frame.color[i].g, iframe.color[i].g) << i;
      ASSERT_EQ(e.frame.color[i].b, iframe.color[i].b) << i;
    }
  }
}

TEST(Prediction, PlaneUnderSmallTranslationGivesOnlyDefiniteHits) {
  // A wide slab seen face-on from +z: its top surface at z = +2 mm fills the view.
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kSlab;
  spec.dims = {300, 300, 8};
  Scene scene(vol::MakePhantom(spec).value(), Opaque(50));
  Camera ref = LookAt({0, 0, 60}, {0, 0, 0}, 64, 64, 30, {0, 1, 0});
  // Dolly in 1.5 mm and slide 0.2 mm: the target's view stays inside the I-frame's.
  Camera target = LookAt({0.2, 0.1, 58.5}, {0.2, 0.1, 0}, 64, 64, 30, {0, 1, 0});
  auto e = scene.Predict(scene.Render(ref), target, scene.voxel);
  EXPECT_EQ(Count(e, PixelClass::kDefiniteHit), 64 * 64)
      << Count(e, PixelClass::kPossibleHit) << " possible, " << Count(e, PixelClass::kDefiniteMiss)
      << " misses";
  // Interpolated depth equals the plane's within the renderer's half step.
  Frame truth = scene.Render(target);
  for (size_t i = 0; i < truth.PixelCount(); ++i)
    ASSERT_NEAR(e.frame.depth[i], truth.depth[i], 0.55);
}

// An id boundary (issue 17): the slab's top seen face-on, its left and right halves two objects
// at the same depth. With object ids in the rules, the walk never joins the two: a ray crossing
// between the halves is a possible hit; without them (and on a volume-only I-frame) it is a
// definite hit, as before.
TEST(Prediction, AnObjectIdBoundaryIsAPossibleHitEvenAtEqualDepth) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kSlab;
  spec.dims = {300, 300, 8};
  Scene scene(vol::MakePhantom(spec).value(), Opaque(50));
  Camera ref = LookAt({0, 0, 60}, {0, 0, 0}, 64, 64, 30, {0, 1, 0});
  Camera target = LookAt({0.2, 0.1, 58.5}, {0.2, 0.1, 0}, 64, 64, 30, {0, 1, 0});
  Frame iframe = scene.Render(ref);
  iframe.objectId.assign(iframe.PixelCount(), 0);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) iframe.objectId[y * 64 + x] = x < 32 ? 1 : 2;
  ibr::PredictionSettings ps;
  ps.concavityThreshold = scene.voxel;
  ps.background = scene.caster->background();
  auto extract = [&](bool ids) {
    ps.objectIds = ids;
    ibr::ImageBasedRenderer ri(iframe, scene.bounds, ps);
    ibr::ExtractedImage out(target);
    ri.Extract(&out);
    return out;
  };
  const ibr::ExtractedImage with = extract(true), without = extract(false);
  EXPECT_EQ(Count(without, PixelClass::kDefiniteHit), 64 * 64);
  int boundary = 0, elsewhere = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      if (with.classes[y * 64 + x] != PixelClass::kPossibleHit) continue;
      double px, py;
      // Where the pixel's surface point sits in the I-frame: near its column 32 boundary?
      const Vec3 d = target.RayDirection(x + 0.5, y + 0.5);
      const double t = (2.0 - target.eye().z) / d.z;  // the slab's top at z = +2 mm
      ASSERT_TRUE(ref.Project(target.eye() + t * d, &px, &py));
      (std::fabs(px - 32) < 2.5 ? boundary : elsewhere)++;
    }
  EXPECT_GE(boundary, 60);  // a column of possible hits down the image
  EXPECT_EQ(elsewhere, 0);
}

// Camera depth of the ray eye + t dir's first sphere hit, or -1; `margin` = closest approach / r.
double SphereHit(Vec3 eye, Vec3 dir, Vec3 c, double r, double* margin) {
  Vec3 oc = eye - c;
  double a = Dot(dir, dir), b = 2 * Dot(oc, dir), cc = Dot(oc, oc) - r * r;
  *margin = ibr::Length(oc - (Dot(oc, dir) / a) * dir) / r;
  double disc = b * b - 4 * a * cc;
  return disc < 0 ? -1 : (-b - std::sqrt(disc)) / (2 * a);
}

TEST(Prediction, RotatedSphereHasPossibleHitsOnlyInTheDisoccludedCrescent) {
  vol::PhantomSpec spec;
  spec.dims = {64, 64, 64};
  Scene scene(vol::MakePhantom(spec).value(), Opaque(127.5));
  Vec3 c;
  double r;
  vol::SpherePhantomGeometry(spec, &c, &r);
  // 0.28 mm per pixel at the sphere: finer than the one-voxel concavity threshold.
  const double dist = 200;
  const int n = 256;
  Camera ref = LookAt(c + Vec3(0, -dist, 0), c, n, n, 24);
  const double a = 40.0 * 3.14159265358979 / 180;
  Camera target = LookAt(c + Vec3(dist * std::sin(a), -dist * std::cos(a), 0), c, n, n, 24);
  auto e = scene.Predict(scene.Render(ref), target, scene.voxel);
  int crescent = 0, elsewhere = 0, hitsVisibleToBoth = 0, misses = 0, missWrong = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double margin;
      Vec3 dir = target.RayDirection(x + 0.5, y + 0.5);
      double t = SphereHit(target.eye(), dir, c, r, &margin);
      PixelClass k = e.classes[y * n + x];
      if (margin > 1.05) {  // clearly misses the sphere: never painted with it
        misses += k == PixelClass::kDefiniteMiss;
        missWrong += k == PixelClass::kDefiniteHit;
        continue;
      }
      if (t < 0 || margin > 0.95) continue;  // the silhouette band: not judged here
      Vec3 p = target.eye() + t * dir;
      // Cosine between the surface normal and the direction to the reference eye: < 0 hidden
      // from the I-frame; > 0.5 seen by it at less than 60 degrees, so sampled finely enough.
      double facing = Dot(ibr::Normalize(p - c), ibr::Normalize(ref.eye() - p));
      if (facing < -0.03) {
        crescent += k == PixelClass::kPossibleHit;
        EXPECT_NE(k, PixelClass::kDefiniteMiss);
      } else if (facing > 0.5) {
        elsewhere += k == PixelClass::kPossibleHit;
        hitsVisibleToBoth += k == PixelClass::kDefiniteHit;
      }
    }
  EXPECT_GT(crescent, 500);
  EXPECT_EQ(elsewhere, 0);
  EXPECT_GT(hitsVisibleToBoth, 5000);
  EXPECT_GT(misses, 20000);  // a possible hit where the ray passes behind the sphere is right
  EXPECT_EQ(missWrong, 0);
}

TEST(Prediction, NotchDeeperThanTheThresholdGivesPossibleHitsThatARaisedThresholdRemoves) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kNotch;
  spec.dims = {64, 64, 64};
  Scene scene(vol::MakePhantom(spec).value(), Opaque(100));
  // The groove runs along z in the anterior (-y) face, |x| <= 0.25 * 0.3 * 64 = 4.8 mm wide and
  // 0.15 * 64 = 9.6 mm deep. Look at it from the front, then from 12 degrees to the side.
  Camera ref = LookAt({0, -120, 0}, {0, 0, 0}, 96, 96, 30);
  const double a = 12.0 * 3.14159265358979 / 180;
  Camera target = LookAt({120 * std::sin(a), -120 * std::cos(a), 0}, {0, 0, 0}, 96, 96, 30);
  Frame iframe = scene.Render(ref);
  auto inGroove = [&](const ibr::ExtractedImage& e) {
    int n = 0;
    for (int y = 20; y < 76; ++y)  // away from the box's top and bottom silhouettes
      for (int x = 0; x < 96; ++x) {
        if (e.classes[y * 96 + x] != PixelClass::kPossibleHit) continue;
        // Where does this pixel's ray meet the plane y = front face? Inside the groove's x range?
        Vec3 d = target.RayDirection(x + 0.5, y + 0.5);
        double t = (-19.2 - target.eye().y) / d.y;
        double px = target.eye().x + t * d.x;
        n += std::fabs(px) < 8.0;
      }
    return n;
  };
  const int tight = inGroove(scene.Predict(iframe, target, 1.0));
  const int loose = inGroove(scene.Predict(iframe, target, 12.0));
  EXPECT_GT(tight, 10);
  EXPECT_EQ(loose, 0);
  // The groove's walls are a true discontinuity: the surface test keeps them possible hits.
  EXPECT_GT(inGroove(scene.Predict(iframe, target, 1.0, ibr::Connectivity::kSurface, true)), 10);
}

TEST(Prediction, SteepPlaneIsDefiniteHitsWithTheSurfaceTestAndPossibleWithThePapers) {
  // The slab's top face (z = +2 mm) seen 80 degrees off its normal: neighbouring samples differ
  // by about 2.8 mm of depth (three voxels), a steep smooth surface, not a discontinuity.
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kSlab;
  spec.dims = {300, 300, 8};
  Scene scene(vol::MakePhantom(spec).value(), Opaque(50));
  const double a = 80.0 * 3.14159265358979 / 180;
  Camera ref = LookAt({0, -60 * std::sin(a), 2 + 60 * std::cos(a)}, {0, 0, 2}, 64, 64, 30);
  Camera target =
      LookAt({0.3, -60 * std::sin(a) + 0.2, 2 + 60 * std::cos(a)}, {0.3, 0.2, 2}, 64, 64, 30);
  Frame iframe = scene.Render(ref);
  auto possibleInCentre = [&](const ibr::ExtractedImage& e, int* plane) {
    int n = 0;
    *plane = 0;
    for (int y = 24; y < 56; ++y)  // rows well below the slab's far edge (row 17)
      for (int x = 8; x < 56; ++x) {
        if (!std::isfinite(iframe.depth[y * 64 + x])) continue;
        ++*plane;
        n += e.classes[y * 64 + x] == PixelClass::kPossibleHit;
      }
    return n;
  };
  int plane = 0;
  const int paper = possibleInCentre(scene.Predict(iframe, target, scene.voxel), &plane);
  const int surface = possibleInCentre(
      scene.Predict(iframe, target, scene.voxel, ibr::Connectivity::kSurface, true), &plane);
  ASSERT_GT(plane, 1000);
  EXPECT_GT(paper, plane / 2);  // the paper's literal test: most of the plane is residual
  EXPECT_EQ(surface, 0);
}

TEST(Prediction, RaysThroughTheFaintMatterInFrontOfTheDepthAreNotMisses) {
  // A hand-made I-frame looking down at the plane z = 0 (depth 100) whose rays first met
  // visible matter 3 mm higher (front 97): the faint layer a volume's depth (where opacity
  // reaches 0.5) lies behind. Horizontal target rays at z = 1.5 pass in front of every stored
  // depth and leave the scene's box (its top at z = 2.5) inside the image: the paper's rules call
  // them definite misses, the front rule possible hits.
  Camera ref = LookAt({0, 0, 100}, {0, 0, 0}, 64, 64, 70, {0, 1, 0});
  Frame iframe(ref);
  iframe.front.assign(iframe.PixelCount(), 97.0f);
  for (size_t i = 0; i < iframe.PixelCount(); ++i) {
    iframe.color[i] = {200, 180, 160, 255};
    iframe.depth[i] = 100.0f;
  }
  const ibr::Box3 bounds{{-40, -40, -10}, {40, 40, 2.5}};
  Camera target = LookAt({-100, 0, 1.5}, {0, 0, 1.5}, 16, 16, 0.5, {0, 0, 1});
  for (auto connectivity : {ibr::Connectivity::kPaper, ibr::Connectivity::kSurface}) {
    for (bool front : {false, true}) {
      ibr::PredictionSettings ps;
      ps.concavityThreshold = 1.0;
      ps.connectivity = connectivity;
      ps.frontRule = front;
      ibr::ImageBasedRenderer ri(iframe, bounds, ps);
      ibr::ExtractedImage e(target);
      ri.Extract(&e);
      int byFront = 0;
      for (auto rule : e.rules) byFront += rule == ibr::PossibleHitRule::kFront;
      EXPECT_EQ(Count(e, PixelClass::kDefiniteMiss), front ? 0 : 256) << front;
      EXPECT_EQ(byFront, front ? 256 : 0);
    }
  }
  // Front at the depth (nothing faint in front): the front rule changes nothing.
  iframe.front.assign(iframe.PixelCount(), 100.0f);
  ibr::PredictionSettings ps;
  ps.frontRule = true;
  ibr::ImageBasedRenderer ri(iframe, bounds, ps);
  ibr::ExtractedImage e(target);
  ri.Extract(&e);
  EXPECT_EQ(Count(e, PixelClass::kDefiniteMiss), 256);
}

TEST(Prediction, RaysLeavingTheImageArePossibleHits) {
  Scene scene(Sphere(), Opaque(127.5));
  Vec3 c = scene.bounds.Center();
  // The I-frame sees only the left part of the scene; the target sees all of it.
  Camera ref = LookAt(c + Vec3(-25, -100, 0), c + Vec3(-25, 0, 0), 64, 64, 20);
  Camera target = LookAt(c + Vec3(0, -200, 0), c, 64, 64, 30);
  auto e = scene.Predict(scene.Render(ref), target, scene.voxel);
  int rightPossible = 0, rightMiss = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 40; x < 64; ++x) {
      Vec3 d = target.RayDirection(x + 0.5, y + 0.5);
      double tA, margin;
      tA = SphereHit(target.eye(), d, c, 22.4, &margin);
      if (tA < 0) continue;
      rightPossible += e.classes[y * 64 + x] == PixelClass::kPossibleHit;
      rightMiss += e.classes[y * 64 + x] == PixelClass::kDefiniteMiss;
    }
  EXPECT_GT(rightPossible, 50);
  EXPECT_EQ(rightMiss, 0);  // a visible pixel never becomes background by a shortcut
}

// ---- encoder and decoder ---------------------------------------------------------------

struct Encoded {
  std::vector<ibr::EncodedFrame> frames;
  ibr::PredictionSettings prediction;  // the rules the decoder must apply
};

Encoded EncodePath(const Scene& scene, const std::vector<Camera>& cams, ibr::EncoderSettings s) {
  s.prediction.concavityThreshold = scene.voxel;
  ibr::Encoder enc(*scene.caster, scene.bounds, s);
  Encoded out;
  out.prediction = s.prediction;
  for (const Camera& c : cams) out.frames.push_back(enc.Encode(c));
  return out;
}

// The same over a known path (ibr::PathEncoder: two references with the default policy); the
// frames in encoding order, `index` their positions in the path.
Encoded EncodeKnownPath(const Scene& scene, const std::vector<Camera>& cams, ibr::EncoderSettings s,
                        std::vector<uint32_t>* index = nullptr) {
  s.prediction.concavityThreshold = scene.voxel;
  ibr::Encoder enc(*scene.caster, scene.bounds, s);
  ibr::PathEncoder path(enc, cams);
  Encoded out;
  out.prediction = s.prediction;
  while (auto next = path.Next()) {
    if (index) index->push_back(next->index);
    out.frames.push_back(std::move(next->frame));
  }
  return out;
}

// Decodes every frame and checks it equals the encoder's final image bit for bit.
void ExpectDecodesExactly(const Scene& scene, const Encoded& enc) {
  ibr::PredictionSettings ps = enc.prediction;
  ps.concavityThreshold = scene.voxel;
  ps.background = scene.caster->background();
  ibr::Decoder dec(scene.bounds, ps);
  for (size_t i = 0; i < enc.frames.size(); ++i) {
    const auto& f = enc.frames[i];
    if (f.type == ibr::FrameType::kIFrame) {
      dec.AddIFrame(f.referenceId, f.iframe);
      continue;
    }
    auto decoded = dec.DecodePredicted(f.references(), f.camera, f.residual, f.checksum);
    ASSERT_TRUE(decoded.ok()) << i << ": " << decoded.status().message();
    ASSERT_EQ(decoded->color, f.finalImage.color) << i;
    ASSERT_EQ(ibr::FrameChecksum(*decoded), f.checksum);
  }
}

std::vector<Camera> Orbit(const ibr::Box3& b, int n, double degrees, int size, double dist = 2.5) {
  return OrbitCameras(b, n, degrees, size, dist);
}

TEST(EncoderDecoder, DecoderMatchesEncoderAtOneTwoAndEightThreads) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 8, 40, 96);
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 5;
  s.policy.residualThreshold = 1.0;
  s.prediction.connectivity = ibr::Connectivity::kSurface;  // and the front plane's threads
  s.prediction.frontRule = true;
  std::vector<Encoded> runs;
  for (int threads : {1, 2, 8}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    runs.push_back(EncodePath(scene, cams, s));
    ExpectDecodesExactly(scene, runs.back());
  }
  for (size_t i = 0; i < cams.size(); ++i) {
    EXPECT_EQ(runs[0].frames[i].residual, runs[1].frames[i].residual);
    EXPECT_EQ(runs[0].frames[i].residual, runs[2].frames[i].residual);
    EXPECT_EQ(runs[0].frames[i].checksum, runs[2].frames[i].checksum);
  }
  // Something was predicted (sparsity is measured at 512x512: docs/prediction.md).
  int predicted = 0;
  for (const auto& f : runs[0].frames) predicted += f.type == ibr::FrameType::kPredicted;
  EXPECT_GE(predicted, 5);
}

TEST(EncoderDecoder, ResidualPixelsEqualTheFullRender) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-bone").value());
  auto cams = Orbit(scene.bounds, 3, 10, 80);
  for (bool newRules : {false, true}) {
    ibr::EncoderSettings s;
    s.policy.residualThreshold = 1.0;
    s.prediction.connectivity = newRules ? ibr::Connectivity::kSurface : ibr::Connectivity::kPaper;
    s.prediction.frontRule = newRules;
    Encoded enc = EncodePath(scene, cams, s);
    int predicted = 0;
    for (const auto& f : enc.frames) {
      if (f.type != ibr::FrameType::kPredicted) continue;
      ++predicted;
      Frame truth = scene.Render(f.camera);
      for (size_t i = 0; i < truth.PixelCount(); ++i)
        if (f.classes[i] == PixelClass::kPossibleHit) {
          ASSERT_EQ(f.finalImage.color[i].r, truth.color[i].r);
          ASSERT_EQ(f.finalImage.color[i].g, truth.color[i].g);
          ASSERT_EQ(f.finalImage.color[i].b, truth.color[i].b);
        } else if (f.classes[i] == PixelClass::kDefiniteMiss) {
          // A miss shows background; the full render agrees (nothing visible was dropped).
          ASSERT_EQ(truth.color[i].a, 0) << i;
        }
    }
    EXPECT_EQ(predicted, 2);
  }
}

TEST(EncoderDecoder, PolicyMakesIFramesEveryNAndOnLargeResiduals) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 9, 20, 48);
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 4;
  s.policy.residualThreshold = 1.0;
  Encoded enc = EncodePath(scene, cams, s);
  for (size_t i = 0; i < enc.frames.size(); ++i)
    EXPECT_EQ(enc.frames[i].type == ibr::FrameType::kIFrame, i % 4 == 0) << i;
  // A 180-degree jump between frames makes the residual huge: an I-frame follows at once.
  auto flip = Orbit(scene.bounds, 2, 360, 48);
  s.policy.iframeEvery = 100;
  s.policy.residualThreshold = 0.05;
  Encoded jump = EncodePath(scene, flip, s);
  EXPECT_EQ(jump.frames[1].type, ibr::FrameType::kIFrame);
}

// The cost schedule (issue 11 item 4): an I-frame exactly when the last predicted frame's residual
// cost more than the cycle's average (the I-frame at iframeCost residual pixels a pixel), checked
// against the rule recomputed from the frames; a still camera never renews; the longest cycle
// and the residual threshold still apply.
// The planned schedule (ibr/span_planner.h): in the encoder's output every predicted frame keeps
// the floor against its full render and names the I-frames on both sides; the planner gives the
// slow half of a path longer spans than its fast half; a still camera gets the longest spans; a
// floor no prediction reaches makes every frame an I-frame; the decoder equals the encoder.
TEST(EncoderDecoder, PlannedScheduleKeepsTheFloorInEveryPredictedFrame) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  std::vector<Camera> cams = Orbit(scene.bounds, 48, 48, 64);  // 1 degree a frame ...
  cams.resize(16);
  for (const Camera& c : Orbit(scene.bounds, 24, 240, 64)) cams.push_back(c);  // ... then 10
  ibr::EncoderSettings s;
  s.policy.schedule = ibr::Schedule::kPlanned;
  s.policy.minPsnr = 32;
  s.policy.iframeEvery = 16;
  std::vector<uint32_t> index;
  Encoded enc = EncodeKnownPath(scene, cams, s, &index);
  ASSERT_EQ(enc.frames.size(), cams.size());
  std::vector<uint32_t> iframes;
  for (size_t k = 0; k < enc.frames.size(); ++k) {
    const ibr::EncodedFrame& f = enc.frames[k];
    if (f.type == ibr::FrameType::kIFrame) {
      iframes.push_back(index[k]);
      continue;
    }
    EXPECT_EQ(f.references().count(), 2) << index[k];
    EXPECT_GE(ibr::Psnr(f.finalImage, scene.Render(cams[index[k]])), s.policy.minPsnr) << index[k];
  }
  std::sort(iframes.begin(), iframes.end());
  ASSERT_EQ(iframes.front(), 0u);
  EXPECT_EQ(iframes.back(), cams.size() - 1);  // the path's last frame closes the last span
  uint32_t slowest = 0, fastest = 0;
  for (size_t j = 0; j + 1 < iframes.size(); ++j) {
    uint32_t& longest = iframes[j + 1] <= 16 ? slowest : fastest;
    longest = std::max(longest, iframes[j + 1] - iframes[j]);
  }
  EXPECT_GT(slowest, fastest);
  ExpectDecodesExactly(scene, enc);
  // A still camera: the longest spans. A floor of 99 dB: every frame an I-frame.
  std::vector<Camera> still(20, cams[0]);
  index.clear();
  Encoded calm = EncodeKnownPath(scene, still, s, &index);
  for (size_t k = 0; k < calm.frames.size(); ++k)
    EXPECT_EQ(calm.frames[k].type == ibr::FrameType::kIFrame,
              index[k] == 0 || index[k] == 16 || index[k] == 19)
        << index[k];
  s.policy.minPsnr = 99;
  Encoded strict = EncodeKnownPath(scene, std::vector<Camera>(cams.begin() + 16, cams.end()), s);
  for (const auto& f : strict.frames) EXPECT_EQ(f.type, ibr::FrameType::kIFrame);
}

TEST(EncoderDecoder, CostScheduleRenewsWhenTheResidualPassesTheCyclesAverage) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 24, 120, 48);
  const double pixels = 48.0 * 48.0;
  for (double cost : {0.02, 0.1}) {
    ibr::EncoderSettings s;
    s.policy.references = ibr::ReferenceChoice::kNewest;
    s.policy.schedule = ibr::Schedule::kCost;
    s.policy.iframeCost = cost;
    s.policy.iframeEvery = 1000;
    s.policy.residualThreshold = 1.0;
    Encoded enc = EncodePath(scene, cams, s);
    double sum = 0;
    int since = 0, iframes = 0;
    uint64_t last = 0;
    for (size_t i = 0; i < enc.frames.size(); ++i) {
      const bool renew =
          i == 0 || (since > 0 && static_cast<double>(last) > (cost * pixels + sum) / (since + 1));
      ASSERT_EQ(enc.frames[i].type == ibr::FrameType::kIFrame, renew) << "frame " << i;
      if (renew) {
        sum = 0, since = 0, ++iframes;
      } else {
        last = enc.frames[i].residualPixels, sum += static_cast<double>(last), ++since;
      }
    }
    EXPECT_GT(iframes, 2) << cost;  // the rule renews on this orbit, not just at the start
    EXPECT_LT(iframes, 24) << cost;
    ExpectDecodesExactly(scene, enc);
  }
  ibr::EncoderSettings s;
  s.policy.references = ibr::ReferenceChoice::kNewest;
  s.policy.schedule = ibr::Schedule::kCost;
  s.policy.iframeEvery = 1000;
  std::vector<Camera> still(12, cams[0]);
  Encoded calm = EncodePath(scene, still, s);
  for (size_t i = 1; i < calm.frames.size(); ++i)
    EXPECT_EQ(calm.frames[i].type, ibr::FrameType::kPredicted) << i;
  s.policy.iframeEvery = 5;
  Encoded capped = EncodePath(scene, still, s);
  for (size_t i = 0; i < capped.frames.size(); ++i)
    EXPECT_EQ(capped.frames[i].type == ibr::FrameType::kIFrame, i % 5 == 0) << i;
}

// Asked for a predicted frame before any I-frame exists, the encoder makes the I-frame.
TEST(EncoderDecoder, APredictedFrameWithoutAnIFrameIsAnIFrame) {
  Scene scene(Head(32), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 2, 20, 32);
  ibr::EncoderSettings s;
  s.prediction.concavityThreshold = scene.voxel;
  ibr::Encoder enc(*scene.caster, scene.bounds, s);
  EXPECT_EQ(enc.EncodePredicted(cams[0]).type, ibr::FrameType::kIFrame);
  EXPECT_EQ(enc.EncodePredicted(cams[1]).type, ibr::FrameType::kPredicted);
}

TEST(EncoderDecoder, DecoderRefusesWrongResidualsAndUnknownReferences) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 2, 20, 48);
  ibr::EncoderSettings s;
  s.policy.residualThreshold = 1.0;
  Encoded enc = EncodePath(scene, cams, s);
  ASSERT_EQ(enc.frames[1].type, ibr::FrameType::kPredicted);
  ASSERT_GT(enc.frames[1].residual.size(), 3u);
  ibr::PredictionSettings ps;
  ps.concavityThreshold = scene.voxel;
  ps.background = scene.caster->background();
  ibr::Decoder dec(scene.bounds, ps);
  const auto& f = enc.frames[1];
  EXPECT_EQ(dec.DecodePredicted(0, f.camera, f.residual, f.checksum).status().code(),
            ibr::StatusCode::kNotFound);
  dec.AddIFrame(0, enc.frames[0].iframe);
  std::vector<uint8_t> shorter(f.residual.begin(), f.residual.end() - 3);
  EXPECT_EQ(dec.DecodePredicted(0, f.camera, shorter, f.checksum).status().code(),
            ibr::StatusCode::kCorrupt);
  std::vector<uint8_t> flipped = f.residual;
  flipped[0] ^= 1;
  EXPECT_EQ(dec.DecodePredicted(0, f.camera, flipped, f.checksum).status().code(),
            ibr::StatusCode::kCorrupt);  // the checksum catches a changed pixel
  EXPECT_TRUE(dec.DecodePredicted(0, f.camera, f.residual, f.checksum).ok());
}

// ---- extremes: finite, and bit-exact between encoder and decoder ---------------------------

// The walk that skips blocks in front of every stored depth (the max pyramid), and steps 1-3 in
// SIMD lanes (ibr/ray_projection.h), decide every pixel exactly as the pixel-by-pixel walk of
// one ray at a time does: classes, rules, colours, depths and hints, bit for bit, under each
// rule set (the paper's, surface + front rule, the video coding's likely rules: no guard, a wide
// threshold), from `ref` to `target`. Returns the steps of the two walks.
std::pair<uint64_t, uint64_t> ExpectSkippingExact(const Scene& scene, const Camera& ref,
                                                  const Camera& target) {
  Frame iframe(ref);
  iframe.front.assign(iframe.PixelCount(), 0.0f);
  scene.caster->RenderFrame(&iframe);
  uint64_t steps[2] = {0, 0};
  for (int rules = 0; rules < 3; ++rules) {
    ibr::PredictionSettings ps;
    ps.concavityThreshold = scene.voxel * (rules == 2 ? 16 : 1);
    ps.connectivity = rules ? ibr::Connectivity::kSurface : ibr::Connectivity::kPaper;
    ps.frontRule = rules == 1;
    ps.silhouetteGuard = rules != 2;
    ps.background = scene.caster->background();
    // 0: the reference (no skipping, one ray at a time); 1: skipping; 2: skipping and lanes.
    std::optional<ibr::ExtractedImage> out[3];
    for (int variant = 0; variant < 3; ++variant) {
      ps.skipFreeBlocks = variant >= 1;
      ps.vectorProjection = variant == 2;
      ibr::ImageBasedRenderer ri(iframe, scene.bounds, ps);
      out[variant].emplace(target);
      ibr::PredictionStats stats;
      ri.Extract(&*out[variant], &stats);
      if (variant < 2) steps[variant] += stats.walkSteps;
    }
    for (int variant = 1; variant < 3; ++variant) {
      const ibr::ExtractedImage &a = *out[0], &b = *out[variant];
      size_t differ = 0, first = 0;
      for (size_t i = 0; i < a.classes.size(); ++i) {
        const bool same =
            a.classes[i] == b.classes[i] && a.rules[i] == b.rules[i] &&
            std::memcmp(&a.frame.color[i], &b.frame.color[i], sizeof(ibr::Rgba8)) == 0 &&
            std::bit_cast<uint32_t>(a.frame.depth[i]) ==
                std::bit_cast<uint32_t>(b.frame.depth[i]) &&
            std::bit_cast<uint32_t>(a.hints[i]) == std::bit_cast<uint32_t>(b.hints[i]);
        if (!same && differ++ == 0) first = i;
      }
      EXPECT_EQ(differ, 0u) << "rules " << rules << ", variant " << variant << ", first at pixel "
                            << first << " of " << a.classes.size();
    }
  }
  return {steps[0], steps[1]};
}

// With the paper's rules and with the surface test and the front rule (the defaults of ibrac).
void ExpectExtremeOk(const Scene& scene, const std::vector<Camera>& cams) {
  for (size_t i = 0; i + 1 < cams.size(); ++i) {
    ExpectSkippingExact(scene, cams[i], cams[i + 1]);
    ExpectSkippingExact(scene, cams[i + 1], cams[i]);
  }
  for (bool newRules : {false, true}) {
    ibr::EncoderSettings s;
    s.policy.iframeEvery = 100;
    s.policy.residualThreshold = 1.0;  // always predict, however bad
    s.prediction.connectivity = newRules ? ibr::Connectivity::kSurface : ibr::Connectivity::kPaper;
    s.prediction.frontRule = newRules;
    Encoded enc = EncodePath(scene, cams, s);
    for (const auto& f : enc.frames)
      for (float d : f.finalImage.depth) ASSERT_FALSE(std::isnan(d));
    ExpectDecodesExactly(scene, enc);
    // And from two references: an I-frame every third frame, the ones between from both.
    s.policy.iframeEvery = 3;
    Encoded both = EncodeKnownPath(scene, cams, s);
    for (const auto& f : both.frames)
      for (float d : f.finalImage.depth) ASSERT_FALSE(std::isnan(d));
    ExpectDecodesExactly(scene, both);
  }
}

TEST(Extremes, CameraInsideTheVolume) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-bone").value());
  ExpectExtremeOk(scene, {LookAt({0, 0, 0}, {0, -10, 0}, 48, 48, 90),
                          LookAt({2, 1, 0}, {5, -10, 3}, 48, 48, 90)});
}

TEST(Extremes, TurnOf180Degrees) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  ExpectExtremeOk(scene, Orbit(scene.bounds, 2, 360, 48));
}

TEST(Extremes, EpipoleInsideTheImage) {
  // Moving straight towards the target puts the epipole at the image centre.
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  ExpectExtremeOk(scene,
                  {LookAt({0, -400, 0}, {0, 0, 0}, 64, 64), LookAt({0, -330, 0}, {0, 0, 0}, 64, 64),
                   LookAt({0, -500, 0}, {0, 0, 0}, 64, 64)});
}

TEST(Extremes, TinyAndHugeFieldsOfView) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  ExpectExtremeOk(scene, {LookAt({0, -400, 0}, {0, 0, 0}, 32, 32, 0.5),
                          LookAt({1, -400, 0}, {0, 0, 0}, 32, 32, 0.5)});
  ExpectExtremeOk(scene, {LookAt({0, -120, 0}, {0, 0, 0}, 32, 32, 170),
                          LookAt({3, -120, 2}, {0, 0, 0}, 32, 32, 170)});
}

TEST(Extremes, AnisotropicObliqueVoxels) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {40, 64, 24};
  spec.spacing = {5.0, 3.4, 9.0};
  spec.direction = vol::ObliqueDirection();
  Scene scene(vol::MakePhantom(spec).value(), vol::PresetTransferFunction("ct-skin").value());
  ExpectExtremeOk(scene, Orbit(scene.bounds, 4, 30, 48));
}

TEST(Extremes, OneVoxelVolume) {
  vol::VolumeGeometry g;
  g.dims = {1, 1, 1};
  g.spacing = {10, 10, 10};
  vol::Volume v = vol::Volume::Allocate(g, vol::ScalarType::kUInt8).value();
  v.Set(0, 0, 0, 200);
  v.UpdateRange();
  vol::TransferFunction tf;
  tf.opacity = {{0, 1}, {255, 1}};
  Scene scene(std::move(v), tf);
  ExpectExtremeOk(scene, Orbit(scene.bounds, 4, 40, 32, 4.0));
}

TEST(Extremes, NanInFloatData) {
  vol::VolumeGeometry g;
  g.dims = {24, 24, 24};
  g.spacing = {2, 2, 2};
  vol::Volume v = vol::Volume::Allocate(g, vol::ScalarType::kFloat32).value();
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) {
        double r = std::hypot(i - 11.5, j - 11.5, k - 11.5);
        v.Set(i, j, k, (i + j + k) % 7 == 0 ? std::nan("") : 100.0 - 8 * r);
      }
  v.UpdateRange();
  vol::TransferFunction tf;
  tf.opacity = {{0, 0}, {40, 0}, {50, 1}};
  Scene scene(std::move(v), tf);
  ExpectExtremeOk(scene, Orbit(scene.bounds, 4, 30, 40));
}

TEST(Extremes, CameraThatDoesNotMoveOverManyFrames) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  Camera c = LookAt({50, -300, 30}, {0, 0, 0}, 48, 48);
  ibr::EncoderSettings s;
  Encoded enc = EncodePath(scene, {c, c, c, c}, s);
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_EQ(enc.frames[i].residualPixels, 0u);
    EXPECT_EQ(enc.frames[i].checksum, enc.frames[0].checksum);
  }
  ExpectDecodesExactly(scene, enc);
}

// At sizes where the pyramid's every level applies (blocks of 8, 32 and 128 pixels), on orbits
// of small and large steps, a zoom and a turn, the skipping walk equals the pixel-by-pixel walk
// and takes fewer steps.
TEST(Prediction, SkippingFreeBlocksIsExactAndTakesFewerSteps) {
  Scene scene(Head(96), vol::PresetTransferFunction("ct-skin").value());
  const Vec3 c = scene.bounds.Center();
  uint64_t pixelSteps = 0, skipSteps = 0;
  for (double degrees : {3.0, 12.0, 40.0}) {
    auto cams = Orbit(scene.bounds, 2, degrees, 300);
    auto [a, b] = ExpectSkippingExact(scene, cams[0], cams[1]);
    pixelSteps += a, skipSteps += b;
  }
  ExpectSkippingExact(scene, LookAt(c + Vec3(0, -400, 0), c, 257, 190),
                      LookAt(c + Vec3(0, -300, 30), c, 257, 190));
  ExpectSkippingExact(scene, LookAt(c + Vec3(0, -400, 0), c, 200, 200),
                      LookAt(c + Vec3(300, 0, 80), c, 200, 200));  // a 90-degree turn
  // A diagonal translation with the same view direction: each ray's projection is a diagonal
  // through its pixel's centre, so it crosses pixel corners, where the walk's tie rule decides.
  const Vec3 top = c + Vec3(0, 0, 400);
  for (const Vec3 shift : {Vec3(6, 6, 0), Vec3(-6, 6, 0), Vec3(6, -6, 0), Vec3(-6, -6, 0)})
    ExpectSkippingExact(scene, LookAt(top, c, 160, 160, 40, {0, 1, 0}),
                        LookAt(top + shift, c + shift, 160, 160, 40, {0, 1, 0}));
  EXPECT_LT(skipSteps * 2, pixelSteps) << skipSteps << " vs " << pixelSteps;
}

// ---- two references (issue 11 item 2) ------------------------------------------------------

// Each span's closing I-frame is encoded before the frames it closes, which are predicted from
// both ends, the nearer first (the earlier on a tie); frames after the path's last I-frame have
// only it.
TEST(TwoReferences, EachSpansIFrameComesFirstAndItsFramesUseBothEnds) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 10, 45, 48);
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 4;
  s.policy.residualThreshold = 1.0;
  std::vector<uint32_t> index;
  Encoded enc = EncodeKnownPath(scene, cams, s, &index);
  EXPECT_EQ(index, (std::vector<uint32_t>{0, 4, 1, 2, 3, 8, 5, 6, 7, 9}));
  std::map<uint32_t, const ibr::EncodedFrame*> at;
  for (size_t k = 0; k < index.size(); ++k) at[index[k]] = &enc.frames[k];
  const uint32_t i0 = at[0]->referenceId, i4 = at[4]->referenceId, i8 = at[8]->referenceId;
  for (uint32_t k : {0u, 4u, 8u}) EXPECT_EQ(at[k]->type, ibr::FrameType::kIFrame) << k;
  auto refs = [&](uint32_t k) {
    EXPECT_EQ(at[k]->type, ibr::FrameType::kPredicted) << k;
    return std::pair(at[k]->referenceId, at[k]->secondReferenceId);
  };
  EXPECT_EQ(refs(1), std::pair(i0, std::optional(i4)));
  EXPECT_EQ(refs(2), std::pair(i0, std::optional(i4)));  // a tie: the earlier first
  EXPECT_EQ(refs(3), std::pair(i4, std::optional(i0)));
  EXPECT_EQ(refs(7), std::pair(i8, std::optional(i4)));
  EXPECT_EQ(refs(9), std::pair(i8, std::optional<uint32_t>()));
  ExpectDecodesExactly(scene, enc);
}

// Per pixel: the primary's decision; where it leaves a possible hit, the second's; a possible
// hit only where neither decides (with the primary's rule).
TEST(TwoReferences, MergeTakesThePrimaryThenTheSecondDecision) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 3, 30, 96);
  ibr::PredictionSettings ps;
  ps.concavityThreshold = scene.voxel;
  ps.connectivity = ibr::Connectivity::kSurface;
  ps.background = scene.caster->background();
  Frame a = scene.Render(cams[0]), b = scene.Render(cams[2]);
  ibr::NormalizeIFrame(&a, ibr::kDefaultDepthQuantum);
  ibr::NormalizeIFrame(&b, ibr::kDefaultDepthQuantum);
  ibr::ImageBasedRenderer ra(a, scene.bounds, ps), rb(b, scene.bounds, ps);
  ibr::ExtractedImage ea(cams[1]), eb(cams[1]), merged(cams[1]);
  ra.Extract(&ea);
  rb.Extract(&eb);
  const ibr::ImageBasedRenderer* both[] = {&ra, &rb};
  ibr::PredictionStats stats;
  ibr::ExtractFromReferences(both, &merged, &stats);
  int fromSecond = 0, possible = 0;
  for (size_t i = 0; i < merged.classes.size(); ++i) {
    const bool aDecides = ea.classes[i] != PixelClass::kPossibleHit;
    const ibr::ExtractedImage& want =
        aDecides || eb.classes[i] == PixelClass::kPossibleHit ? ea : eb;
    ASSERT_EQ(merged.classes[i], want.classes[i]) << i;
    ASSERT_EQ(merged.frame.color[i], want.frame.color[i]) << i;
    ASSERT_EQ(merged.frame.depth[i], want.frame.depth[i]) << i;
    ASSERT_EQ(merged.rules[i], want.rules[i]) << i;
    fromSecond += &want == &eb;
    possible += merged.classes[i] == PixelClass::kPossibleHit;
  }
  EXPECT_GT(fromSecond, 0);  // the second reference decided something the first could not
  EXPECT_LT(possible, Count(ea, PixelClass::kPossibleHit));
  EXPECT_EQ(stats.pixels[static_cast<int>(PixelClass::kPossibleHit)], possible);
}

// On an orbit, the I-frame after a frame removes most of what the one before leaves: fewer
// residual pixels over the same frames, each still exactly R_M's (the residual is rendered).
TEST(TwoReferences, TheIFrameAfterShrinksTheResidualAndItStaysExact) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-bone").value());
  auto cams = Orbit(scene.bounds, 13, 72, 96);
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 6;
  s.policy.residualThreshold = 1.0;
  s.prediction.connectivity = ibr::Connectivity::kSurface;
  s.prediction.frontRule = true;
  s.policy.references = ibr::ReferenceChoice::kNewest;
  uint64_t newest = 0, both = 0;
  for (const auto& f : EncodeKnownPath(scene, cams, s).frames) newest += f.residualPixels;
  s.policy.references = ibr::ReferenceChoice::kBoth;
  Encoded enc = EncodeKnownPath(scene, cams, s);
  for (const auto& f : enc.frames) {
    both += f.residualPixels;
    if (f.type != ibr::FrameType::kPredicted) continue;
    Frame truth = scene.Render(f.camera);
    for (size_t i = 0; i < truth.PixelCount(); ++i) {
      if (f.classes[i] == PixelClass::kPossibleHit) {
        ASSERT_EQ(f.finalImage.color[i].g, truth.color[i].g) << i;
      }
    }
  }
  EXPECT_LT(both, newest * 3 / 4) << both << " of " << newest;
  ExpectDecodesExactly(scene, enc);
}

// A frame whose residual passes the threshold becomes an I-frame, and the rest of its span
// predicts from it in place of the span's first I-frame.
TEST(TwoReferences, AThresholdIFrameInASpanReplacesTheEarlierReference) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 7, 6, 96);
  cams[2] = Orbit(scene.bounds, 2, 360, 96)[1];  // half a turn away: nothing predicts it
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 6;
  s.policy.residualThreshold = 0.3;
  std::vector<uint32_t> index;
  Encoded enc = EncodeKnownPath(scene, cams, s, &index);
  ASSERT_EQ(index, (std::vector<uint32_t>{0, 6, 1, 2, 3, 4, 5}));
  ASSERT_EQ(enc.frames[3].type, ibr::FrameType::kIFrame);  // frame 2
  const uint32_t i2 = enc.frames[3].referenceId, i6 = enc.frames[1].referenceId;
  ASSERT_EQ(enc.frames[4].type, ibr::FrameType::kPredicted);  // frame 3
  EXPECT_EQ(enc.frames[4].references().primary, i2);
  EXPECT_EQ(enc.frames[4].secondReferenceId, std::optional(i6));
  ExpectDecodesExactly(scene, enc);
}

TEST(TwoReferences, DecoderRefusesAMissingSecondReference) {
  Scene scene(Head(48), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 3, 20, 48);
  ibr::EncoderSettings s;
  s.policy.iframeEvery = 2;
  s.policy.residualThreshold = 1.0;
  Encoded enc = EncodeKnownPath(scene, cams, s);  // I0, I2, P1 from both
  ASSERT_EQ(enc.frames.size(), 3u);
  const ibr::EncodedFrame& p = enc.frames[2];
  ASSERT_TRUE(p.secondReferenceId.has_value());
  ibr::PredictionSettings ps;
  ps.concavityThreshold = scene.voxel;
  ps.background = scene.caster->background();
  ibr::Decoder dec(scene.bounds, ps);
  dec.AddIFrame(enc.frames[0].referenceId, enc.frames[0].iframe);
  auto missing = dec.DecodePredicted(p.references(), p.camera, p.residual, p.checksum);
  EXPECT_EQ(missing.status().code(), ibr::StatusCode::kNotFound);
  dec.AddIFrame(enc.frames[1].referenceId, enc.frames[1].iframe);
  EXPECT_TRUE(dec.DecodePredicted(p.references(), p.camera, p.residual, p.checksum).ok());
}

// The preview (the extracted image before the residual): possible hits filled from the I-frame
// where the walk's hint projects come closer to the full render than a fill from the left, then
// from the frame shown now closer still, and decided pixels are untouched.
TEST(Preview, HintFillThenTheShownFrameBeatTheLeftNeighbour) {
  Scene scene(Head(), vol::PresetTransferFunction("ct-skin").value());
  auto cams = Orbit(scene.bounds, 3, 30, 128);
  Frame iframe = scene.Render(cams[0]);
  ibr::NormalizeIFrame(&iframe, ibr::kDefaultDepthQuantum);
  ibr::ExtractedImage e = scene.Predict(iframe, cams[2], scene.voxel, ibr::Connectivity::kSurface);
  ASSERT_GT(Count(e, PixelClass::kPossibleHit), 100);
  const Frame truth = scene.Render(cams[2]);
  const Frame left = ibr::FillPossibleHits(e), hinted = ibr::FillPossibleHits(e, &iframe);
  for (size_t i = 0; i < e.classes.size(); ++i) {
    if (e.classes[i] != PixelClass::kPossibleHit) {
      ASSERT_EQ(hinted.color[i], e.frame.color[i]) << i;
    }
  }
  EXPECT_GT(ibr::Psnr(hinted, truth), ibr::Psnr(left, truth) + 0.5)
      << ibr::Psnr(hinted, truth) << " vs " << ibr::Psnr(left, truth);
  // With the frame the client shows now (the exact frame of the camera before): the possible hits
  // the hint cannot fill take its pixel at the same place (at half its size too), which comes
  // closer still; a coarse `previous` is sampled at the same place in the image.
  const Frame shown = scene.Render(cams[1]);
  const Frame withPrevious = ibr::FillPossibleHits(e, &iframe, &shown);
  size_t fromPrevious = 0;
  for (size_t i = 0; i < e.classes.size(); ++i)
    if (e.classes[i] == PixelClass::kPossibleHit && withPrevious.color[i] != hinted.color[i]) {
      ASSERT_EQ(withPrevious.color[i], shown.color[i]) << i;
      ++fromPrevious;
    }
  EXPECT_GT(fromPrevious, 0u);
  EXPECT_GT(ibr::Psnr(withPrevious, truth), ibr::Psnr(hinted, truth))
      << ibr::Psnr(withPrevious, truth) << " vs " << ibr::Psnr(hinted, truth);
  Frame half(ibr::Camera::FromPose(ibr::CoarsePose(cams[1], 2)).value());
  for (int y = 0; y < half.height(); ++y)
    for (int x = 0; x < half.width(); ++x)
      half.color[y * half.width() + x] = shown.color[2 * y * shown.width() + 2 * x];
  const Frame withHalf = ibr::FillPossibleHits(e, &iframe, &half);
  for (size_t i = 0; i < e.classes.size(); ++i)
    if (e.classes[i] == PixelClass::kPossibleHit && withHalf.color[i] != hinted.color[i]) {
      const int x = static_cast<int>(i % 128), y = static_cast<int>(i / 128);
      ASSERT_EQ(withHalf.color[i], half.color[(y / 2) * half.width() + x / 2]) << i;
    }
}

}  // namespace
