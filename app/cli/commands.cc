#include "app/cli/commands.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/core.h>
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/archive_commands.h"
#include "app/cli/connect_command.h"
#include "app/cli/decode_command.h"
#include "app/eval/compare.h"
#include "app/eval/simulate.h"
#include "app/output/file_output.h"
#include "app/output/png_writer.h"
#include "app/pipeline/frame_io.h"
#include "app/remote/remote.h"
#include "codec/archive.h"
#include "codec/residual_coder.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/stopwatch.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"
#include "volume/transfer_function.h"
#include "volume/volume_io.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using ibr::Clock;

// The bundled default: the real MR head of Debian's mricron-data package.
constexpr const char* kDefaultVolume = "/usr/share/mricron/templates/ch2.nii.gz";

struct CommandError {
  std::string message;
};

template <typename T>
T Unwrap(ibr::StatusOr<T> v) {
  if (!v.ok()) throw CommandError{v.status().message()};
  return std::move(v).value();
}
void Check(const ibr::Status& s) {
  if (!s.ok()) throw CommandError{s.message()};
}

double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

bool ParseSize(const std::string& s, int* w, int* h) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    return false;
  if (a < 1 || b < 1 || a > ibr::kMaxImageSide || b > ibr::kMaxImageSide) return false;
  *w = a;
  *h = b;
  return true;
}

bool ParseVec(const std::string& s, ibr::Vec3* v) {
  char extra = 0;
  return std::sscanf(s.c_str(), "%lf,%lf,%lf%c", &v->x, &v->y, &v->z, &extra) == 3;
}

vol::Volume LoadOrDie(const std::string& path, const std::string& series) {
  return Unwrap(ReadVolume(path, series));
}

// ---- info ---------------------------------------------------------------------------------
struct InfoOptions {
  std::string volume;
  std::string series;
  bool json = false;
};

void RunInfo(const InfoOptions& o) {
  vol::Volume v = LoadOrDie(o.volume, o.series);
  const auto& g = v.geometry();
  ibr::Box3 b = g.WorldBounds();
  if (o.json) {
    nlohmann::json j;
    j["file"] = o.volume;
    j["dims"] = {g.dims[0], g.dims[1], g.dims[2]};
    j["spacing"] = {g.spacing.x, g.spacing.y, g.spacing.z};
    j["origin"] = {g.origin.x, g.origin.y, g.origin.z};
    j["direction"] = {{g.direction.m[0][0], g.direction.m[0][1], g.direction.m[0][2]},
                      {g.direction.m[1][0], g.direction.m[1][1], g.direction.m[1][2]},
                      {g.direction.m[2][0], g.direction.m[2][1], g.direction.m[2][2]}};
    j["shearDegrees"] = g.ShearDegrees();
    j["bounds"] = {{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}};
    j["scalarType"] = vol::ScalarTypeName(v.type());
    j["range"] = {v.minValue(), v.maxValue()};
    j["bytes"] = v.ByteSize();
    j["fingerprint"] = fmt::format("{:016x}", v.Fingerprint());
    std::cout << j.dump(1) << "\n";
    return;
  }
  fmt::print("file        {}\n", o.volume);
  fmt::print("dimensions  {} x {} x {}\n", g.dims[0], g.dims[1], g.dims[2]);
  fmt::print("spacing     {:.6g} x {:.6g} x {:.6g} mm\n", g.spacing.x, g.spacing.y, g.spacing.z);
  fmt::print("origin      ({:.6g}, {:.6g}, {:.6g}) mm, LPS\n", g.origin.x, g.origin.y, g.origin.z);
  for (int r = 0; r < 3; ++r)
    fmt::print("{}  [{:9.6f} {:9.6f} {:9.6f}]\n", r == 0 ? "direction " : "          ",
               g.direction.m[r][0], g.direction.m[r][1], g.direction.m[r][2]);
  if (g.ShearDegrees() > 0.01)
    fmt::print("sheared     {:.3g} degrees (gantry tilt: the slices keep their positions)\n",
               g.ShearDegrees());
  fmt::print("bounds      ({:.6g}, {:.6g}, {:.6g}) .. ({:.6g}, {:.6g}, {:.6g}) mm\n", b.lo.x,
             b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z);
  fmt::print("scalars     {}, range [{:.6g}, {:.6g}]\n", vol::ScalarTypeName(v.type()),
             v.minValue(), v.maxValue());
  fmt::print("size        {:.1f} MiB\n", v.ByteSize() / 1048576.0);
}

// ---- render -------------------------------------------------------------------------------
struct RenderOptions {
  std::string volume = kDefaultVolume;
  std::string series;
  std::string path;  // empty: a default orbit
  int frames = 24;   // for the default orbit
  std::string size;
  std::string tf = "mr-skin";
  std::string out;
  double step = 0;
  std::string light = "scene";
  bool depth = true;
  bool stats = false;
};

void RunRender(const RenderOptions& o) {
  int w = 0, h = 0;
  if (!o.size.empty() && !ParseSize(o.size, &w, &h))
    throw CommandError{"--size must be WxH with sides in 1.." + std::to_string(ibr::kMaxImageSide)};
  if (o.light != "scene" && o.light != "camera")
    throw CommandError{"--light must be scene or camera"};
  auto t0 = Clock::now();
  vol::Volume v = LoadOrDie(o.volume, o.series);
  double loadMs = ibr::MsSince(t0);
  vol::TransferFunction tf = Unwrap(vol::LoadTransferFunction(o.tf));
  ibr::Box3 bounds = v.geometry().WorldBounds();
  ibr::CameraPath path;
  if (o.path.empty()) {
    ibr::OrbitParams orbit;
    orbit.frames = o.frames;
    path = Unwrap(ibr::GenerateOrbit(orbit, bounds, w ? w : 512, h ? h : 512));
  } else {
    path = Unwrap(ibr::LoadCameraPath(o.path, bounds, w, h));
  }
  vol::RenderSettings settings;
  settings.sampleDistance = o.step;
  settings.light = o.light == "camera" ? vol::LightMode::kCamera : vol::LightMode::kScene;
  auto t1 = Clock::now();
  auto caster = Unwrap(vol::RayCaster::Create(v, tf, settings));
  double setupMs = ibr::MsSince(t1);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw CommandError{"cannot create " + o.out + ": " + ec.message()};
  fmt::print(
      "volume {} ({}x{}x{} {}), loaded in {:.0f} ms; R_M set-up {:.0f} ms; "
      "sample distance {:.4g} mm; {} frames\n",
      o.volume, v.dims()[0], v.dims()[1], v.dims()[2], vol::ScalarTypeName(v.type()), loadMs,
      setupMs, caster->sampleDistance(), path.poses.size());
  double totalMs = 0;
  for (size_t i = 0; i < path.poses.size(); ++i) {
    ibr::Frame frame(Unwrap(ibr::Camera::FromPose(path.poses[i])));
    caster->stats().Reset();
    auto f0 = Clock::now();
    caster->RenderFrame(&frame);
    double ms = ibr::MsSince(f0);
    totalMs += ms;
    std::string base = (fs::path(o.out) / fmt::format("frame_{:04d}", i)).string();
    Check(WritePng(frame, base + ".png"));
    if (o.depth) Check(WriteDepthExr(frame, base + "_depth.exr"));
    fmt::print("frame {:4d}  {:8.1f} ms  {}x{}  crc {:08x}", i, ms, frame.width(), frame.height(),
               ibr::FrameChecksum(frame));
    if (o.stats) {
      auto& s = caster->stats();
      fmt::print("  samples/ray {:.1f}  shaded/ray {:.1f}  skipped cells/ray {:.1f}",
                 double(s.samples) / s.rays, double(s.shadedSamples) / s.rays,
                 double(s.skippedCells) / s.rays);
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
}

// ---- path ---------------------------------------------------------------------------------
struct PathOptions {
  std::string kind;
  std::string volume = kDefaultVolume;
  std::string series;
  int frames = 60;
  std::string size = "512x512";
  double fov = 30;
  // orbit
  double degrees = 360, elevation = 15, distance = 3.0;
  std::string axis = "0,0,1";
  // zoom
  double start = 4.0, end = 1.5;
  std::string direction = "0,-1,0", up = "0,0,1";
  // keyframes: eye positions relative to the centre, in bounding radii
  std::vector<std::string> keys;
  std::string out;
};

void RunPath(const PathOptions& o) {
  int w, h;
  if (!ParseSize(o.size, &w, &h)) throw CommandError{"--size must be WxH"};
  vol::Volume v = LoadOrDie(o.volume, o.series);
  ibr::Box3 bounds = v.geometry().WorldBounds();
  ibr::CameraPath path;
  if (o.kind == "orbit") {
    ibr::OrbitParams p;
    p.frames = o.frames;
    p.degrees = o.degrees;
    p.elevationDegrees = o.elevation;
    p.distance = o.distance;
    p.fovYDegrees = o.fov;
    if (!ParseVec(o.axis, &p.axis)) throw CommandError{"--axis must be x,y,z"};
    path = Unwrap(ibr::GenerateOrbit(p, bounds, w, h));
  } else if (o.kind == "zoom") {
    ibr::ZoomParams p;
    p.frames = o.frames;
    p.start = o.start;
    p.end = o.end;
    p.fovYDegrees = o.fov;
    if (!ParseVec(o.direction, &p.direction) || !ParseVec(o.up, &p.up))
      throw CommandError{"--direction and --up must be x,y,z"};
    path = Unwrap(ibr::GenerateZoom(p, bounds, w, h));
  } else {
    ibr::KeyframeParams p;
    p.frames = o.frames;
    p.fovYDegrees = o.fov;
    for (const auto& k : o.keys) {
      ibr::KeyframeParams::Key key;
      if (!ParseVec(k, &key.eye)) throw CommandError{"--key must be x,y,z (bounding radii)"};
      p.keys.push_back(key);
    }
    path = Unwrap(ibr::GenerateKeyframes(p, bounds, w, h));
  }
  std::string text = ibr::CameraPathToJson(path);
  if (o.out.empty()) {
    std::cout << text;
  } else {
    Check(WriteTextReplacing(o.out, text));
  }
}

// ---- phantom ------------------------------------------------------------------------------
struct PhantomOptions {
  std::string kind;
  std::string size;
  std::string spacing;
  bool oblique = false;
  std::string out;
  std::string dicomSeries = "1.2.826.0.1.3680043.2.1125.1";
};

void RunPhantom(const PhantomOptions& o) {
  vol::PhantomSpec spec;
  spec.kind = Unwrap(vol::ParsePhantomKind(o.kind));
  if (spec.kind == vol::PhantomKind::kVisibleHumanCt) {
    spec.dims = {512, 512, 1871};
    spec.spacing = {0.9375, 0.9375, 1.0};
  } else if (spec.kind == vol::PhantomKind::kHead) {
    spec.dims = {128, 128, 128};
    spec.spacing = {1.75, 1.75, 1.75};
  }
  if (!o.size.empty()) {
    int a, b, c;
    char x1, x2, extra;
    int n = std::sscanf(o.size.c_str(), "%d%c%d%c%d%c", &a, &x1, &b, &x2, &c, &extra);
    if (n == 1) {
      spec.dims = {a, a, a};
    } else if (n == 5 && x1 == 'x' && x2 == 'x') {
      spec.dims = {a, b, c};
    } else {
      throw CommandError{"--size must be N or NXxNYxNZ"};
    }
  }
  if (!o.spacing.empty() && !ParseVec(o.spacing, &spec.spacing))
    throw CommandError{"--spacing must be x,y,z (mm)"};
  if (o.oblique) spec.direction = vol::ObliqueDirection();
  auto t0 = Clock::now();
  vol::Volume v = Unwrap(vol::MakePhantom(spec));
  double ms = ibr::MsSince(t0);
  if (fs::path(o.out).extension().empty() || fs::is_directory(o.out))
    Check(vol::WriteDicomSeries(v, o.out, o.dicomSeries, "ibrac " + o.kind + " phantom"));
  else
    Check(vol::WriteVolume(v, o.out));
  fmt::print("phantom {} {}x{}x{} {} generated in {:.0f} ms, written to {}\n", o.kind, v.dims()[0],
             v.dims()[1], v.dims()[2], vol::ScalarTypeName(v.type()), ms, o.out);
}

// What the subcommand on the command line runs, set while parsing (CLI11 calls the callback of
// the subcommand it parsed); it keeps the subcommand's options alive.
using Runner = std::function<int()>;
template <typename F>
void OnChosen(CLI::App* cmd, Runner* chosen, F run) {
  cmd->callback([chosen, run] { *chosen = run; });
}

// Options shared by simulate, encode, compare, sweep and serve: the scene, the path and the
// encoder's settings.
void AddScene(CLI::App* cmd, SceneOptions* o, bool volumeRequired = true) {
  cmd->add_option("volume", o->volume, "volume file or DICOM folder")->required(volumeRequired);
  cmd->add_option("--series", o->series, "DICOM series UID");
  cmd->add_option("--path", o->path, "camera path JSON (default: a generated orbit or zoom)");
  cmd->add_option("--generator", o->generator, "orbit or zoom, without --path")
      ->check(CLI::IsMember({"orbit", "zoom"}));
  cmd->add_option("--frames", o->frames, "frames of the generated path")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--degrees", o->degrees, "degrees the generated orbit turns (default 360)");
  cmd->add_option("--size", o->size, "image size WxH");
  cmd->add_option("--tf", o->tf, "transfer function: preset or JSON file");
  cmd->add_option("--depth-quantum", o->depthQuantum,
                  "I-frame depth quantum, mm: a power of two from 1/64 to 1 (default 1/8)");
  cmd->add_option("--opacity-scale", o->opacityScale, "multiply the transfer function's opacities");
  cmd->add_option("--level-shift", o->levelShift, "move the transfer function along the data axis");
  cmd->add_option("--step", o->step, "R_M sample distance, mm")->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--light", o->light, "scene or camera");
  cmd->add_option("--threshold", o->threshold, "concavity threshold, mm (0: one voxel)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--connectivity", o->connectivity,
                  "when neighbouring samples are joined: surface (the gap continues the local "
                  "slope, default) or paper (the raw depth difference)")
      ->check(CLI::IsMember({"paper", "surface"}));
  cmd->add_option("--front-rule", o->frontRule,
                  "on (default): a ray through the faint matter in front of an I-frame's depth is "
                  "not a definite miss; off: the paper's rule")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--iframe-every", o->iframeEvery, "a new I-frame every N frames")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--references", o->references,
                  "over a known path (encode, simulate, compare): both (default: a frame between "
                  "two I-frames is predicted from both) or newest (the newest I-frame, as live)")
      ->check(CLI::IsMember({"both", "newest"}));
  cmd->add_option("--schedule", o->schedule,
                  "fixed (default: an I-frame every --iframe-every frames) or cost (as soon as the "
                  "last residual cost more than the cycle's average, the I-frame at --iframe-cost; "
                  "--iframe-every the longest cycle; live sessions and --references newest)")
      ->check(CLI::IsMember({"fixed", "cost"}));
  cmd->add_option("--iframe-cost", o->iframeCost,
                  "what an I-frame costs in residual pixels per pixel (default 0.75)")
      ->check(CLI::Range(0.001, 1000.0));
  cmd->add_option("--iframe-threshold", o->iframeThreshold,
                  "a new I-frame when the residual passes this fraction")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--iframe-step", o->iframeStep,
                  "I-frame colour quantization step (1: lossless, 2..32: lossy)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--max-error", o->maxError,
                  "error-bounded mode: correct every pixel further than this from the full "
                  "render (0: exact; renders every frame fully)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--hint-margin", o->hintMargin,
                  "start residual rays at the walk's hint minus this (mm); < 0: exact");
}

// The coding and the video coding's knobs, shared by encode and serve.
void AddVideo(CLI::App* cmd, std::string* coding, VideoOptions* video) {
  cmd->add_option("--coding", *coding,
                  "paper (lossless I-frames and residual, format v1) or video (AV1 with "
                  "R_I's warp as a reference, format v2)")
      ->check(CLI::IsMember({"paper", "video"}));
  cmd->add_option("--quality", video->quality,
                  "video: AV1 constant-quality level, 0 best .. 63 (default 32)")
      ->check(CLI::Range(0, 63));
  cmd->add_option("--bitrate", video->bitrateKbps,
                  "video: hold the colour near this many kbit/s at --fps frames a second (rate "
                  "control, the low-delay coding; --quality is where it starts)")
      ->check(CLI::Range(1.0, 1e7));
  cmd->add_option("--fps", video->fps, "video: the frame rate --bitrate assumes (default 30)")
      ->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--speed", video->speed, "video: libaom cpu-used 0..8 (default 4)")
      ->check(CLI::Range(0, 8));
  cmd->add_option("--anchor-every", video->anchorEvery,
                  "video: send a frame's depth every N frames (default 6)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option(
         "--layout", video->layout,
         "video: gbr444, ycocg444, ycocg420 or ycocg-r10 (reversible YCoCg-R, 10-bit; the default)")
      ->check(CLI::IsMember({"gbr444", "ycocg444", "ycocg420", "ycocg-r10"}));
  cmd->add_flag("!--no-warp", video->warp,
                "video: plain AV1, no warp offered (the ablation's baseline)");
  cmd->add_option("--warp-min-degrees", video->warpMinDegrees,
                  "video: offer the warp only while the camera moves at least this much a "
                  "frame (default 6 for encode, 0 for serve: always)")
      ->check(CLI::Range(0.0, 360.0));
  cmd->add_option("--depth-quality", video->depthQuality,
                  "video: AV1 quantizer of the anchors' depth, 0..63 (default -1: "
                  "quality + 24, at most 63)")
      ->check(CLI::Range(-1, 63));
  cmd->add_flag("--lossless-depth", video->losslessDepth,
                "video: the anchors' depth as lossless planes");
  cmd->add_flag("!--no-predicted-references", video->predictedReferences,
                "video: only anchors (frames with depth sent) are warped from");
}

void AddInfoCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<InfoOptions>();
  auto* cmd = cli->add_subcommand(
      "info",
      "describe a volume (dimensions, spacing, bounds, range) or an .ibrac archive "
      "(per frame: type, reference, residual pixels, bytes, bits per pixel, checksum)");
  cmd->add_option("volume", o->volume, "volume file, DICOM folder or .ibrac archive")->required();
  cmd->add_option("--series", o->series, "DICOM series UID when the folder holds several");
  cmd->add_flag("--json", o->json, "print JSON");
  OnChosen(cmd, chosen, [o] {
    if (codec::IsArchiveFile(o->volume)) return RunArchiveInfo(o->volume, o->json);
    RunInfo(*o);
    return 0;
  });
}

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
  cmd->add_option("--step", o->step, "sample distance in mm (0: half the smallest spacing)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--light", o->light, "light fixed to the scene or the camera");
  cmd->add_flag("!--no-depth", o->depth, "skip the EXR depth files");
  cmd->add_flag("--stats", o->stats, "print renderer counters and peak memory");
  cmd->add_option("--out", o->out, "output folder")->required();
  OnChosen(cmd, chosen, [o] {
    RunRender(*o);
    return 0;
  });
}

void AddPathCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<PathOptions>();
  auto* cmd = cli->add_subcommand("path", "generate a camera path JSON");
  cmd->add_option("kind", o->kind, "orbit, zoom or keyframes")
      ->required()
      ->check(CLI::IsMember({"orbit", "zoom", "keyframes"}));
  cmd->add_option("--volume", o->volume, "volume whose bounds the path is relative to");
  cmd->add_option("--series", o->series, "DICOM series UID");
  cmd->add_option("--frames", o->frames, "number of frames")->check(CLI::Range(1, 1000000));
  cmd->add_option("--size", o->size, "image size WxH");
  cmd->add_option("--fov", o->fov, "vertical field of view, degrees");
  cmd->add_option("--degrees", o->degrees, "orbit: total angle");
  cmd->add_option("--axis", o->axis, "orbit: axis x,y,z (LPS)");
  cmd->add_option("--elevation", o->elevation, "orbit: degrees above the orbit plane");
  cmd->add_option("--distance", o->distance, "orbit: distance in bounding radii");
  cmd->add_option("--start", o->start, "zoom: start distance in bounding radii");
  cmd->add_option("--end", o->end, "zoom: end distance in bounding radii");
  cmd->add_option("--direction", o->direction, "zoom: centre-to-eye direction x,y,z");
  cmd->add_option("--up", o->up, "zoom: up x,y,z");
  cmd->add_option("--key", o->keys, "keyframes: eye x,y,z relative to the centre in radii");
  cmd->add_option("-o,--out", o->out, "output file (default: stdout)");
  OnChosen(cmd, chosen, [o] {
    RunPath(*o);
    return 0;
  });
}

void AddPhantomCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<PhantomOptions>();
  auto* cmd = cli->add_subcommand("phantom", "generate a synthetic phantom volume");
  cmd->add_option("kind", o->kind, "sphere, slab, notch, head or vhct")->required();
  cmd->add_option("--size", o->size, "N or NXxNYxNZ voxels");
  cmd->add_option("--spacing", o->spacing, "voxel spacing x,y,z in mm");
  cmd->add_flag("--oblique", o->oblique, "rotate the grid (an oblique acquisition)");
  cmd->add_option("--dicom-series", o->dicomSeries, "series UID for a DICOM folder");
  cmd->add_option("--out", o->out, "file (.nii[.gz] .nrrd .mha .vti) or DICOM folder")->required();
  OnChosen(cmd, chosen, [o] {
    RunPhantom(*o);
    return 0;
  });
}

void AddTfCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<std::pair<std::string, std::string>>();  // preset, output file
  auto* cmd = cli->add_subcommand("tf", "print a transfer-function preset (or file) as JSON");
  cmd->add_option("preset", o->first, "preset name or JSON file")->required();
  cmd->add_option("-o,--out", o->second, "output file (default: stdout)");
  OnChosen(cmd, chosen, [o] {
    std::string text = vol::TransferFunctionToJson(Unwrap(vol::LoadTransferFunction(o->first)));
    if (o->second.empty()) {
      std::cout << text;
    } else {
      Check(WriteTextReplacing(o->second, text));
    }
    return 0;
  });
}

void AddSimulateCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<SimulateOptions>();
  auto* cmd = cli->add_subcommand(
      "simulate",
      "encode a path in memory, decode it without the volume, check bit-exactness, "
      "measure residual, PSNR and speed against full R_M renders");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "write final frames and plate1.png here");
  cmd->add_option("--json", o->json, "write per-frame figures as JSON");
  cmd->add_flag("--quiet", o->quiet, "summary only");
  cmd->add_option("--dump", o->dump, "write the encoded sequence as a raw dump (tests)");
  cmd->add_option("--archive", o->archive,
                  "also write an .ibrac archive, then decode it from the file and check it");
  OnChosen(cmd, chosen, [o] { return RunSimulate(*o); });
}

void AddEncodeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<EncodeOptions>();
  auto* cmd = cli->add_subcommand("encode", "encode a camera path into an .ibrac archive");
  AddScene(cmd, &o->scene);
  std::vector<std::string> coders;
  for (const codec::ResidualCoderInfo& c : codec::kResidualCoders) coders.push_back(c.name);
  cmd->add_option("--residual-coder", o->residualCoder, codec::ResidualCoderNames())
      ->check(CLI::IsMember(coders));
  cmd->add_option("-o,--out", o->out, "output archive")->required();
  cmd->add_flag("--quiet", o->quiet, "summary only");
  AddVideo(cmd, &o->coding, &o->video);
  cmd->add_option("--lookahead", o->video.lookahead,
                  "video: libaom look-ahead frames (no warp then); 0: the low-delay coding "
                  "with the warp; default -1: 35 when no frame of the path moves by "
                  "--warp-min-degrees, else 0")
      ->check(CLI::Range(-1, 48));
  OnChosen(cmd, chosen, [o] { return RunEncode(*o); });
}

void AddCompareCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = cli->add_subcommand(
      "compare", "ibrac at several settings against MPEG-1, H.264 and HEVC on the same frames");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "output folder (results.json, results.md)")->required();
  cmd->add_option("--x264-crf", o->x264Crf, "x264 CRF values");
  cmd->add_option("--x265-crf", o->x265Crf, "x265 CRF values");
  cmd->add_option("--rgb-crf", o->rgbCrf, "CRF values of the RGB (4:4:4) x264 and x265 runs");
  cmd->add_option("--x264-zerolatency-crf", o->x264ZerolatencyCrf,
                  "x264 zerolatency (streaming) CRF values");
  cmd->add_option("--codecs", o->codecs, "video codecs to run")
      ->check(CLI::IsMember({"mpeg1", "x264", "x265", "x264-zerolatency", "x264-rgb", "x265-rgb",
                             "av1", "av1-444", "av1-lowdelay", "svt-av1", "video", "video-lowdelay",
                             "video-nowarp"}));
  cmd->add_option("--av1-crf", o->av1Crf, "libaom AV1 CRF values");
  cmd->add_option("--svt-crf", o->svtCrf, "SVT-AV1 CRF values");
  cmd->add_option("--video-quality", o->videoQuality,
                  "qualities of ibrac's video coding (AV1 quantizer 0..63)");
  cmd->add_flag("--default-setting-only", o->defaultSettingOnly, "only ibrac's default setting");
  cmd->add_flag("--quiet", o->quiet, "summary only");
  OnChosen(cmd, chosen, [o] { return RunCompare(*o); });
}

void AddSweepCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = cli->add_subcommand(
      "sweep", "every speed/accuracy and bits/quality knob, one at a time, measured as a curve");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "output folder (o->json, o->md)")->required();
  cmd->add_option("--sizes", o->sizes, "image sides to sweep");
  OnChosen(cmd, chosen, [o] { return RunSweep(*o); });
}

void AddServeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<ServeOptions>();
  auto* cmd = cli->add_subcommand(
      "serve", "keep the volume and stream I-frames and residuals to clients (docs/protocol.md)");
  AddScene(cmd, &o->scene, false);
  // A live session keeps the warp on however slowly the camera moves: the client's immediate
  // preview of a new pose is the warp of its last frame, which needs the depth.
  o->video.warpMinDegrees = 0;
  o->scene.references = "newest";  // a live session predicts from the newest I-frame
  AddVideo(cmd, &o->coding, &o->video);
  cmd->add_option("more", o->moreVolumes, "further volumes (a client picks one with --volume N)");
  cmd->add_option("--listen", o->listen, "HOST:PORT (port 0: any free one, printed)");
  cmd->add_option("--token-file", o->tokenFile, "file holding the shared token")->required();
  cmd->add_option("--max-sessions", o->maxSessions, "concurrent clients")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--timeout", o->timeoutSeconds, "seconds a client may stay silent")
      ->check(CLI::Range(1, 3600));
  cmd->add_option("--tls-cert", o->tls.certFile, "TLS: the server's certificate chain (PEM)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tls-key", o->tls.keyFile, "TLS: its private key (PEM)")
      ->check(CLI::ExistingFile);
  auto* pacs = cmd->add_option("--pacs", o->pacs.url,
                               "DICOMweb root of a PACS (QIDO-RS, WADO-RS): its series are offered "
                               "in the study list and retrieved when a client opens one");
  cmd->add_option("--pacs-user", o->pacs.user, "PACS user (basic authentication)")->needs(pacs);
  cmd->add_option("--pacs-password-file", o->pacs.passwordFile, "file holding the PACS password")
      ->check(CLI::ExistingFile)
      ->needs(pacs);
  cmd->add_option("--pacs-ca", o->pacs.caFile, "HTTPS: trust this certificate (PEM)")
      ->check(CLI::ExistingFile)
      ->needs(pacs);
  cmd->add_option("--pacs-cache", o->pacsCache, "folder for retrieved series")->needs(pacs);
  cmd->add_option("--pacs-cache-mb", o->pacsCacheMb, "at most this many MiB of retrieved series")
      ->check(CLI::Range(1, 1 << 24))
      ->needs(pacs);
  OnChosen(cmd, chosen, [o] { return RunServe(*o); });
}

void AddConnectCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<ConnectOptions>();
  auto* cmd = cli->add_subcommand(
      "connect", "receive frames from an ibrac server and decode them with R_I (no volume)");
  cmd->add_option("address", o->address, "HOST:PORT")->required();
  cmd->add_option("--token-file", o->tokenFile, "file holding the shared token")->required();
  auto* pathOpt =
      cmd->add_option("--path", o->path, "camera path JSON (relative to the server's scene)");
  cmd->add_flag("--interactive", o->interactive,
                "poses from standard input, one command a line: orbit DEG, tilt DEG, zoom F, "
                "iframe, quit; "
                "writes view_preview.png at once and view.png when the exact frame arrives")
      ->excludes(pathOpt);
  auto* tlsFlag = cmd->add_flag("--tls", o->tls.enabled, "TLS, verifying the server's certificate");
  cmd->add_option("--tls-ca", o->tls.caFile, "trust this certificate (PEM) instead of the system's")
      ->check(CLI::ExistingFile)
      ->needs(tlsFlag);
  auto* volumeOpt =
      cmd->add_option("--volume", o->volume, "which of the server's volumes (0: the first)");
  cmd->add_option("--series", o->series, "a series of the server's PACS (its Series Instance UID)")
      ->excludes(volumeOpt);
  auto* listFlag = cmd->add_flag("--list", o->list,
                                 "print the studies the server offers (patient, date, modality, "
                                 "series) and stop");
  cmd->add_flag("--json", o->json, "with --list: as JSON")->needs(listFlag);
  cmd->add_option("--timeout", o->timeoutSeconds, "seconds to wait for the server")
      ->check(CLI::Range(1, 3600));
  cmd->add_option("--shape-mbps", o->shapeMbps,
                  "through an in-process link of this rate (Mbit/s each way), for measuring")
      ->check(CLI::Range(0.01, 100000.0));
  cmd->add_option("--shape-delay-ms", o->shapeDelayMs, "and this one-way delay (ms)")
      ->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--frames", o->frames, "frames of the default orbit")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--out", o->out, "output folder for the frames (required but with --list)");
  cmd->add_flag("--quiet", o->quiet, "summary only");
  cmd->add_flag("--preview", o->preview,
                "also write the image shown at once, before the residual arrives");
  OnChosen(cmd, chosen, [o] {
    if (!o->list && o->out.empty()) {  // a usage error, as CLI11's
      std::fprintf(stderr,
                   "--out is required (but with --list)\nRun with --help for more information.\n");
      return 2;
    }
    return RunConnect(*o);
  });
}

void AddDecodeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<DecodeOptions>();
  auto* cmd = cli->add_subcommand("decode", "decode an archive to PNG frames (no volume)");
  cmd->add_option("archive", o->archive, "an .ibrac archive")->required();
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_flag("--quiet", o->quiet, "summary only");
  OnChosen(cmd, chosen, [o] { return RunDecode(*o); });
}

void AddVerifyCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<std::pair<std::string, std::string>>();  // archive, volume
  auto* cmd = cli->add_subcommand(
      "verify", "re-render every frame of an archive with R_M and report PSNR per frame");
  cmd->add_option("archive", o->first, "an .ibrac archive")->required();
  cmd->add_option("volume", o->second, "the volume it was encoded from")->required();
  OnChosen(cmd, chosen, [o] { return RunVerify(o->first, o->second); });
}

// The main job: encode a 120-frame orbit of the sample MR head into an archive (rendering every
// frame fully too, for PSNR and speed), decode the archive without the volume, check every
// frame bit for bit, and draw the Plate 1 contact sheet.
int RunDemo(const RenderOptions& demo) {
  SimulateOptions s;
  s.scene.volume = demo.volume;
  s.scene.frames = demo.frames;
  s.out = demo.out;
  s.json = (fs::path(demo.out) / "frames.json").string();
  s.archive = (fs::path(demo.out) / "head.ibrac").string();
  std::error_code ec;
  fs::create_directories(demo.out, ec);
  fmt::print(
      "ibrac demo: {} frames of {} at 512x512 -> {} (final frames, plate1.png: "
      "I-frame | extracted | residual)\n",
      s.scene.frames, s.scene.volume, s.archive);
  return RunSimulate(s);
}

void AddDemoCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<RenderOptions>();
  auto* cmd = cli->add_subcommand(
      "demo",
      "the main job: encode a 120-frame orbit of the sample MR head into an archive, decode it "
      "without the volume (bit-exact check, residual, PSNR, bits, speed-ups, plate1.png)");
  cmd->add_option("--out", o->out, "output folder")->default_val("out/demo");
  cmd->add_option("--frames", o->frames, "frames")->default_val(120);
  OnChosen(cmd, chosen, [o] { return RunDemo(*o); });
}

}  // namespace

int RunIbrac(int argc, char** argv) {
  CLI::App cli{"ibrac: image-based rendering acceleration and compression of medical volumes"};
  cli.require_subcommand(1);
  int threads = 0;
  cli.add_option("--threads", threads, "worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  Runner chosen;
  for (auto add :
       {AddInfoCommand, AddRenderCommand, AddPathCommand, AddPhantomCommand, AddTfCommand,
        AddSimulateCommand, AddEncodeCommand, AddCompareCommand, AddSweepCommand, AddServeCommand,
        AddConnectCommand, AddDecodeCommand, AddVerifyCommand, AddDemoCommand})
    add(&cli, &chosen);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;  // --help; else a usage error: exit 2, as tools do
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
  try {
    return chosen ? chosen() : 0;
  } catch (const CommandError& e) {
    std::fprintf(stderr, "ibrac: %s\n", e.message.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibrac: %s\n", e.what());
    return 1;
  }
}

}  // namespace app
