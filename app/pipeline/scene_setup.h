// What every server-side command sets up: the volume, its transfer function, R_M, a camera
// path and the encoder's settings, from the same options.
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "codec/archive.h"
#include "ibr/camera_path.h"
#include "ibr/encoder.h"
#include "volume/ray_caster.h"
#include "volume/volume.h"
#include "volume/volume_io.h"

namespace app {

// The surfaces rendered with the volume (docs/surfaces.md); none by default.
struct SurfaceOptions {
  std::vector<std::string> surfaces;  // mesh files, FILE[:colour[@opacity]]
  std::vector<double> isosurfaces;    // data values of the volume
  std::string labels;                 // a label map (any volume file): one surface per label
  // By index in the order the surfaces are made (the files, the isosurfaces, then the labels in
  // increasing value): hidden ones are left out, a colour given replaces the surface's (the
  // GUI's list of surfaces).
  std::vector<uint32_t> hidden;
  std::map<uint32_t, std::array<float, 3>> colours;
  bool Empty() const { return surfaces.empty() && isosurfaces.empty() && labels.empty(); }
};

// R_M's surfaces for `volume` (null when `o` names none or hides all); a one-line error on a bad
// file, colour or value. `names`: every surface's name, hidden ones included, by index.
ibr::StatusOr<std::shared_ptr<const vol::SurfaceTracer>> MakeSurfaces(
    const SurfaceOptions& o, const vol::Volume& volume, std::vector<std::string>* names = nullptr);

struct SceneOptions {
  std::string volume;
  std::string series;
  SurfaceOptions surfaces;
  std::string path;                 // camera path JSON; empty: a generated one
  std::string generator = "orbit";  // orbit or zoom, when path is empty
  int frames = 60;
  double degrees = 360;  // of the generated orbit
  std::string size;      // WxH; empty: the path file's size, or 512x512 for a generated path
  std::string tf = "mr-skin";
  std::string tfJson;       // not empty: this transfer function (JSON, the GUI's editor) instead
  double opacityScale = 1;  // multiplies the transfer function's opacities (clamped to 1)
  double levelShift =
      0;            // moves its points along the data axis (its units: fractions when relative)
  double step = 0;  // R_M sample distance, mm (0: half the smallest spacing)
  std::string light = "scene";
  double threshold = 0;  // concavity threshold, mm (0: one voxel, the smallest spacing)
  std::string connectivity = "surface";  // ibr::Connectivity: surface or paper
  std::string frontRule = "on";          // ibr::PredictionSettings::frontRule: on or off
  std::string objectIds = "on";  // with surfaces, ibr::PredictionSettings::objectIds: on or off
  int iframeEvery = ibr::ReferencePolicy{}.iframeEvery;
  double iframeThreshold = ibr::ReferencePolicy{}.residualThreshold;
  std::string references = "both";  // ibr::ReferenceChoice over a known path: both or newest
  std::string schedule = "fixed";   // ibr::Schedule: fixed, cost (newest) or planned (both)
  double minPsnr = ibr::ReferencePolicy{}.minPsnr;  // the planned schedule's floor, dB
  double iframeCost = ibr::ReferencePolicy{}.iframeCost;
  double hintMargin = -1;                           // < 0: exact residual rendering
  double depthQuantum = ibr::kDefaultDepthQuantum;  // I-frame depth, mm: a power of two, 1/64..1
  // I-frame colour step: 1 lossless, > 1 lossy (codec::QuantizeColor); 0 the default,
  // DefaultIFrameStep(maxError).
  int iframeStep = 0;
  // The I-frames' plane coder: jpeg-xl (archives) or med (the seed's; `serve`'s default).
  std::string planeCoder = "jpeg-xl";
  int maxError = -1;   // >= 0: the error-bounded layer (every pixel within this of R_M)
};

// The I-frame colour step of the error-bounded mode: E itself for --max-error E (the I-frames
// then spend at most half the bound; measured against lossless I-frames and steps 1.5E and 2E,
// docs/evaluation.md), lossless without the mode.
inline int DefaultIFrameStep(int maxError) {
  return maxError > 1 ? std::min(maxError, codec::kMaxColorStep) : 1;
}

struct Scene {
  std::unique_ptr<vol::Volume> volume;
  vol::TransferFunction tf;
  std::unique_ptr<vol::RayCaster> caster;
  ibr::CameraPath path;
  ibr::Box3 bounds;  // the scene's bounding volume for R_I (R_M's visible bounds)
  std::vector<std::string> surfaceNames;  // every surface the options name, hidden ones too
  ibr::EncoderSettings encoder;
  int iframeStep = 1;
  codec::PlaneCoding planeCoding = codec::kDefaultPlaneCoding;
  int maxError = -1;
  ibr::PredictionSettings Prediction() const;  // what the decoder side uses
  std::string MetaJson(const SceneOptions& o, codec::Coding coding = codec::Coding::kPaper) const;
  // The archive (and network) header of this scene's stream encoded with `settings`: image
  // size from the path, background, bounds, threshold, cache size, depth quantum, fingerprints.
  codec::ArchiveHeader Header(const ibr::EncoderSettings& settings) const;
  codec::ArchiveHeader Header() const { return Header(encoder); }
};

// Ground truth: every frame of the scene's path rendered fully by R_M, and each render's time
// (ms) when `ms` is given.
ibr::Status RenderPath(const Scene& scene, std::vector<ibr::Frame>* frames,
                       std::vector<double>* ms = nullptr);

// The camera path the options name: their JSON file, or a generated orbit or zoom around the
// volume's bounds.
ibr::StatusOr<ibr::CameraPath> MakePath(const SceneOptions& o, const ibr::Box3& volumeBounds);
// Fails with a one-line message on any bad option or input.
ibr::StatusOr<Scene> PrepareScene(const SceneOptions& o);

// Where volumes and DICOM folders are read: in this process (the default), or, once set, in a
// child process of `helper` (vol::LoadVolumeInChild: a library that aborts on hostile bytes
// ends the child, not the GUI or the server). ibrac and ibrac-gui set it in main().
void ReadVolumesInChildProcess(const std::string& helper);
ibr::StatusOr<vol::Volume> ReadVolume(const std::string& path, const std::string& series);
ibr::StatusOr<std::vector<vol::DicomSeriesInfo>> ReadDicomSeriesList(const std::string& folder);
ibr::StatusOr<vol::SurfaceMesh> ReadSurfaceMesh(const std::string& path);  // the same for meshes
// Rebuilds R_M from an archive's META JSON and a volume (for verify).
ibr::StatusOr<Scene> PrepareSceneFromMeta(const std::string& volume, const std::string& metaJson);

}  // namespace app
