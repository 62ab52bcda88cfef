#include "app/cli/command_line.h"

#include <cstdlib>

#include <cstdio>

#include "app/pipeline/scene_setup.h"
#include "app/pipeline/video_encode.h"
#include "codec/archive.h"
#include "ibr/camera.h"
#include "volume/surface_mesh.h"

namespace app {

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

void AddSurfaces(CLI::App* cmd, SurfaceOptions* o) {
  cmd->add_option("--surface", o->surfaces,
                  "a mesh rendered with the volume (STL, PLY, OBJ, VTP, VTK; LPS mm): "
                  "FILE[:colour[@opacity]], colour #rrggbb or a name (red, bone, vessel, ...); "
                  "repeatable");
  cmd->add_option("--isosurface", o->isosurfaces,
                  "an isosurface of the volume at this data value, rendered with it; repeatable");
  cmd->add_option("--labels", o->labels,
                  "a label map (a volume file): one surface per label, rendered with the volume");
  cmd->add_option_function<std::vector<std::string>>(
         "--surface-colour",
         [o](const std::vector<std::string>& specs) {
           for (const std::string& text : specs) {
             // N:colour, N the surface's index (the files, the isosurfaces, the labels by value).
             auto spec = vol::ParseSurfaceSpec(text);
             char* end = nullptr;
             const long n = spec.ok() ? std::strtol(spec->path.c_str(), &end, 10) : -1;
             if (!spec.ok() || !spec->colourGiven || n < 0 || *end != '\0' || n > 65535)
               throw CLI::ValidationError("--surface-colour", "N:#rrggbb or N:name, got " + text);
             o->colours[static_cast<uint32_t>(n)] = spec->colour;
           }
         },
         "give surface N (0 the first file, then the isosurfaces, then the labels in increasing "
         "value) this colour: N:#rrggbb or N:name; repeatable")
      ->take_all();
  cmd->add_option("--hide-surface", o->hidden,
                  "leave surface N out (numbered as for --surface-colour); repeatable");
}

// Options shared by simulate, encode, compare, sweep and serve: the scene, the path and the
// encoder's settings.
void AddScene(CLI::App* cmd, SceneOptions* o, bool volumeRequired) {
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
  AddSurfaces(cmd, &o->surfaces);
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
  cmd->add_option("--object-ids", o->objectIds,
                  "with surfaces: on (default: I-frames carry an object id per pixel and samples "
                  "of different objects are never connected, the paper's rule) or off (depth "
                  "alone)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--iframe-every", o->iframeEvery, "a new I-frame every N frames")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--references", o->references,
                  "over a known path (encode, simulate, compare): both (default: a frame between "
                  "two I-frames is predicted from both) or newest (the newest I-frame, as live)")
      ->check(CLI::IsMember({"both", "newest"}));
  cmd->add_option("--schedule", o->schedule,
                  "fixed (default: an I-frame every --iframe-every frames), cost (as soon as the "
                  "last residual cost more than the cycle's average, the I-frame at --iframe-cost; "
                  "--iframe-every the longest cycle; live sessions and --references newest) or "
                  "planned (over a known path with --references both: each span as long as every "
                  "frame in it keeps --min-psnr against its full render; --iframe-every the "
                  "longest span)")
      ->check(CLI::IsMember({"fixed", "cost", "planned"}));
  cmd->add_option("--min-psnr", o->minPsnr,
                  "the planned schedule's floor: every predicted frame keeps this PSNR (dB, "
                  "default 40)")
      ->check(CLI::Range(1.0, 99.0));
  cmd->add_option("--iframe-cost", o->iframeCost,
                  "what an I-frame costs in residual pixels per pixel (default 0.75)")
      ->check(CLI::Range(0.001, 1000.0));
  cmd->add_option("--iframe-threshold", o->iframeThreshold,
                  "a new I-frame when the residual passes this fraction")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--iframe-step", o->iframeStep,
                  "I-frame colour quantization step (1: lossless, 2..32: lossy; default 1, or E "
                  "with --max-error E)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--plane-coder", o->planeCoder,
                  "the paper coding's I-frame planes: jpeg-xl (lossless JPEG XL: about 20 % fewer "
                  "I-frame bytes, 4x their decode time; the default of archives) or med (the "
                  "seed's MED + zstd coder; the default of serve)")
      ->check(CLI::IsMember({"jpeg-xl", "med"}));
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
                  "paper (lossless I-frames and residual, format v1; the default) or video (AV1 "
                  "with R_I's warp as a reference, format v2; encode's default with --max-error)")
      ->check(CLI::IsMember({"paper", "video"}));
  cmd->add_option("--quality", video->quality,
                  "video: AV1 constant-quality level, 0 best .. 63 (default 32; with --max-error "
                  "E: 2E + 2 up to 4, then 10 log2(E) - 10; 63 at E 0)")
      ->check(CLI::Range(0, 63));
  cmd->add_option("--bitrate", video->bitrateKbps,
                  "video: hold the colour near this many kbit/s at --fps frames a second (rate "
                  "control, the low-delay coding; --quality is where it starts)")
      ->check(CLI::Range(1.0, 1e7));
  cmd->add_option("--fps", video->fps, "video: the frame rate --bitrate assumes (default 30)")
      ->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--speed", video->speed,
                  "video: libaom cpu-used 0..8 (default 4; 8 with --max-error 0)")
      ->check(CLI::Range(0, 8));
  cmd->add_option("--anchor-every", video->anchorEvery,
                  "video: send a frame's depth every N frames (default 60, 6 with --warp-rules "
                  "exact)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option(
         "--layout", video->layout,
         "video: gbr444, ycocg444, ycocg420 or ycocg-r10 (reversible YCoCg-R, 10-bit; the default)")
      ->check(CLI::IsMember({"gbr444", "ycocg444", "ycocg420", "ycocg-r10"}));
  cmd->add_option("--source", video->source,
                  "video: the codec's source picture: render (R_M's full render of every frame, "
                  "the default) or final-image (the paper's final image: R_I's extracted pixels "
                  "and R_M's residual rays; faster, the low-delay coding)")
      ->check(CLI::IsMember({"render", "final-image"}));
  cmd->add_flag("!--no-warp", video->warp,
                "video: plain AV1, no warp offered (the ablation's baseline)");
  cmd->add_option("--warp-min-degrees", video->warpMinDegrees,
                  "video: offer the warp only while the camera moves at least this much a "
                  "frame (default 6 for encode, 0 for serve: always)")
      ->check(CLI::Range(0.0, 360.0));
  cmd->add_option("--depth-quality", video->depthQuality,
                  "video: AV1 quantizer of the anchors' depth, 0..63 (default -1: quality + 8, "
                  "or + 24 with --warp-rules exact; at most 63)")
      ->check(CLI::Range(-1, 63));
  cmd->add_flag("--lossless-depth", video->losslessDepth,
                "video: the anchors' depth as lossless planes");
  cmd->add_flag("!--no-predicted-references", video->predictedReferences,
                "video: only anchors (frames with depth sent) are warped from");
  cmd->add_option("--warp-rules", video->warpRules,
                  "video: likely (R_I's best guess where it is not certain; the default) or "
                  "exact (its certain decisions only, as archives before 2026-12-17)")
      ->check(CLI::IsMember({"likely", "exact"}));
}

// I, P (the paper's coding); K key, A anchor, W warped, V plain (the video coding).
std::string FrameTypeName(const codec::StoredFrame& f) {
  if (f.type == codec::ChunkFrameType::kIFrame) return "I";
  if (f.type == codec::ChunkFrameType::kPredicted) return "P";
  return f.video.key ? "K" : f.video.anchor ? "A" : f.video.warped ? "W" : "V";
}

ibr::Status Usage(const std::string& message) {
  return ibr::Status(ibr::StatusCode::kInvalidArgument, message);
}

int Exit(const ibr::Status& status) { return status.ok() ? 0 : Fail(status.message()); }

}  // namespace app
