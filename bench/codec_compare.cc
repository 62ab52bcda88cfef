// Macro benchmark of the codec on the sample head: I-frame colour against PNG (OpenImageIO) of
// the same image, depth bits per pixel, the two residual coders against each other, and the
// lossy I-frame steps for bits against PSNR. Every figure from the same frames in one run.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "codec/jpeg_xl.h"
#include "codec/plane_coder.h"
#include "codec/residual_coder.h"
#include "ibr/camera_path.h"
#include "ibr/encoder.h"
#include "ibr/image_metrics.h"
#include "volume/ray_caster.h"
#include "volume/volume_io.h"

namespace {

size_t PngBytes(const ibr::Frame& f, const std::string& file) {
  std::vector<uint8_t> rgb = ibr::RgbBytes(f);
  auto out = OIIO::ImageOutput::create(file);
  OIIO::ImageSpec spec(f.width(), f.height(), 3, OIIO::TypeDesc::UINT8);
  spec.attribute("png:compressionLevel", 9);
  if (!out || !out->open(file, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()))
    return 0;
  out->close();
  return std::filesystem::file_size(file);
}

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// One plane coder on the I-frames: colour, or depth and the front's gap (effort 0: the MED coder
// with zstd; else JPEG XL at that effort): bits per pixel, mean encode and decode ms per
// I-frame, every decode checked exact.
struct PlaneCoderRun {
  double bpp = 0, encodeMs = 0, decodeMs = 0;
  bool exact = true;
};

bool SameDepth(const ibr::Frame& a, const ibr::Frame& b) {
  for (size_t i = 0; i < a.PixelCount(); ++i)
    if (a.depth[i] != b.depth[i] && !(std::isinf(a.depth[i]) && std::isinf(b.depth[i])))
      return false;
  return true;
}

PlaneCoderRun RunColour(const std::vector<ibr::Frame>& iframes, int effort) {
  PlaneCoderRun r;
  for (const ibr::Frame& f : iframes) {
    auto t0 = Clock::now();
    std::vector<uint8_t> c = effort == 0 ? codec::EncodeColorPlane(f, codec::Entropy::kZstd)
                                         : codec::EncodeColorPlaneJxl(f, 1, effort);
    auto t1 = Clock::now();
    ibr::Frame back(f.camera);
    const bool ok = effort == 0 ? codec::DecodeColorPlane(c, codec::Entropy::kZstd, &back).ok()
                                : codec::DecodeColorPlaneJxl(c, &back).ok();
    auto t2 = Clock::now();
    r.exact = r.exact && ok && ibr::RgbBytes(back) == ibr::RgbBytes(f);
    r.bpp += 8.0 * c.size() / (static_cast<double>(f.PixelCount()) * iframes.size());
    r.encodeMs += Ms(t0, t1) / iframes.size();
    r.decodeMs += Ms(t1, t2) / iframes.size();
  }
  return r;
}

PlaneCoderRun RunDepth(const std::vector<ibr::Frame>& iframes, double quantum, int effort) {
  PlaneCoderRun r;
  for (const ibr::Frame& f : iframes) {
    ibr::Frame gap(f.camera);
    for (size_t i = 0; i < f.PixelCount(); ++i)
      gap.depth[i] = std::isfinite(f.depth[i]) ? f.depth[i] - f.front[i] : f.depth[i];
    for (const ibr::Frame* plane : std::initializer_list<const ibr::Frame*>{&f, &gap}) {
      auto t0 = Clock::now();
      std::vector<uint8_t> d = effort == 0
                                   ? codec::EncodeDepthPlane(*plane, quantum, codec::Entropy::kZstd)
                                   : codec::EncodeDepthPlaneJxl(*plane, quantum, effort);
      auto t1 = Clock::now();
      ibr::Frame back(f.camera);
      const bool ok = effort == 0
                          ? codec::DecodeDepthPlane(d, quantum, codec::Entropy::kZstd, &back).ok()
                          : codec::DecodeDepthPlaneJxl(d, quantum, &back).ok();
      auto t2 = Clock::now();
      r.exact = r.exact && ok && SameDepth(back, *plane);
      r.bpp += 8.0 * d.size() / (static_cast<double>(f.PixelCount()) * iframes.size());
      r.encodeMs += Ms(t0, t1) / iframes.size();
      r.decodeMs += Ms(t1, t2) / iframes.size();
    }
  }
  return r;
}

// The I-frame plane coders against each other on the same I-frames (docs/format.md).
void ComparePlaneCoders(const std::vector<ibr::Frame>& iframes, double quantum,
                        const std::string& tmp) {
  double png = 0;
  for (const ibr::Frame& f : iframes)
    png += 8.0 * PngBytes(f, tmp) / (static_cast<double>(f.PixelCount()) * iframes.size());
  fmt::print("\n{} I-frames, depth quantum {} mm; colour PNG (level 9) {:.3f} bpp\n",
             iframes.size(), quantum, png);
  fmt::print(
      "plane coder | colour bpp | encode / decode ms | depth + front gap bpp | encode / "
      "decode ms | exact\n");
  for (int effort : {0, 1, 2, 3, 4, 5, 7}) {
    const PlaneCoderRun c = RunColour(iframes, effort), d = RunDepth(iframes, quantum, effort);
    fmt::print("{} | {:.3f} | {:.1f} / {:.1f} | {:.3f} | {:.1f} / {:.1f} | {}\n",
               effort == 0 ? std::string("MED + zstd") : fmt::format("JPEG XL e{}", effort), c.bpp,
               c.encodeMs, c.decodeMs, d.bpp, d.encodeMs, d.decodeMs,
               c.exact && d.exact ? "yes" : "NO");
  }
}

// The I-frames of the default settings (front plane included) through every plane coder.
void PlaneCoderSection(const vol::RayCaster& rc, const std::vector<ibr::Frame>& truth, double voxel,
                       const std::string& tmp) {
  ibr::EncoderSettings es;  // the defaults of ibrac, the front rule's plane included
  es.prediction.frontRule = true;
  es.prediction.concavityThreshold = voxel;
  ibr::Encoder enc(rc, rc.visibleBounds(), es);
  std::vector<ibr::Frame> iframes;
  for (size_t i = 0; i < truth.size(); i += static_cast<size_t>(es.policy.iframeEvery))
    iframes.push_back(*enc.EncodeIFrame(truth[i].camera).iframe);
  ComparePlaneCoders(iframes, es.depthQuantum, tmp);
}

// One row of the depth-quantum and colour-step table: the path encoded with the default
// policy, each I-frame's planes and each residual through both coders.
void QuantumStepRow(const vol::RayCaster& rc, const std::vector<ibr::Frame>& truth, double voxel,
                    double quantum, int step, const std::string& tmp) {
  ibr::EncoderSettings es;
  es.depthQuantum = quantum;
  es.prediction.concavityThreshold = voxel;
  if (step > 1) es.transformIFrame = [step](ibr::Frame* f) { codec::QuantizeColor(f, step); };
  ibr::Encoder enc(rc, rc.visibleBounds(), es);
  double colorZstd = 0, colorZlib = 0, png = 0, depthZstd = 0, depthZlib = 0;
  double resRaw = 0, resPred = 0;
  int iframes = 0, predicted = 0;
  double psnrSum = 0, psnrMin = std::numeric_limits<double>::infinity(), iPsnrSum = 0;
  for (const ibr::Frame& t : truth) {
    auto f = enc.Encode(t.camera);
    double psnr = ibr::Psnr(f.finalImage, t);
    psnrMin = std::min(psnrMin, psnr);
    if (f.type == ibr::FrameType::kPredicted) {
      psnrSum += psnr;
      ++predicted;
      resRaw +=
          codec::EncodeResidual(f.finalImage, f.order, f.residual, codec::ResidualCoder::kRawZlib)
              .size();
      resPred += codec::EncodeResidual(f.finalImage, f.order, f.residual,
                                       codec::ResidualCoder::kPredictedZstd)
                     .size();
      continue;
    }
    iPsnrSum += psnr;
    ++iframes;
    colorZstd += codec::EncodeColorPlane(*f.iframe, codec::Entropy::kZstd, step).size();
    colorZlib += codec::EncodeColorPlane(*f.iframe, codec::Entropy::kZlib, step).size();
    if (step == 1) png += PngBytes(*f.iframe, tmp);
    depthZstd += codec::EncodeDepthPlane(*f.iframe, quantum, codec::Entropy::kZstd).size();
    depthZlib += codec::EncodeDepthPlane(*f.iframe, quantum, codec::Entropy::kZlib).size();
  }
  const double px = static_cast<double>(truth[0].PixelCount());
  auto bpp = [&](double bytes, int n) { return n ? 8 * bytes / (px * n) : 0.0; };
  double total = colorZstd + depthZstd + resPred;
  fmt::print(
      "{:16.6g} | {:4d} | {:8d} | {:6.3f} / {:6.3f} / {} | {:6.3f} / {:6.3f} | {:6.4f} / {:6.4f} "
      "({:.0f}% smaller) | {:6.4f} | {:.2f} | {:.2f} | {:.2f}\n",
      quantum, step, iframes, bpp(colorZstd, iframes), bpp(colorZlib, iframes),
      step == 1 ? fmt::format("{:6.3f}", bpp(png, iframes)) : std::string("   -  "),
      bpp(depthZstd, iframes), bpp(depthZlib, iframes), bpp(resRaw, predicted),
      bpp(resPred, predicted), 100 * (1 - resPred / std::max(1.0, resRaw)),
      8 * total / (px * truth.size()), iPsnrSum / iframes, psnrSum / std::max(1, predicted),
      psnrMin);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"codec comparisons on the sample head"};
  std::string volumePath = "/usr/share/mricron/templates/ch2.nii.gz";
  int frames = 36, size = 512;
  cli.add_option("--volume", volumePath, "volume");
  cli.add_option("--frames", frames, "orbit frames (3 degrees each at 120)")
      ->check(CLI::Range(2, 1000));
  cli.add_option("--size", size, "image side")->check(CLI::Range(16, 4096));
  std::vector<double> quanta{1.0 / 64, 1.0 / 16, 1.0 / 8, 1.0 / 4, 1.0 / 2};
  cli.add_option("--depth-quanta", quanta, "I-frame depth quanta to compare (mm), lossless colour");
  bool planeCodersOnly = false;
  cli.add_flag("--plane-coders-only", planeCodersOnly,
               "only the I-frame plane coders (MED + zstd, PNG, JPEG XL at several efforts)");
  CLI11_PARSE(cli, argc, argv);
  for (double q : quanta)
    if (!ibr::IsValidDepthQuantum(q)) return std::fprintf(stderr, "bad depth quantum %g\n", q), 1;
  auto v = vol::LoadVolume(volumePath);
  if (!v.ok()) return std::fprintf(stderr, "%s\n", v.status().message().c_str()), 1;
  auto rc = vol::RayCaster::Create(*v, vol::PresetTransferFunction("mr-skin").value(), {}).value();
  ibr::OrbitParams op;
  op.frames = frames;
  op.degrees = 360.0 * frames / 120;  // the 120-frame orbit's step
  auto poses = ibr::GenerateOrbit(op, v->geometry().WorldBounds(), size, size).value().poses;
  const auto& sp = v->geometry().spacing;
  const double voxel = std::min({sp.x, sp.y, sp.z});
  std::vector<ibr::Frame> truth;
  for (const auto& p : poses) {
    truth.emplace_back(ibr::Camera::FromPose(p).value());
    rc->RenderFrame(&truth.back());
  }
  std::string tmp = (std::filesystem::temp_directory_path() / "ibrac_codec_compare.png").string();
  fmt::print("{} frames of {} at {}x{}\n\n", frames, volumePath, size, size);
  PlaneCoderSection(*rc, truth, voxel, tmp);
  if (planeCodersOnly) return std::filesystem::remove(tmp), 0;
  fmt::print(
      "depth quantum mm | step | I-frames | colour bpp (zstd / zlib / PNG) | depth bpp (zstd / "
      "zlib) | residual bpp per P-frame (raw+zlib / predicted+zstd) | total bpp | PSNR I-frames | "
      "PSNR P-frames mean | PSNR min (all) dB\n");
  // Each depth quantum with lossless colour, then the default quantum with lossy colour steps.
  for (double q : quanta) QuantumStepRow(*rc, truth, voxel, q, 1, tmp);
  for (int step : {2, 4, 8})
    QuantumStepRow(*rc, truth, voxel, ibr::kDefaultDepthQuantum, step, tmp);
  std::filesystem::remove(tmp);
  return 0;
}
