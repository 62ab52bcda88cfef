// `ibrac render`: a camera path rendered by R_M to PNG and EXR depth.
#include "app/cli/command_line.h"

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "app/output/png_writer.h"
#include "app/pipeline/frame_io.h"
#include "app/pipeline/scene_setup.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/stopwatch.h"
#include "volume/ray_caster.h"
#include "volume/transfer_function.h"

namespace app {

namespace fs = std::filesystem;
using ibr::Clock;

namespace {

// ---- render -------------------------------------------------------------------------------
struct RenderOptions {
  std::string volume = kDefaultVolume;
  std::string series;
  std::string path;  // empty: a default orbit
  int frames = 24;   // for the default orbit
  std::string size;
  std::string tf = "mr-skin";
  SurfaceOptions surfaces;
  std::string out;
  double step = 0;
  std::string light = "scene";
  bool depth = true;
  bool stats = false;
};

double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

ibr::Status RunRender(const RenderOptions& o) {
  int w = 0, h = 0;
  if (!o.size.empty() && !ParseSize(o.size, &w, &h))
    return Usage("--size must be WxH with sides in 1.." + std::to_string(ibr::kMaxImageSide));
  if (o.light != "scene" && o.light != "camera") return Usage("--light must be scene or camera");
  auto t0 = Clock::now();
  IBR_ASSIGN_OR_RETURN(vol::Volume v, ReadVolume(o.volume, o.series));
  double loadMs = ibr::MsSince(t0);
  IBR_ASSIGN_OR_RETURN(vol::TransferFunction tf, vol::LoadTransferFunction(o.tf));
  ibr::Box3 bounds = v.geometry().WorldBounds();
  ibr::CameraPath path;
  if (o.path.empty()) {
    ibr::OrbitParams orbit;
    orbit.frames = o.frames;
    IBR_ASSIGN_OR_RETURN(path, ibr::GenerateOrbit(orbit, bounds, w ? w : 512, h ? h : 512));
  } else {
    IBR_ASSIGN_OR_RETURN(path, ibr::LoadCameraPath(o.path, bounds, w, h));
  }
  vol::RenderSettings settings;
  settings.sampleDistance = o.step;
  settings.light = o.light == "camera" ? vol::LightMode::kCamera : vol::LightMode::kScene;
  auto t1 = Clock::now();
  IBR_ASSIGN_OR_RETURN(auto surfaces, MakeSurfaces(o.surfaces, v));
  IBR_ASSIGN_OR_RETURN(auto caster, vol::RayCaster::Create(v, tf, settings, surfaces));
  double setupMs = ibr::MsSince(t1);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Usage("cannot create " + o.out + ": " + ec.message());
  fmt::print(
      "volume {} ({}x{}x{} {}), loaded in {:.0f} ms; R_M set-up {:.0f} ms; "
      "sample distance {:.4g} mm; {} frames\n",
      o.volume, v.dims()[0], v.dims()[1], v.dims()[2], vol::ScalarTypeName(v.type()), loadMs,
      setupMs, caster->sampleDistance(), path.poses.size());
  if (surfaces)
    fmt::print("surfaces: {} with {} triangles\n", surfaces->meshes().size(),
               surfaces->TriangleCount());
  double totalMs = 0;
  for (size_t i = 0; i < path.poses.size(); ++i) {
    IBR_ASSIGN_OR_RETURN(ibr::Camera camera, ibr::Camera::FromPose(path.poses[i]));
    ibr::Frame frame(camera);
    caster->stats().Reset();
    auto f0 = Clock::now();
    caster->RenderFrame(&frame);
    double ms = ibr::MsSince(f0);
    totalMs += ms;
    std::string base = (fs::path(o.out) / fmt::format("frame_{:04d}", i)).string();
    IBR_RETURN_IF_ERROR(WritePng(frame, base + ".png"));
    if (o.depth) IBR_RETURN_IF_ERROR(WriteDepthExr(frame, base + "_depth.exr"));
    fmt::print("frame {:4d}  {:8.1f} ms  {}x{}  crc {:08x}", i, ms, frame.width(), frame.height(),
               ibr::FrameChecksum(frame));
    if (o.stats) {
      auto& s = caster->stats();
      fmt::print(
          "  samples/ray {:.1f}  shaded/ray {:.1f}  empty-space skips/ray {:.1f}  empty rays "
          "{:.1f}%",
          double(s.samples) / s.rays, double(s.shadedSamples) / s.rays,
          double(s.emptySkips) / s.rays, 100.0 * double(s.emptyRays) / s.rays);
    }
    fmt::print("\n");
    std::fflush(stdout);
  }
  fmt::print("mean {:.1f} ms per frame over {} frames; wrote {}\n", totalMs / path.poses.size(),
             path.poses.size(), o.out);
  if (o.stats)
    fmt::print(
        "peak memory {:.0f} MiB; volume {:.0f} MiB; acceleration structures {:.2f} MiB "
        "({:.2f}% of the volume)\n",
        PeakRssMiB(), v.ByteSize() / 1048576.0, caster->AccelerationBytes() / 1048576.0,
        100.0 * caster->AccelerationBytes() / v.ByteSize());
  return ibr::Status::Ok();
}

}  // namespace

void AddRenderCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<RenderOptions>();
  auto* cmd = cli->add_subcommand("render", "render a camera path with R_M to PNG + EXR depth");
  cmd->add_option("volume", o->volume, "volume file or DICOM folder")->required();
  cmd->add_option("--series", o->series, "DICOM series UID");
  cmd->add_option("--path", o->path, "camera path JSON (default: an orbit)");
  cmd->add_option("--frames", o->frames, "frames of the default orbit")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--size", o->size, "image size WxH (overrides the path's)");
  cmd->add_option("--tf", o->tf, "transfer function: preset or JSON file");
  AddSurfaces(cmd, &o->surfaces);
  cmd->add_option("--step", o->step, "sample distance in mm (0: half the smallest spacing)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--light", o->light, "light fixed to the scene or the camera");
  cmd->add_flag("!--no-depth", o->depth, "skip the EXR depth files");
  cmd->add_flag("--stats", o->stats, "print renderer counters and peak memory");
  cmd->add_option("--out", o->out, "output folder")->required();
  OnChosen(cmd, chosen, [o] { return Exit(RunRender(*o)); });
}

}  // namespace app
