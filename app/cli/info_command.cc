// `ibrac info`: a volume (dimensions, spacing, bounds, range) or an archive (per frame).
#include "app/cli/command_line.h"

#include <iostream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "app/output/error_line.h"
#include "app/pipeline/archive_encode.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/image_based_renderer.h"

namespace app {

namespace {

// ---- info ---------------------------------------------------------------------------------
struct InfoOptions {
  std::string volume;
  std::string series;
  bool json = false;
};

ibr::Status RunInfo(const InfoOptions& o) {
  IBR_ASSIGN_OR_RETURN(vol::Volume v, ReadVolume(o.volume, o.series));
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
    return ibr::Status::Ok();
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
  return ibr::Status::Ok();
}

// The header's prediction rules as `info` prints them (docs/prediction.md).
// The video coding's warp adds its own (VIDC's warp rules).
std::string RulesName(const codec::ArchiveHeader& h) {
  ibr::PredictionSettings p;
  if (!ibr::SetPredictionRuleBits(h.predictionRules, &p).ok()) return "unknown";
  std::string name = p.connectivity == ibr::Connectivity::kSurface ? "surface" : "paper";
  name += p.frontRule ? " + front" : "";
  name += p.objectIds ? " + object ids" : "";
  if (h.coding != codec::Coding::kVideo) return name;
  name += h.warpWithoutGuard ? " + warp without guard" : "";
  return name + (h.backgroundFromColour ? " + background from colour" : "");
}

int RunArchiveInfo(const std::string& archive, bool json) {
  auto reader = codec::ArchiveReader::Open(archive);
  if (!reader.ok()) return Fail(reader.status().message());
  const codec::ArchiveReader& r = **reader;
  const codec::ArchiveHeader& h = r.header();
  const double px = static_cast<double>(h.width) * h.height;
  nlohmann::json frames = nlohmann::json::array();
  for (size_t k = 0; k < r.frameCount(); ++k) {
    const codec::StoredFrame& f = r.frame(k);
    frames.push_back({{"frame", f.frameIndex},
                      {"type", FrameTypeName(f)},
                      {"reference", f.id},
                      {"references", ReferenceNames(f.references())},
                      {"residualPixels", f.residualPixels},
                      {"bytes", f.chunkBytes},
                      {"bitsPerPixel", 8.0 * f.chunkBytes / px},
                      {"checksum", fmt::format("{:08x}", f.checksum)}});
  }
  if (json) {
    nlohmann::json j = {
        {"file", archive},
        {"width", h.width},
        {"height", h.height},
        {"depthQuantum", h.depthQuantum},
        {"coding", h.coding == codec::Coding::kVideo ? "video" : "paper"},
        {"bytes", r.fileBytes()},
        {"complete", r.complete()},
        {"damage", r.complete() ? "" : r.damage().message()},
        {"predictionRules", RulesName(h)},
        {"volumeFingerprint", fmt::format("{:016x}", h.volumeFingerprint)},
        {"transferFunctionFingerprint", fmt::format("{:016x}", h.transferFunctionFingerprint)},
        {"frames", frames}};
    std::cout << j.dump(1) << "\n";
  } else {
    fmt::print(
        "{}: {}x{}, {} frames, {} bytes ({:.4f} bits per pixel), depth quantum {} mm, "
        "prediction rules {}, volume {:016x}, transfer function {:016x}\n",
        archive, h.width, h.height, r.frameCount(), r.fileBytes(),
        r.frameCount() ? 8.0 * r.fileBytes() / (px * r.frameCount()) : 0.0, h.depthQuantum,
        RulesName(h), h.volumeFingerprint, h.transferFunctionFingerprint);
    fmt::print("frame type  refs     residual_px     bytes   bits/px  checksum\n");
    for (const auto& f : frames)
      fmt::print("{:5d}  {}  {:>7}  {:11d}  {:8d}  {:8.4f}  {}\n", f["frame"].get<int>(),
                 f["type"].get<std::string>(), f["references"].get<std::string>(),
                 f["residualPixels"].get<int>(), f["bytes"].get<uint64_t>(),
                 f["bitsPerPixel"].get<double>(), f["checksum"].get<std::string>());
  }
  if (!r.complete()) return Fail(archive + ": " + r.damage().message());
  return 0;
}

}  // namespace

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
    return Exit(RunInfo(*o));
  });
}

}  // namespace app
