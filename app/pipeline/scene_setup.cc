#include "app/pipeline/scene_setup.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "codec/correction_coder.h"
#include "codec/plane_coder.h"
#include "ibr/stopwatch.h"
#include "volume/reader_process.h"
#include "volume/volume_io.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

ibr::PredictionSettings Scene::Prediction() const {
  ibr::PredictionSettings p = encoder.prediction;
  p.background = caster->background();
  return p;
}

namespace {
// The volume's file or folder name without the folders above it: an archive a user shares must
// not carry local paths (clinical folders often name the patient).
std::string SourceName(const std::string& volume) {
  std::filesystem::path p = std::filesystem::path(volume).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}
}  // namespace

std::string Scene::MetaJson(const SceneOptions& o, codec::Coding coding) const {
  // What `verify` needs to render the frames again, and what they came from.
  nlohmann::json j = {{"source", SourceName(o.volume)},
                      {"volumeFingerprint", volume->Fingerprint()},
                      {"transferFunction", nlohmann::json::parse(vol::TransferFunctionToJson(tf))},
                      {"sampleDistance", caster->sampleDistance()},
                      {"light", o.light}};
  if (!o.surfaces.Empty())
    j["surfaces"] = {{"files", o.surfaces.surfaces},
                     {"isosurfaces", o.surfaces.isosurfaces},
                     {"labels", o.surfaces.labels},
                     {"hidden", o.surfaces.hidden},
                     {"colours", o.surfaces.colours}};
  if (coding == codec::Coding::kVideo) return j.dump();  // its settings are in VIDC and VFRM
  // The paper coding's encoder settings (the video coding uses none of them).
  j.update(
      {{"concavityThreshold", encoder.prediction.concavityThreshold},
       {"predictionRules", ibr::PredictionRuleBits(encoder.prediction)},
       {"iframeEvery", encoder.policy.iframeEvery},
       {"iframeThreshold", encoder.policy.residualThreshold},
       {"references", encoder.policy.references == ibr::ReferenceChoice::kBoth ? "both" : "newest"},
       {"schedule", encoder.policy.schedule == ibr::Schedule::kCost      ? "cost"
                    : encoder.policy.schedule == ibr::Schedule::kPlanned ? "planned"
                                                                         : "fixed"},
       {"hintMargin", encoder.hintMargin},
       {"depthQuantum", encoder.depthQuantum},
       {"iframeStep", iframeStep},
       {"maxError", maxError}});
  return j.dump();
}

codec::ArchiveHeader Scene::Header(const ibr::EncoderSettings& es) const {
  codec::ArchiveHeader h;
  if (!path.poses.empty()) h.width = path.poses[0].width, h.height = path.poses[0].height;
  h.background = caster->background();
  h.bounds = bounds;
  h.concavityThreshold = es.prediction.concavityThreshold;
  h.predictionRules = ibr::PredictionRuleBits(es.prediction);
  h.cachedIFrames = static_cast<uint32_t>(es.policy.cachedIFrames);
  h.depthQuantum = es.depthQuantum;
  h.volumeFingerprint = volume->Fingerprint();
  h.transferFunctionFingerprint = vol::Fingerprint(tf);
  return h;
}

ibr::Status RenderPath(const Scene& scene, std::vector<ibr::Frame>* frames,
                       std::vector<double>* ms) {
  for (const auto& pose : scene.path.poses) {
    auto cam = ibr::Camera::FromPose(pose);
    if (!cam.ok()) return cam.status();
    frames->emplace_back(*cam);
    auto t0 = ibr::Clock::now();
    scene.caster->RenderFrame(&frames->back());
    if (ms) ms->push_back(ibr::MsSince(t0));
  }
  return ibr::Status::Ok();
}

namespace {
std::string& VolumeReader() {
  static std::string helper;  // empty: in this process
  return helper;
}
}  // namespace

void ReadVolumesInChildProcess(const std::string& helper) { VolumeReader() = helper; }

ibr::StatusOr<vol::Volume> ReadVolume(const std::string& path, const std::string& series) {
  vol::LoadOptions lo;
  lo.seriesUid = series;
  if (VolumeReader().empty()) return vol::LoadVolume(path, lo);
  return vol::LoadVolumeInChild(VolumeReader(), path, lo);
}

ibr::StatusOr<vol::SurfaceMesh> ReadSurfaceMesh(const std::string& path) {
  if (VolumeReader().empty()) return vol::LoadSurfaceMesh(path);
  return vol::LoadSurfaceMeshInChild(VolumeReader(), path);
}

ibr::StatusOr<std::vector<vol::DicomSeriesInfo>> ReadDicomSeriesList(const std::string& folder) {
  if (VolumeReader().empty()) return vol::ListDicomSeries(folder);
  return vol::ListDicomSeriesInChild(VolumeReader(), folder);
}

namespace {
// The options' colours and hidden surfaces applied to every surface they made.
Status ChooseSurfaces(const SurfaceOptions& o, std::vector<vol::SurfaceMesh>* meshes,
                      std::vector<std::string>* names) {
  for (const auto& [index, colour] : o.colours) {
    if (index >= meshes->size())
      return Status(StatusCode::kInvalidArgument, "no surface " + std::to_string(index) +
                                                      " to colour: there are " +
                                                      std::to_string(meshes->size()));
    (*meshes)[index].colour = colour;  // checked with the mesh (vol::ValidateSurface)
  }
  for (uint32_t index : o.hidden)
    if (index >= meshes->size())
      return Status(StatusCode::kInvalidArgument, "no surface " + std::to_string(index) +
                                                      " to hide: there are " +
                                                      std::to_string(meshes->size()));
  if (names) {
    names->clear();
    for (const auto& m : *meshes) names->push_back(m.name);
  }
  std::vector<vol::SurfaceMesh> shown;
  for (size_t i = 0; i < meshes->size(); ++i)
    if (std::find(o.hidden.begin(), o.hidden.end(), i) == o.hidden.end())
      shown.push_back(std::move((*meshes)[i]));
  *meshes = std::move(shown);
  return Status::Ok();
}
}  // namespace

ibr::StatusOr<std::shared_ptr<const vol::SurfaceTracer>> MakeSurfaces(
    const SurfaceOptions& o, const vol::Volume& volume, std::vector<std::string>* names) {
  if (o.Empty()) return std::shared_ptr<const vol::SurfaceTracer>();
  std::vector<vol::SurfaceMesh> meshes;
  for (const std::string& text : o.surfaces) {
    IBR_ASSIGN_OR_RETURN(vol::SurfaceSpec spec, vol::ParseSurfaceSpec(text));
    IBR_ASSIGN_OR_RETURN(vol::SurfaceMesh mesh, ReadSurfaceMesh(spec.path));
    if (spec.colourGiven) mesh.colour = spec.colour;
    mesh.opacity = spec.opacity;
    meshes.push_back(std::move(mesh));
  }
  for (double value : o.isosurfaces) {
    IBR_ASSIGN_OR_RETURN(vol::SurfaceMesh mesh, vol::ExtractIsosurface(volume, value));
    meshes.push_back(std::move(mesh));
  }
  if (!o.labels.empty()) {
    IBR_ASSIGN_OR_RETURN(vol::Volume labels, ReadVolume(o.labels, ""));
    IBR_ASSIGN_OR_RETURN(std::vector<vol::SurfaceMesh> each, vol::ExtractLabelSurfaces(labels));
    for (auto& m : each) meshes.push_back(std::move(m));
  }
  IBR_RETURN_IF_ERROR(ChooseSurfaces(o, &meshes, names));
  if (meshes.empty()) return std::shared_ptr<const vol::SurfaceTracer>();  // all hidden
  IBR_ASSIGN_OR_RETURN(auto tracer, vol::SurfaceTracer::Create(std::move(meshes)));
  return std::shared_ptr<const vol::SurfaceTracer>(std::move(tracer));
}

namespace {
ibr::StatusOr<Scene> Build(const std::string& volumePath, const std::string& series,
                           vol::TransferFunction tf, vol::RenderSettings rs,
                           const SurfaceOptions& surfaceOptions) {
  Scene s;
  auto volume = ReadVolume(volumePath, series);
  if (!volume.ok()) return volume.status();
  s.volume = std::make_unique<vol::Volume>(std::move(volume).value());
  s.tf = std::move(tf);
  auto surfaces = MakeSurfaces(surfaceOptions, *s.volume, &s.surfaceNames);
  if (!surfaces.ok()) return surfaces.status();
  auto caster = vol::RayCaster::Create(*s.volume, s.tf, rs, *surfaces);
  if (!caster.ok()) return caster.status();
  s.caster = std::move(caster).value();
  s.bounds = s.caster->visibleBounds();
  return s;
}
}  // namespace

ibr::StatusOr<ibr::CameraPath> MakePath(const SceneOptions& o, const ibr::Box3& volumeBounds) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (!o.size.empty() &&
      (std::sscanf(o.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
       w < 1 || h < 1 || w > ibr::kMaxImageSide || h > ibr::kMaxImageSide))
    return Status(StatusCode::kInvalidArgument, "the image size must be WxH with sides in 1.." +
                                                    std::to_string(ibr::kMaxImageSide));
  if (!o.path.empty())
    return ibr::LoadCameraPath(o.path, volumeBounds, w, h);  // 0: the file's own size
  if (o.generator == "zoom") {
    ibr::ZoomParams zp;
    zp.frames = o.frames;
    return ibr::GenerateZoom(zp, volumeBounds, w ? w : 512, h ? h : 512);
  }
  ibr::OrbitParams op;
  op.frames = o.frames;
  op.degrees = o.degrees;
  return ibr::GenerateOrbit(op, volumeBounds, w ? w : 512, h ? h : 512);
}

namespace {
// The I-frame policy the options ask for.
ibr::StatusOr<ibr::ReferencePolicy> Policy(const SceneOptions& o) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  ibr::ReferencePolicy p;
  p.iframeEvery = o.iframeEvery;
  p.residualThreshold = o.iframeThreshold;
  p.references =
      o.references == "newest" ? ibr::ReferenceChoice::kNewest : ibr::ReferenceChoice::kBoth;
  if (o.schedule != "fixed" && o.schedule != "cost" && o.schedule != "planned")
    return bad("the schedule must be fixed, cost or planned");
  p.schedule = o.schedule == "cost"      ? ibr::Schedule::kCost
               : o.schedule == "planned" ? ibr::Schedule::kPlanned
                                         : ibr::Schedule::kFixed;
  p.iframeCost = o.iframeCost;
  p.minPsnr = o.minPsnr;
  if (p.schedule == ibr::Schedule::kCost && p.references == ibr::ReferenceChoice::kBoth)
    return bad(
        "the cost schedule decides as a live session does: it needs the newest reference only");
  if (p.schedule == ibr::Schedule::kPlanned && p.references != ibr::ReferenceChoice::kBoth)
    return bad("the planned schedule plans spans between two I-frames: it needs --references both");
  if (!(o.iframeCost > 0)) return bad("the I-frame cost must be above 0");
  if (!(o.minPsnr > 0 && o.minPsnr < 100)) return bad("the PSNR floor must be in (0, 100) dB");
  return p;
}
}  // namespace

ibr::StatusOr<Scene> PrepareScene(const SceneOptions& o) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  if (auto early = MakePath(o, ibr::Box3{{0, 0, 0}, {1, 1, 1}}); !early.ok() && o.path.empty())
    return early.status();  // a bad --size, before loading the volume
  if (o.light != "scene" && o.light != "camera") return bad("the light must be scene or camera");
  auto tf =
      o.tfJson.empty() ? vol::LoadTransferFunction(o.tf) : vol::ParseTransferFunction(o.tfJson);
  if (!tf.ok()) return tf.status();
  if (!(o.opacityScale > 0) || o.opacityScale > 100 || !std::isfinite(o.levelShift))
    return bad("the opacity scale must be in (0, 100] and the level shift finite");
  if (o.opacityScale != 1 || o.levelShift != 0) {
    for (auto& p : tf->opacity) {
      p.x += o.levelShift;
      p.a = std::min(1.0, p.a * o.opacityScale);
    }
    for (auto& p : tf->color) p.x += o.levelShift;
    if (auto st = vol::ValidateTransferFunction(*tf); !st.ok()) return st;
  }
  vol::RenderSettings rs;
  rs.sampleDistance = o.step;
  rs.light = o.light == "camera" ? vol::LightMode::kCamera : vol::LightMode::kScene;
  auto scene = Build(o.volume, o.series, *tf, rs, o.surfaces);
  if (!scene.ok()) return scene.status();
  Scene& s = *scene;
  const ibr::Box3 volumeBounds = s.volume->geometry().WorldBounds();
  auto path = MakePath(o, volumeBounds);
  if (!path.ok()) return path.status();
  s.path = std::move(path).value();
  const auto& sp = s.volume->geometry().spacing;
  s.encoder.prediction.concavityThreshold =
      o.threshold > 0 ? o.threshold : std::min({sp.x, sp.y, sp.z});
  s.encoder.prediction.connectivity =
      o.connectivity == "paper" ? ibr::Connectivity::kPaper : ibr::Connectivity::kSurface;
  s.encoder.prediction.frontRule = o.frontRule != "off";
  // A scene with surfaces: its I-frames carry object ids, and R_I's connectivity requires equal
  // ones (the paper's rule; the video coding's anchors carry none: ArchiveHeader::Video).
  s.encoder.prediction.objectIds = s.caster->surfaces() != nullptr && o.objectIds != "off";
  auto policy = Policy(o);
  if (!policy.ok()) return policy.status();
  s.encoder.policy = *policy;
  s.encoder.hintMargin = o.hintMargin;
  if (!ibr::IsValidDepthQuantum(o.depthQuantum))
    return bad("the depth quantum must be a power of two from 1/64 to 1 mm (0.015625 ... 1)");
  s.encoder.depthQuantum = o.depthQuantum;
  if (o.iframeStep < 0 || o.iframeStep > codec::kMaxColorStep)
    return bad("the I-frame colour step must be in 1.." + std::to_string(codec::kMaxColorStep));
  s.iframeStep = o.iframeStep > 0 ? o.iframeStep : DefaultIFrameStep(o.maxError);
  if (o.planeCoder != "jpeg-xl" && o.planeCoder != "med")
    return bad("the plane coder must be jpeg-xl or med");
  s.planeCoding = o.planeCoder == "med" ? codec::PlaneCoding::kZstd : codec::PlaneCoding::kJpegXl;
  if (o.maxError > codec::kMaxCorrectionError)
    return bad("the maximum error must be at most " + std::to_string(codec::kMaxCorrectionError));
  s.maxError = o.maxError;
  if (s.iframeStep > 1) {
    const int step = s.iframeStep;
    s.encoder.transformIFrame = [step](ibr::Frame* f) { codec::QuantizeColor(f, step); };
  }
  return scene;
}

ibr::StatusOr<Scene> PrepareSceneFromMeta(const std::string& volume, const std::string& metaJson) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInvalidArgument, m); };
  nlohmann::json j = nlohmann::json::parse(metaJson, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("transferFunction"))
    return bad("the archive holds no rendering settings (META chunk)");
  try {
    auto tf = vol::ParseTransferFunction(j.at("transferFunction").dump());
    if (!tf.ok()) return tf.status();
    vol::RenderSettings rs;
    rs.sampleDistance = j.value("sampleDistance", 0.0);
    rs.light =
        j.value("light", "scene") == "camera" ? vol::LightMode::kCamera : vol::LightMode::kScene;
    SurfaceOptions so;
    if (j.contains("surfaces")) {
      const auto& sj = j.at("surfaces");
      so.surfaces = sj.value("files", std::vector<std::string>{});
      so.isosurfaces = sj.value("isosurfaces", std::vector<double>{});
      so.labels = sj.value("labels", std::string());
      so.hidden = sj.value("hidden", std::vector<uint32_t>{});
      so.colours = sj.value("colours", std::map<uint32_t, std::array<float, 3>>{});
    }
    auto scene = Build(volume, "", *tf, rs, so);
    if (!scene.ok()) return scene.status();
    if (j.value("volumeFingerprint", uint64_t{0}) != scene->volume->Fingerprint())
      return bad(volume + " is not the volume this archive was encoded from (fingerprint differs)");
    return scene;
  } catch (const nlohmann::json::exception& e) {
    return bad(std::string("META chunk: ") + e.what());
  }
}

}  // namespace app
