// `ibrac path`: a camera path (orbit, zoom, key frames) as JSON.
#include "app/cli/command_line.h"

#include <iostream>

#include "app/output/file_output.h"
#include "app/pipeline/scene_setup.h"
#include "ibr/camera_path.h"

namespace app {

namespace {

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

ibr::Status RunPath(const PathOptions& o) {
  int w, h;
  if (!ParseSize(o.size, &w, &h)) return Usage("--size must be WxH");
  IBR_ASSIGN_OR_RETURN(vol::Volume v, ReadVolume(o.volume, o.series));
  ibr::Box3 bounds = v.geometry().WorldBounds();
  ibr::CameraPath path;
  if (o.kind == "orbit") {
    ibr::OrbitParams p;
    p.frames = o.frames;
    p.degrees = o.degrees;
    p.elevationDegrees = o.elevation;
    p.distance = o.distance;
    p.fovYDegrees = o.fov;
    if (!ParseVec(o.axis, &p.axis)) return Usage("--axis must be x,y,z");
    IBR_ASSIGN_OR_RETURN(path, ibr::GenerateOrbit(p, bounds, w, h));
  } else if (o.kind == "zoom") {
    ibr::ZoomParams p;
    p.frames = o.frames;
    p.start = o.start;
    p.end = o.end;
    p.fovYDegrees = o.fov;
    if (!ParseVec(o.direction, &p.direction) || !ParseVec(o.up, &p.up))
      return Usage("--direction and --up must be x,y,z");
    IBR_ASSIGN_OR_RETURN(path, ibr::GenerateZoom(p, bounds, w, h));
  } else {
    ibr::KeyframeParams p;
    p.frames = o.frames;
    p.fovYDegrees = o.fov;
    for (const auto& k : o.keys) {
      ibr::KeyframeParams::Key key;
      if (!ParseVec(k, &key.eye)) return Usage("--key must be x,y,z (bounding radii)");
      p.keys.push_back(key);
    }
    IBR_ASSIGN_OR_RETURN(path, ibr::GenerateKeyframes(p, bounds, w, h));
  }
  std::string text = ibr::CameraPathToJson(path);
  if (o.out.empty()) {
    std::cout << text;
  } else {
    IBR_RETURN_IF_ERROR(WriteTextReplacing(o.out, text));
  }
  return ibr::Status::Ok();
}

}  // namespace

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
  OnChosen(cmd, chosen, [o] { return Exit(RunPath(*o)); });
}

}  // namespace app
