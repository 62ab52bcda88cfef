// Macro benchmark: R_M against VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper) on the
// same volume, transfer function, cameras, sample distance and thread count, in one run.
// Prints per-frame times, the ratio, rays per second and acceleration-structure memory, and
// writes a side-by-side PNG (left: VTK, right: R_M). Needs an X server (xvfb-run -a).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <fmt/core.h>
#include <tbb/global_control.h>
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <CLI/CLI.hpp>

#include "ibr/camera_path.h"
#include "volume/ray_caster.h"
#include "volume/volume_io.h"

namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

int Fail(const std::string& m) {
  std::fprintf(stderr, "rm_vs_vtk: %s\n", m.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"R_M against vtkFixedPointVolumeRayCastMapper, same settings, one run"};
  std::string volumePath = "/usr/share/mricron/templates/ch2.nii.gz";
  std::string tfName = "mr-skin";
  std::string out = "out/bench/rm_vs_vtk.png";
  int size = 512, frames = 12, threads = 2;
  double step = 0.5;
  cli.add_option("--volume", volumePath, "volume");
  cli.add_option("--tf", tfName, "transfer function");
  cli.add_option("--size", size, "image side")->check(CLI::Range(16, 4096));
  cli.add_option("--frames", frames, "orbit frames timed")->check(CLI::Range(1, 1000));
  cli.add_option("--threads", threads, "threads for both renderers")->check(CLI::Range(1, 256));
  cli.add_option("--step", step, "sample distance, mm, for both")->check(CLI::PositiveNumber);
  cli.add_option("--out", out, "side-by-side PNG");
  CLI11_PARSE(cli, argc, argv);

  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  auto loaded = vol::LoadVolume(volumePath);
  if (!loaded.ok()) return Fail(loaded.status().message());
  vol::Volume& v = *loaded;
  if (v.type() != vol::ScalarType::kUInt8 && v.type() != vol::ScalarType::kInt16 &&
      v.type() != vol::ScalarType::kUInt16)
    return Fail("the VTK comparison takes integer volumes");
  auto tfLoaded = vol::LoadTransferFunction(tfName);
  if (!tfLoaded.ok()) return Fail(tfLoaded.status().message());
  vol::TransferFunction tf = tfLoaded->Resolved(v.minValue(), v.maxValue());
  const auto& g = v.geometry();

  // ---- VTK scene: the same voxels (no copy), placed in LPS world by the prop's matrix -------
  vtkNew<vtkImageData> image;
  image->SetDimensions(g.dims[0], g.dims[1], g.dims[2]);
  image->SetSpacing(g.spacing.x, g.spacing.y, g.spacing.z);
  image->SetOrigin(0, 0, 0);
  vtkSmartPointer<vtkDataArray> scalars;
  if (v.type() == vol::ScalarType::kUInt8) {
    auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
    a->SetArray(v.data<uint8_t>(), static_cast<vtkIdType>(v.VoxelCount()), 1);
    scalars = a;
  } else {
    scalars = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(
        v.type() == vol::ScalarType::kInt16 ? VTK_SHORT : VTK_UNSIGNED_SHORT));
    scalars->SetVoidArray(v.raw(), static_cast<vtkIdType>(v.VoxelCount()), 1);
  }
  image->GetPointData()->SetScalars(scalars);
  vtkNew<vtkMatrix4x4> worldFromImage;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) worldFromImage->SetElement(r, c, g.direction.m[r][c]);
    worldFromImage->SetElement(r, 3, g.origin[r]);
  }
  vtkNew<vtkPiecewiseFunction> opacity;
  for (const auto& p : tf.opacity) opacity->AddPoint(p.x, p.a);
  vtkNew<vtkColorTransferFunction> color;
  for (const auto& p : tf.color) color->AddRGBPoint(p.x, p.r, p.g, p.b);
  vtkNew<vtkVolumeProperty> property;
  property->SetScalarOpacity(opacity);
  property->SetColor(color);
  property->SetScalarOpacityUnitDistance(tf.opacityUnitDistance);
  property->SetInterpolationTypeToLinear();
  property->SetShade(tf.shading.enabled);
  property->SetAmbient(tf.shading.ambient);
  property->SetDiffuse(tf.shading.diffuse);
  property->SetSpecular(tf.shading.specular);
  property->SetSpecularPower(tf.shading.specularPower);
  vtkNew<vtkFixedPointVolumeRayCastMapper> mapper;
  mapper->SetInputData(image);
  mapper->AutoAdjustSampleDistancesOff();
  mapper->LockSampleDistanceToInputSpacingOff();
  mapper->SetSampleDistance(step);
  mapper->SetImageSampleDistance(1.0);
  mapper->SetNumberOfThreads(threads);
  vtkNew<vtkVolume> prop;
  prop->SetMapper(mapper);
  prop->SetProperty(property);
  prop->SetUserMatrix(worldFromImage);
  vtkNew<vtkRenderer> renderer;
  renderer->AddVolume(prop);
  renderer->SetBackground(0, 0, 0);
  renderer->AutomaticLightCreationOff();
  vol::RenderSettings settings;
  settings.sampleDistance = step;
  ibr::Vec3 L = ibr::Normalize(settings.sceneLight);
  ibr::Box3 bounds = g.WorldBounds();
  ibr::Vec3 c = bounds.Center();
  vtkNew<vtkLight> light;  // the same scene-fixed directional light
  light->SetLightTypeToSceneLight();
  light->SetPositional(false);
  light->SetFocalPoint(c.x, c.y, c.z);
  light->SetPosition(c.x + L.x, c.y + L.y, c.z + L.z);
  renderer->AddLight(light);
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(size, size);
  window->AddRenderer(renderer);

  auto caster = vol::RayCaster::Create(v, tfLoaded.value(), settings);
  if (!caster.ok()) return Fail(caster.status().message());
  // R_M's reference sample path, one sample at a time (the same bits), timed in the same loop.
  vol::RenderSettings oneAtATime = settings;
  oneAtATime.sampleBatches = false;
  auto single = vol::RayCaster::Create(v, tfLoaded.value(), oneAtATime);
  if (!single.ok()) return Fail(single.status().message());
  // And with every ray started where it enters the grid (no entry depths; the same bits).
  vol::RenderSettings fromGrid = settings;
  fromGrid.entryDepths = false;
  auto gridStart = vol::RayCaster::Create(v, tfLoaded.value(), fromGrid);
  if (!gridStart.ok()) return Fail(gridStart.status().message());
  ibr::OrbitParams orbit;
  orbit.frames = frames;
  auto path = ibr::GenerateOrbit(orbit, bounds, size, size);
  if (!path.ok()) return Fail(path.status().message());

  fmt::print("volume {} {}x{}x{} {}, {}x{} pixels, sample distance {} mm, {} threads, tf {}\n",
             volumePath, g.dims[0], g.dims[1], g.dims[2], vol::ScalarTypeName(v.type()), size, size,
             step, threads, tfName);
  fmt::print("frame   vtk_ms    rm_ms   ratio(vtk/rm)   rm_one_at_a_time_ms   rm_from_grid_ms\n");
  double vtkTotal = 0, rmTotal = 0, vtkFirst = 0, singleTotal = 0, gridTotal = 0;
  std::vector<unsigned char> vtkPixels;
  ibr::Frame lastOurs(ibr::Camera::FromPose(path->poses[0]).value());
  for (int i = 0; i <= frames; ++i) {
    // Frame "-1" warms VTK up (gradient tables) and is reported apart.
    const ibr::CameraPose& pose = path->poses[i == 0 ? 0 : i - 1];
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->SetPosition(pose.eye.x, pose.eye.y, pose.eye.z);
    cam->SetFocalPoint(pose.target.x, pose.target.y, pose.target.z);
    cam->SetViewUp(pose.up.x, pose.up.y, pose.up.z);
    cam->SetViewAngle(pose.fovYDegrees);
    renderer->ResetCameraClippingRange();
    auto a = Clock::now();
    window->Render();
    auto b = Clock::now();
    if (i == 0) {
      vtkFirst = Ms(a, b);
      continue;
    }
    ibr::Frame ours(ibr::Camera::FromPose(pose).value());
    auto e = Clock::now();
    (*caster)->RenderFrame(&ours);
    auto f = Clock::now();
    ibr::Frame reference(ours.camera);
    auto g = Clock::now();
    (*single)->RenderFrame(&reference);
    auto h = Clock::now();
    if (reference.color != ours.color || reference.depth != ours.depth)
      return Fail(fmt::format("frame {}: batched samples differ from one at a time", i - 1));
    ibr::Frame fromGridFrame(ours.camera);
    auto j = Clock::now();
    (*gridStart)->RenderFrame(&fromGridFrame);
    auto k = Clock::now();
    if (fromGridFrame.color != ours.color || fromGridFrame.depth != ours.depth)
      return Fail(fmt::format("frame {}: entry depths change the frame", i - 1));
    double vt = Ms(a, b), rt = Ms(e, f), st = Ms(g, h), gt = Ms(j, k);
    vtkTotal += vt;
    rmTotal += rt;
    singleTotal += st;
    gridTotal += gt;
    fmt::print("{:5d} {:8.1f} {:8.1f} {:8.2f} {:12.1f} {:12.1f}\n", i - 1, vt, rt, vt / rt, st, gt);
    if (i == 1) {
      vtkPixels.resize(static_cast<size_t>(size) * size * 3);
      unsigned char* pixels = window->GetPixelData(0, 0, size - 1, size - 1, /*front=*/0);
      std::memcpy(vtkPixels.data(), pixels, vtkPixels.size());
      delete[] pixels;
      lastOurs = ours;
    }
  }
  double vtkMean = vtkTotal / frames, rmMean = rmTotal / frames;
  fmt::print("VTK first frame (builds its tables) {:.1f} ms\n", vtkFirst);
  fmt::print("mean: VTK {:.1f} ms, R_M {:.1f} ms per frame; R_M is {:.2f}x VTK's speed\n", vtkMean,
             rmMean, vtkMean / rmMean);
  fmt::print(
      "R_M one sample at a time {:.1f} ms per frame (same pixels); batches are {:.2f}x faster\n",
      singleTotal / frames, singleTotal / rmTotal);
  fmt::print(
      "R_M with rays from the grid {:.1f} ms per frame (same pixels); entry depths are {:.2f}x "
      "faster\n",
      gridTotal / frames, gridTotal / rmTotal);
  fmt::print("R_M {:.2f} Mrays/s; acceleration structures {:.2f} MiB = {:.2f}% of the volume\n",
             size * size / (rmMean * 1e3), (*caster)->AccelerationBytes() / 1048576.0,
             100.0 * (*caster)->AccelerationBytes() / v.ByteSize());

  // Side by side: VTK (rows bottom-up) on the left, R_M on the right.
  std::vector<unsigned char> sheet(static_cast<size_t>(size) * 2 * size * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const unsigned char* s = &vtkPixels[(static_cast<size_t>(size - 1 - y) * size + x) * 3];
      unsigned char* d = &sheet[(static_cast<size_t>(y) * 2 * size + x) * 3];
      std::memcpy(d, s, 3);
      const ibr::Rgba8& o = lastOurs.color[static_cast<size_t>(y) * size + x];
      unsigned char* d2 = &sheet[(static_cast<size_t>(y) * 2 * size + size + x) * 3];
      d2[0] = o.r;
      d2[1] = o.g;
      d2[2] = o.b;
    }
  std::string dir = out.substr(0, out.find_last_of('/'));
  if (dir != out) std::system(("mkdir -p '" + dir + "'").c_str());
  auto img = OIIO::ImageOutput::create(out);
  OIIO::ImageSpec spec(2 * size, size, 3, OIIO::TypeDesc::UINT8);
  if (!img || !img->open(out, spec) || !img->write_image(OIIO::TypeDesc::UINT8, sheet.data()))
    return Fail("cannot write " + out);
  img->close();
  fmt::print("wrote {} (left VTK, right R_M, frame 0)\n", out);
  return 0;
}
