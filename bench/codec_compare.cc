// Macro benchmark of the codec on the sample head: I-frame colour against PNG (OpenImageIO) of
// the same image, depth bits per pixel, the two residual coders against each other, and the
// lossy I-frame steps for bits against PSNR. Every figure from the same frames in one run.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <fmt/core.h>
#include <CLI/CLI.hpp>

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
  const double px = static_cast<double>(size) * size;
  const auto& sp = v->geometry().spacing;
  std::vector<ibr::Frame> truth;
  for (const auto& p : poses) {
    truth.emplace_back(ibr::Camera::FromPose(p).value());
    rc->RenderFrame(&truth.back());
  }
  std::string tmp = (std::filesystem::temp_directory_path() / "ibrac_codec_compare.png").string();

  fmt::print("{} frames of {} at {}x{}\n\n", frames, volumePath, size, size);
  fmt::print(
      "depth quantum mm | step | I-frames | colour bpp (zstd / zlib / PNG) | depth bpp (zstd / "
      "zlib) | "
      "residual bpp per P-frame (raw+zlib / predicted+zstd) | total bpp | PSNR I-frames | "
      "PSNR P-frames mean | PSNR min (all) dB\n");
  // Each depth quantum with lossless colour, then the default quantum with lossy colour steps.
  std::vector<std::pair<double, int>> runs;
  for (double q : quanta) runs.push_back({q, 1});
  for (int step : {2, 4, 8}) runs.push_back({ibr::kDefaultDepthQuantum, step});
  for (auto [quantum, step] : runs) {
    ibr::EncoderSettings es;
    es.depthQuantum = quantum;
    es.prediction.concavityThreshold = std::min({sp.x, sp.y, sp.z});
    if (step > 1) es.transformIFrame = [step](ibr::Frame* f) { codec::QuantizeColor(f, step); };
    ibr::Encoder enc(*rc, rc->visibleBounds(), es);
    double colorZstd = 0, colorZlib = 0, png = 0, depthZstd = 0, depthZlib = 0;
    double resRaw = 0, resPred = 0;
    int iframes = 0, predicted = 0;
    double psnrSum = 0, psnrMin = std::numeric_limits<double>::infinity(), iPsnrSum = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      auto f = enc.Encode(truth[i].camera);
      double psnr = ibr::Psnr(f.finalImage, truth[i]);
      psnrMin = std::min(psnrMin, psnr);
      if (f.type == ibr::FrameType::kPredicted) psnrSum += psnr;
      if (f.type == ibr::FrameType::kIFrame) {
        iPsnrSum += psnr;
        ++iframes;
        colorZstd += codec::EncodeColorPlane(*f.iframe, codec::Entropy::kZstd, step).size();
        colorZlib += codec::EncodeColorPlane(*f.iframe, codec::Entropy::kZlib, step).size();
        if (step == 1) png += PngBytes(*f.iframe, tmp);
        depthZstd += codec::EncodeDepthPlane(*f.iframe, quantum, codec::Entropy::kZstd).size();
        depthZlib += codec::EncodeDepthPlane(*f.iframe, quantum, codec::Entropy::kZlib).size();
      } else {
        ++predicted;
        resRaw +=
            codec::EncodeResidual(f.finalImage, f.order, f.residual, codec::ResidualCoder::kRawZlib)
                .size();
        resPred += codec::EncodeResidual(f.finalImage, f.order, f.residual,
                                         codec::ResidualCoder::kPredictedZstd)
                       .size();
      }
    }
    auto bpp = [&](double bytes, int n) { return n ? 8 * bytes / (px * n) : 0.0; };
    double total = colorZstd + depthZstd + resPred;
    fmt::print(
        "{:16.6g} | {:4d} | {:8d} | {:6.3f} / {:6.3f} / {} | {:6.3f} / {:6.3f} | {:6.4f} / {:6.4f} "
        "({:.0f}% smaller) | {:6.4f} | {:.2f} | {:.2f} | {:.2f}\n",
        quantum, step, iframes, bpp(colorZstd, iframes), bpp(colorZlib, iframes),
        step == 1 ? fmt::format("{:6.3f}", bpp(png, iframes)) : std::string("   -  "),
        bpp(depthZstd, iframes), bpp(depthZlib, iframes), bpp(resRaw, predicted),
        bpp(resPred, predicted), 100 * (1 - resPred / std::max(1.0, resRaw)),
        8 * total / (px * frames), iPsnrSum / iframes, psnrSum / std::max(1, predicted), psnrMin);
  }
  std::filesystem::remove(tmp);
  return 0;
}
