// `ibrac connect`: a RemoteSession driven by a camera path or by commands on standard input,
// every frame written as PNG and its timing reported.
#include "app/cli/connect_command.h"
#include "app/cli/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>

#include <fmt/core.h>

#include "app/output/error_line.h"
#include "app/output/png_writer.h"
#include "app/remote/remote_client.h"
#include "codec/camera_coder.h"
#include "ibr/camera_path.h"
#include "ibr/stopwatch.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t k = static_cast<size_t>(std::ceil(q * v.size())) - (q > 0 ? 1 : 0);
  return v[std::min(k, v.size() - 1)];
}

// Rotates `p` about the unit `axis` through `origin` by `degrees` (Rodrigues).
ibr::Vec3 Rotate(ibr::Vec3 p, ibr::Vec3 origin, ibr::Vec3 axis, double degrees) {
  const double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  ibr::Vec3 v = p - origin;
  return origin + v * c + ibr::Cross(axis, v) * s + axis * (ibr::Dot(axis, v) * (1 - c));
}

// One line of `--interactive` input to a new pose. False for an unknown command.
bool ApplyCommand(const std::string& line, ibr::CameraPose* pose, bool* iframe, bool* quit) {
  std::istringstream in(line);
  std::string verb;
  double amount = 0;
  in >> verb;
  if (verb == "quit" || verb == "q") return *quit = true;
  if (verb == "iframe") return *iframe = true;
  if (!(in >> amount)) return false;
  ibr::Vec3 up = ibr::Normalize(pose->up);
  if (verb == "orbit") {
    pose->eye = Rotate(pose->eye, pose->target, up, amount);
  } else if (verb == "tilt") {
    ibr::Vec3 right = ibr::Normalize(ibr::Cross(pose->target - pose->eye, up));
    pose->eye = Rotate(pose->eye, pose->target, right, amount);
    pose->up = Rotate(pose->up, {0, 0, 0}, right, amount);
  } else if (verb == "zoom" && amount > 0) {
    pose->eye = pose->target + (pose->eye - pose->target) * (1.0 / amount);
  } else {
    return false;
  }
  return true;
}

}  // namespace

namespace {

using ShowPose = std::function<Status(const ibr::CameraPose&, bool, const std::string&)>;

// `connect --interactive`: a first orbit pose, then commands on stdin move the camera.
ibr::StatusOr<size_t> PlayInteractive(const codec::ArchiveHeader& header, const ShowPose& show) {
  ibr::OrbitParams op;
  op.frames = 1;
  auto start = ibr::GenerateOrbit(op, header.bounds, header.width, header.height);
  if (!start.ok()) return start.status();
  ibr::CameraPose pose = start->poses[0];
  IBR_RETURN_IF_ERROR(show(pose, false, "view"));
  size_t frames = 1;
  std::string line;
  while (std::getline(std::cin, line)) {
    bool iframe = false, quit = false;
    ibr::CameraPose next = pose;
    if (!ApplyCommand(line, &next, &iframe, &quit)) {
      std::fprintf(
          stderr,
          "ibrac connect: unknown command '%s' (orbit DEG, tilt DEG, zoom F, iframe, quit)\n",
          line.c_str());
      continue;
    }
    if (quit) break;
    if (!ibr::Camera::FromPose(next).ok()) {
      std::fprintf(stderr, "ibrac connect: that move gives no valid camera; ignored\n");
      continue;
    }
    pose = next;
    IBR_RETURN_IF_ERROR(show(pose, iframe, "view"));
    ++frames;
  }
  return frames;
}

// A camera path file or a generated orbit, every pose in turn.
ibr::StatusOr<size_t> PlayPath(const ConnectOptions& o, const codec::ArchiveHeader& header,
                               const ShowPose& show) {
  ibr::StatusOr<ibr::CameraPath> path = Status(StatusCode::kInternal, "");
  if (!o.path.empty()) {
    path = ibr::LoadCameraPath(o.path, header.bounds, header.width, header.height);
  } else {
    ibr::OrbitParams op;
    op.frames = o.frames;
    path = ibr::GenerateOrbit(op, header.bounds, header.width, header.height);
  }
  if (!path.ok()) return path.status();
  // A video-coded archive renders a path at binary32 poses (docs/format.md): so does its stream.
  const bool video = header.coding == codec::Coding::kVideo;
  for (size_t k = 0; k < path->poses.size(); ++k)
    if (auto s = show(video ? codec::Binary32Pose(path->poses[k]) : path->poses[k], false,
                      fmt::format("frame_{:04d}", k));
        !s.ok())
      return Status(s.code(), fmt::format("frame {}: {}", k, s.message()));
  return path->poses.size();
}

}  // namespace

// `connect --list`: one line per series (or JSON), patient data as the server's PACS has it.
int PrintStudies(const RemoteOptions& ro, bool json) {
  auto studies = ListStudies(ro);
  if (!studies.ok()) return Fail(studies.status().message());
  if (json) {
    const std::vector<uint8_t> text = codec::EncodeStudyList(*studies);
    fmt::print("{}\n", std::string(text.begin(), text.end()));
    return 0;
  }
  fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28} {:>6}  {}\n", "patient", "id", "date", "mod.",
             "study / series", "files", "open with");
  for (const codec::StudyEntry& st : *studies) {
    fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28}\n", st.patientName, st.patientId, st.studyDate,
               st.modalities, st.description);
    for (const codec::SeriesEntry& se : st.series)
      fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28} {:>6}  {}\n", "", "", "", se.modality,
                 "  " + se.description, se.instances,
                 se.uid.empty() ? fmt::format("--volume {}", se.index) : "--series " + se.uid);
  }
  return 0;
}

int RunConnect(const ConnectOptions& o) {
  auto token = ReadToken(o.tokenFile);
  if (!token.ok()) return Fail(token.status().message());
  RemoteOptions ro{o.address, *token, o.tls, o.timeoutSeconds, o.volume, o.series};
  if (o.list) return PrintStudies(ro, o.json);
  std::unique_ptr<LinkShaper> shaper;
  if (o.shapeMbps > 0 || o.shapeDelayMs > 0) {
    auto started =
        LinkShaper::Start(o.address, o.shapeMbps > 0 ? o.shapeMbps : 1e6, o.shapeDelayMs);
    if (!started.ok()) return Fail(started.status().message());
    shaper = std::move(*started);
    ro.address = shaper->address();
  }
  auto session = RemoteSession::Open(ro);
  if (!session.ok()) return Fail(session.status().message());
  RemoteSession& remote = **session;
  const codec::ArchiveHeader& header = remote.header();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return Fail("cannot create " + o.out);

  using ibr::Clock;
  auto ms = ibr::MsSince;
  std::vector<double> previewMs, finalMs, finalIMs, finalPMs;
  // Shows one pose: the extracted image at once, then the exact one when the server's arrives.
  auto show = [&](const ibr::CameraPose& pose, bool forceIFrame,
                  const std::string& name) -> Status {
    auto t0 = Clock::now();
    if (forceIFrame) IBR_RETURN_IF_ERROR(remote.RequestIFrame());
    IBR_RETURN_IF_ERROR(remote.SendPose(pose));
    if (auto cam = ibr::Camera::FromPose(pose); cam.ok()) {
      const int step =
          o.previewStep > 0 ? o.previewStep : codec::PreviewStep(cam->width(), cam->height());
      if (auto shown = remote.Preview(*cam, step); shown.ok()) {
        previewMs.push_back(ms(t0));
        if (o.preview || o.interactive)
          IBR_RETURN_IF_ERROR(
              WritePng(*shown, (std::filesystem::path(o.out) / (name + "_preview.png")).string()));
      }
    }
    auto got = remote.ReceiveFrame();
    if (!got.ok()) return got.status();
    double t = ms(t0);
    finalMs.push_back(t);
    (got->iframe ? finalIMs : finalPMs).push_back(t);
    IBR_RETURN_IF_ERROR(
        WritePng(got->frame, (std::filesystem::path(o.out) / (name + ".png")).string()));
    if (!o.quiet)
      fmt::print("{}  {}  {:8d} bytes  {:7.1f} ms pose to final image  crc {:08x} ok\n", name,
                 got->iframe ? 'I' : 'P', got->bytes, t, got->checksum);
    std::fflush(stdout);
    return Status::Ok();
  };

  auto played = o.interactive ? PlayInteractive(header, show) : PlayPath(o, header, show);
  if (!played.ok()) return Fail(played.status().message());
  const size_t frames = *played;
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  fmt::print(
      "{} frames from {}{}, every checksum matches; {} bytes in, {} out; pose to final image "
      "mean {:.1f} ms (p50 {:.1f}, p99 {:.1f}; I-frames {:.1f}, predicted {:.1f}); to the "
      "immediate "
      "preview {:.2f} ms (p99 {:.2f}; {} frames)\n",
      frames, o.address, remote.tls() ? " over TLS" : "", remote.bytesIn(), remote.bytesOut(),
      mean(finalMs), Percentile(finalMs, 0.5), Percentile(finalMs, 0.99), mean(finalIMs),
      mean(finalPMs), mean(previewMs), Percentile(previewMs, 0.99), previewMs.size());
  return 0;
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
  cmd->add_option("--preview-step", o->previewStep,
                  "the image shown at once is R_I on every Nth pixel each way, enlarged (1: all; "
                  "0, the default: 2 above 200,000 pixels, more above 800,000)")
      ->check(CLI::Range(0, 8));
  OnChosen(cmd, chosen, [o] {
    if (!o->list && o->out.empty()) {  // a usage error, as CLI11's
      std::fprintf(stderr,
                   "--out is required (but with --list)\nRun with --help for more information.\n");
      return 2;
    }
    return RunConnect(*o);
  });
}

}  // namespace app
