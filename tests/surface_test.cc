// Surfaces with the volume (issue 17): mesh loading, isosurfaces, label maps, R_M through
// Embree, against analytic depths and the volume-only renderer.
#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"
#include "volume/surface_mesh.h"
#include "volume/surface_tracer.h"

namespace vol {
namespace {

using ibr::Camera;
using ibr::Frame;

constexpr double kPi = 3.14159265358979323846;

// A UV sphere of nu x nv quads (2 nu (nv - 1) triangles), vertices exactly on the sphere.
SurfaceMesh Sphere(Vec3 c, double r, int nu, int nv, float opacity = 1.0f) {
  SurfaceMesh m;
  m.name = "sphere";
  m.opacity = opacity;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = kPi * j / nv, ph = 2 * kPi * i / nu;
      const Vec3 p =
          c + r * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m.vertices.push_back({float(p.x), float(p.y), float(p.z)});
    }
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * nu + (i % nu)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      if (j > 0) m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      if (j < nv - 1) m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  ComputeVertexNormals(&m);
  return m;
}

Volume Empty(int n = 16, double spacing = 4.0) {
  VolumeGeometry g;
  g.dims = {n, n, n};
  g.spacing = {spacing, spacing, spacing};
  g.origin = {-0.5 * spacing * (n - 1), -0.5 * spacing * (n - 1), -0.5 * spacing * (n - 1)};
  Volume v = Volume::Allocate(g, ScalarType::kUInt8).value();
  v.UpdateRange();
  return v;
}

TransferFunction Flat(double opacityPerMm = 0.0) {
  TransferFunction tf;
  tf.opacity = {{0, opacityPerMm}, {255, opacityPerMm}};
  tf.color = {{0, 0.2, 0.4, 1.0}};
  tf.shading.enabled = false;
  return tf;
}

std::unique_ptr<RayCaster> Caster(const Volume& v, const TransferFunction& tf,
                                  std::vector<SurfaceMesh> meshes, RenderSettings s = {}) {
  std::shared_ptr<const SurfaceTracer> tracer = SurfaceTracer::Create(std::move(meshes)).value();
  return RayCaster::Create(v, tf, s, tracer).value();
}

// Camera depth of the first crossing of a sphere by the pixel's ray, or -1.
double SphereDepth(const Camera& cam, int x, int y, Vec3 c, double r) {
  const Vec3 d = cam.RayDirection(x + 0.5, y + 0.5), oc = cam.eye() - c;
  const double a = ibr::Dot(d, d), b = 2 * ibr::Dot(oc, d), q = ibr::Dot(oc, oc) - r * r;
  const double disc = b * b - 4 * a * q;
  if (disc < 0) return -1;
  const double t0 = (-b - std::sqrt(disc)) / (2 * a), t1 = (-b + std::sqrt(disc)) / (2 * a);
  return t0 > 0 ? t0 : (t1 > 0 ? t1 : -1);
}

TEST(Surfaces, SphereMeshDepthIsTheAnalyticDistance) {
  const Vec3 c(5, -3, 2);
  const double r = 20;
  const Volume empty = Empty();  // a renderer holds its volume by reference
  auto caster = Caster(empty, Flat(), {Sphere(c, r, 256, 128)});
  const Camera cam = LookAt({120, -200, 60}, c, 96, 80, 20);
  Frame f(cam);
  caster->RenderFrame(&f);
  ASSERT_EQ(f.objectId.size(), f.PixelCount());
  // The tessellation's chord error: r (1 - cos(pi / 128)) = 0.006 mm; a float ray besides.
  int hits = 0, misses = 0;
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x) {
      const size_t i = static_cast<size_t>(y) * cam.width() + x;
      const double t = SphereDepth(cam, x, y, c, r);
      const double grazing = std::fabs(SphereDepth(cam, x, y, c, r * 0.995) - t);
      if (t < 0) {
        ASSERT_EQ(f.depth[i], ibr::kBackgroundDepth) << x << "," << y;
        ASSERT_EQ(f.objectId[i], 0);
        ++misses;
      } else if (SphereDepth(cam, x, y, c, r * 0.995) > 0 && grazing < 1.0) {
        ASSERT_NEAR(f.depth[i], t, 0.02) << x << "," << y;
        ASSERT_EQ(f.objectId[i], 1);
        ASSERT_EQ(f.color[i].a, 255);
        ++hits;
      }
    }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

TEST(Surfaces, AnOpaqueSurfaceStopsTheVolumeAndASemiTransparentOneShowsWhatIsBehind) {
  const Vec3 c(0, 0, 0);
  // A faint volume (0.004 per mm over 60 mm): visible but never at the depth opacity.
  const TransferFunction tf = Flat(0.004);
  const Camera cam = LookAt({0, -150, 0}, c, 64, 64, 10);
  const size_t centre = 32 * 64 + 32;
  const SurfaceMesh inner = Sphere(c, 10, 128, 64), outer = Sphere(c, 20, 128, 64, 0.4f);
  Frame volumeOnly(cam), opaque(cam), both(cam);
  RayCaster::Create(Empty(), tf, {}).value()->RenderFrame(&volumeOnly);
  Caster(Empty(), tf, {inner})->RenderFrame(&opaque);
  Caster(Empty(), tf, {inner, outer})->RenderFrame(&both);
  const double tInner = SphereDepth(cam, 32, 32, c, 10), tOuter = SphereDepth(cam, 32, 32, c, 20);
  EXPECT_NEAR(opaque.depth[centre], tInner, 0.05);
  EXPECT_EQ(opaque.objectId[centre], 1);
  EXPECT_EQ(opaque.color[centre].a, 255);
  // The volume behind the opaque sphere no longer adds: less blue than the volume alone would
  // give over the sphere's colour is impossible to check directly, so: the sphere's red shows.
  EXPECT_GT(opaque.color[centre].r, 150);
  EXPECT_LT(volumeOnly.color[centre].r, 20);
  // Outer at opacity 0.4 (< the depth opacity 0.5): the depth and the id are the inner one's,
  // the colour about 0.4 outer + 0.6 inner (both the same red here, with a little volume).
  EXPECT_NEAR(both.depth[centre], tInner, 0.05);
  EXPECT_EQ(both.objectId[centre], 1);
  EXPECT_GT(both.color[centre].r, 150);
  // Where the ray meets only the outer sphere, the faint volume behind it passes the depth
  // opacity (the volume's id, 0); without the volume the depth is the first visible point, the
  // outer sphere's two crossings: 0.4 at the front, 0.4 of the rest at the back (alpha 0.64,
  // past the depth opacity there).
  const int edge = 2;  // a pixel through the outer sphere only
  const size_t e = static_cast<size_t>(32) * 64 + edge;
  const double tEdge = SphereDepth(cam, edge, 32, c, 20);
  ASSERT_GT(tEdge, 0);
  ASSERT_LT(SphereDepth(cam, edge, 32, c, 10), 0);
  EXPECT_GT(both.depth[e], tEdge + 1);
  EXPECT_EQ(both.objectId[e], 0);
  Frame surfacesOnly(cam);
  Caster(Empty(), Flat(), {inner, outer})->RenderFrame(&surfacesOnly);
  const Vec3 dir = cam.RayDirection(edge + 0.5, 32.5), oc = cam.eye() - c;
  const double a = ibr::Dot(dir, dir), b = 2 * ibr::Dot(oc, dir), q = ibr::Dot(oc, oc) - 400;
  const double tBack = (-b + std::sqrt(b * b - 4 * a * q)) / (2 * a);
  EXPECT_NEAR(surfacesOnly.depth[e], tBack, 0.05);
  EXPECT_EQ(surfacesOnly.objectId[e], 2);
  EXPECT_NEAR(surfacesOnly.color[e].a, 0.64 * 255, 1);
  EXPECT_GT(tOuter, 0);
}

TEST(Surfaces, PixelListMatchesWholeFrameAtAnyThreadCount) {
  PhantomSpec spec;
  spec.kind = PhantomKind::kHead;
  spec.dims = {40, 40, 40};
  spec.spacing = {5, 5, 5};
  Volume v = MakePhantom(spec).value();
  const TransferFunction tf = PresetTransferFunction("ct-skin").value();
  // One sphere between the camera and the head (semi-transparent), one beside the head.
  std::vector<SurfaceMesh> meshes{Sphere({20, -180, 30}, 25, 200, 100, 0.6f),
                                  Sphere({130, 0, -10}, 30, 64, 32)};
  auto caster = Caster(v, tf, meshes);
  const Camera cam = LookAt({60, -400, 80}, {0, 0, 0}, 96, 80);
  std::vector<Frame> frames;
  for (int threads : {1, 2, 8}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    frames.emplace_back(cam);
    caster->RenderFrame(&frames.back());
  }
  for (int k : {1, 2}) {
    EXPECT_EQ(frames[k].color, frames[0].color);
    EXPECT_EQ(
        std::memcmp(frames[k].depth.data(), frames[0].depth.data(), 4 * frames[0].depth.size()), 0);
    EXPECT_EQ(frames[k].objectId, frames[0].objectId);
  }
  Frame partial(cam);
  partial.objectId.assign(partial.PixelCount(), 0);
  std::vector<ibr::PixelRequest> list;
  for (uint32_t i = 1; i < partial.PixelCount(); i += 5) list.push_back({i, 0.0f});
  caster->RenderPixels(list, &partial);
  int surface = 0;
  for (const auto& p : list) {
    ASSERT_EQ(partial.color[p.index], frames[0].color[p.index]) << p.index;
    ASSERT_EQ(std::memcmp(&partial.depth[p.index], &frames[0].depth[p.index], 4), 0) << p.index;
    ASSERT_EQ(partial.objectId[p.index], frames[0].objectId[p.index]) << p.index;
    surface += frames[0].objectId[p.index] != 0;
  }
  EXPECT_GT(surface, 100);
  // The volume-only scene still has no id plane, and its frame is unchanged by the new code path.
  Frame plain(cam);
  RayCaster::Create(v, tf, {}).value()->RenderFrame(&plain);
  EXPECT_TRUE(plain.objectId.empty());
}

TEST(Surfaces, ExtremesRenderFinite) {
  const Vec3 c(0, 0, 0);
  const Volume empty = Empty();  // a renderer holds its volume by reference
  // The camera inside a sphere (the mesh crosses the near plane): every ray meets it from inside.
  {
    auto caster = Caster(empty, Flat(), {Sphere(c, 50, 64, 32)});
    Frame f(LookAt({5, -10, 3}, {0, 40, 0}, 48, 40, 90));
    caster->RenderFrame(&f);
    for (size_t i = 0; i < f.PixelCount(); ++i) {
      ASSERT_TRUE(std::isfinite(f.depth[i]));
      ASSERT_EQ(f.objectId[i], 1);
    }
  }
  // Degenerate triangles (a point, a line) are never hit; a real one beside them is.
  {
    SurfaceMesh m;
    m.name = "degenerate";
    m.vertices = {{0, 0, 0},  {0, 0, 0}, {0, 0, 0}, {-10, 0, -10}, {10, 0, -10},
                  {0, 0, 10}, {1, 0, 1}, {2, 0, 2}, {3, 0, 3}};
    m.triangles = {{0, 1, 2}, {6, 7, 8}, {3, 4, 5}};
    ComputeVertexNormals(&m);
    auto caster = Caster(empty, Flat(), {m});
    Frame f(LookAt({0, -100, 0}, c, 32, 32, 20));
    caster->RenderFrame(&f);
    EXPECT_NEAR(f.depth[16 * 32 + 16], 100.0, 0.01);
  }
  // A million triangles.
  {
    SurfaceMesh big = Sphere(c, 30, 1000, 501);
    ASSERT_GE(big.triangles.size(), 1000000u);
    auto caster = Caster(empty, Flat(), {big});
    const Camera cam = LookAt({0, -200, 0}, c, 64, 64, 20);
    Frame f(cam);
    caster->RenderFrame(&f);
    EXPECT_NEAR(f.depth[32 * 64 + 32], SphereDepth(cam, 32, 32, c, 30), 0.01);
  }
}

TEST(Surfaces, BadMeshesAreRefused) {
  SurfaceMesh m = Sphere({0, 0, 0}, 5, 8, 4);
  m.triangles.push_back({0, 1, 9999});
  EXPECT_FALSE(SurfaceTracer::Create({m}).ok());
  m = Sphere({0, 0, 0}, 5, 8, 4);
  m.vertices[3][1] = NAN;
  EXPECT_FALSE(SurfaceTracer::Create({m}).ok());
  m = Sphere({0, 0, 0}, 5, 8, 4);
  m.opacity = 0;
  EXPECT_FALSE(SurfaceTracer::Create({m}).ok());
  EXPECT_FALSE(SurfaceTracer::Create({SurfaceMesh{}}).ok());
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kTetraStl =
    "solid t\n"
    "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 10 "
    "0\nendloop\nendfacet\n"
    "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 0 0 10\nvertex 10 0 "
    "0\nendloop\nendfacet\n"
    "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 10 0\nvertex 0 0 "
    "10\nendloop\nendfacet\n"
    "facet normal 1 1 1\nouter loop\nvertex 10 0 0\nvertex 0 0 10\nvertex 0 10 "
    "0\nendloop\nendfacet\n"
    "endsolid t\n";

TEST(Surfaces, MeshFilesLoadInLps) {
  const std::string dir = TestDir();
  Write(dir + "/t.stl", kTetraStl);
  Write(dir + "/ras.stl", std::string("solid SPACE=RAS\n") + (kTetraStl + 8));
  Write(dir + "/t.obj", "# a quad\nv 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nf 1 2 3 4\n");
  Write(dir + "/t.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 5\n1 0 5\n0 1 5\n3 0 1 2\n");
  auto stl = LoadSurfaceMesh(dir + "/t.stl");
  ASSERT_TRUE(stl.ok()) << stl.status().message();
  EXPECT_EQ(stl->triangles.size(), 4u);
  EXPECT_NEAR(stl->Bounds().hi.x, 10, 1e-6);
  auto ras = LoadSurfaceMesh(dir + "/ras.stl");
  ASSERT_TRUE(ras.ok()) << ras.status().message();
  EXPECT_NEAR(ras->Bounds().lo.x, -10, 1e-6);  // x and y negated, z kept
  EXPECT_NEAR(ras->Bounds().hi.z, 10, 1e-6);
  auto obj = LoadSurfaceMesh(dir + "/t.obj");
  ASSERT_TRUE(obj.ok()) << obj.status().message();
  EXPECT_EQ(obj->triangles.size(), 2u);  // the quad, triangulated
  auto ply = LoadSurfaceMesh(dir + "/t.ply");
  ASSERT_TRUE(ply.ok()) << ply.status().message();
  EXPECT_EQ(ply->triangles.size(), 1u);
  EXPECT_NEAR(ply->Bounds().lo.z, 5, 1e-6);
  // Bad input: a clear error, never a crash.
  Write(dir + "/empty.stl", "");
  Write(dir + "/junk.ply", "ply\nthis is not a header\n");
  // OBJ vertices VTK's reader would read as 0 (a written nan, inf, an overflow, a missing one).
  Write(dir + "/nan.obj", "v 0 0 0\nv 10 0 0\nv 0 nan 0\nf 1 2 3\n");
  Write(dir + "/inf.obj", "v 0 0 0\nv 10 0 0\nv 0 10 -inf\nf 1 2 3\n");
  Write(dir + "/huge.obj", "v 0 0 0\nv 1e999 0 0\nv 0 10 0\nf 1 2 3\n");
  Write(dir + "/short.obj", "v 0 0 0\nv 10 0\nv 0 10 0\nf 1 2 3\n");
  {  // A binary STL with a NaN vertex.
    std::ofstream stl(dir + "/nan.stl", std::ios::binary);
    const std::string header(80, ' ');
    stl.write(header.data(), 80);
    const uint32_t count = 1;
    stl.write(reinterpret_cast<const char*>(&count), 4);
    const float tri[12] = {0, 0, 1, 0, 0, 0, NAN, 1, 0, 0, 1, 0};
    stl.write(reinterpret_cast<const char*>(tri), sizeof(tri));
    const uint16_t attr = 0;
    stl.write(reinterpret_cast<const char*>(&attr), 2);
  }
  for (const char* bad : {"/empty.stl", "/junk.ply", "/nan.stl", "/missing.stl", "/t.txt",
                          "/nan.obj", "/inf.obj", "/huge.obj", "/short.obj"})
    EXPECT_FALSE(LoadSurfaceMesh(dir + bad).ok()) << bad;
  const auto nanObj = LoadSurfaceMesh(dir + "/nan.obj");
  EXPECT_NE(nanObj.status().message().find("line 3"), std::string::npos)
      << nanObj.status().message();
}

TEST(Surfaces, IsosurfaceLiesOnTheSphereInWorldCoordinates) {
  PhantomSpec spec;
  spec.dims = {40, 36, 44};
  spec.spacing = {1.0, 1.3, 0.8};
  Volume v = MakePhantom(spec).value();
  Vec3 c;
  double r;
  SpherePhantomGeometry(spec, &c, &r);
  auto mesh = ExtractIsosurface(v, 127.5);
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_GT(mesh->triangles.size(), 1000u);
  for (const auto& p : mesh->vertices)
    ASSERT_NEAR(ibr::Length(Vec3(p[0], p[1], p[2]) - c), r, 1.3);  // within a voxel
  EXPECT_FALSE(ExtractIsosurface(v, 1000).ok());  // above the data: nothing, said so
}

TEST(Surfaces, LabelMapGivesOneSurfacePerLabel) {
  VolumeGeometry g;
  g.dims = {30, 20, 20};
  g.spacing = {2, 2, 2};
  Volume labels = Volume::Allocate(g, ScalarType::kUInt8).value();
  for (int k = 4; k < 16; ++k)
    for (int j = 4; j < 16; ++j)
      for (int i = 2; i < 28; ++i) labels.Set(i, j, k, i < 10 ? 1 : (i < 20 ? 7 : 3));
  labels.UpdateRange();
  auto surfaces = ExtractLabelSurfaces(labels);
  ASSERT_TRUE(surfaces.ok()) << surfaces.status().message();
  ASSERT_EQ(surfaces->size(), 3u);
  EXPECT_EQ((*surfaces)[0].name, "label 1");
  EXPECT_EQ((*surfaces)[1].name, "label 3");
  EXPECT_EQ((*surfaces)[2].name, "label 7");
  // Label 3 spans voxels 20..27 in x: world 40..54 mm, its surface within a voxel of that.
  const Box3 b = (*surfaces)[1].Bounds();
  EXPECT_NEAR(b.lo.x, 40 - 1, 1.01);
  EXPECT_NEAR(b.hi.x, 54 + 1, 1.01);
  EXPECT_NE((*surfaces)[0].colour, (*surfaces)[2].colour);
  Volume none = Volume::Allocate(g, ScalarType::kUInt8).value();
  none.UpdateRange();
  EXPECT_FALSE(ExtractLabelSurfaces(none).ok());
}

TEST(Surfaces, SurfaceSpecs) {
  auto a = ParseSurfaceSpec("liver.stl:#c08040@0.6");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->path, "liver.stl");
  EXPECT_NEAR(a->colour[0], 192 / 255.0, 1e-6);
  EXPECT_NEAR(a->opacity, 0.6, 1e-6);
  auto b = ParseSurfaceSpec("/data/vessels.vtp:vessel");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->path, "/data/vessels.vtp");
  EXPECT_TRUE(b->colourGiven);
  auto c = ParseSurfaceSpec("tumour.ply");
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c->colourGiven);
  EXPECT_FALSE(ParseSurfaceSpec("x.stl:mauve").ok());
  EXPECT_FALSE(ParseSurfaceSpec("x.stl:red@1.5").ok());
  EXPECT_FALSE(ParseSurfaceSpec(":red").ok());
}

}  // namespace
}  // namespace vol
