#include "app/cli/decode_command.h"
#include "app/cli/command_line.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/task_group.h>
#include <CLI/CLI.hpp>

#include "app/output/png_writer.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/stopwatch.h"

namespace app {

namespace fs = std::filesystem;

int RunDecode(const DecodeOptions& o) {
  auto reader = codec::ArchiveReader::Open(o.archive);
  if (!reader.ok()) {
    std::fprintf(stderr, "ibrac-decode: %s\n", reader.status().message().c_str());
    return 1;
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::fprintf(stderr, "ibrac-decode: cannot create %s: %s\n", o.out.c_str(),
                 ec.message().c_str());
    return 1;
  }
  codec::ArchiveDecoder decoder(**reader);
  // Each frame's PNG is written while the next one decodes (one write in flight; what it
  // reads is declared first, so that every return waits for it before they go).
  std::optional<ibr::Frame> writing;
  ibr::Status written = ibr::Status::Ok();
  tbb::task_group writer;
  struct WaitForWriter {
    tbb::task_group& g;
    ~WaitForWriter() { g.wait(); }
  } waitOnReturn{writer};
  auto writeFailed = [&] {
    writer.wait();
    if (written.ok()) return false;
    std::fprintf(stderr, "ibrac-decode: %s\n", written.message().c_str());
    return true;
  };
  double totalMs = 0;
  for (size_t k = 0; k < (*reader)->frameCount(); ++k) {
    const codec::StoredFrame& s = (*reader)->frame(k);
    auto t0 = ibr::Clock::now();
    auto frame = decoder.DecodeFrame(k);
    double ms = ibr::MsSince(t0);
    if (!frame.ok()) {
      std::fprintf(stderr, "ibrac-decode: %s: frame %u: %s\n", o.archive.c_str(), s.frameIndex,
                   frame.status().message().c_str());
      return 1;
    }
    totalMs += ms;
    if (writeFailed()) return 1;
    writing = std::move(*frame);
    std::string file = (fs::path(o.out) / fmt::format("frame_{:04d}.png", s.frameIndex)).string();
    writer.run([&written, &writing, file] { written = WritePng(*writing, file); });
    if (!o.quiet)
      fmt::print(
          "frame {:4d}  {}  ref {:3d}  {:7d} residual px  {:8d} bytes  {:6.1f} ms  crc {:08x} ok\n",
          s.frameIndex, s.type == codec::ChunkFrameType::kIFrame ? 'I' : 'P', s.id,
          s.residualPixels, s.chunkBytes, ms, s.checksum);
  }
  if (writeFailed()) return 1;
  fmt::print("decoded {} frames in {:.0f} ms, every checksum matches; wrote {}\n",
             (*reader)->frameCount(), totalMs, o.out);
  if (!(*reader)->complete()) {
    std::fprintf(stderr, "ibrac-decode: %s: %s; the %zu frames before it were decoded\n",
                 o.archive.c_str(), (*reader)->damage().message().c_str(), (*reader)->frameCount());
    return 1;
  }
  return 0;
}

int RunDecodeMain(int argc, char** argv) {
  CLI::App cli{"ibrac-decode: archive to PNG frames, with no volume (the client side)"};
  DecodeOptions o;
  int threads = 0;
  cli.add_option("archive", o.archive, "an .ibrac archive")->required();
  cli.add_option("--out", o.out, "output folder")->required();
  cli.add_option("--threads", threads, "worker threads (0: all); output does not depend on it")
      ->check(CLI::Range(0, 1024));
  cli.add_flag("--quiet", o.quiet, "summary only");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;  // --help; else a usage error: exit 2, as tools do
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
  return RunDecode(o);
}

void AddDecodeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<DecodeOptions>();
  auto* cmd = cli->add_subcommand("decode", "decode an archive to PNG frames (no volume)");
  cmd->add_option("archive", o->archive, "an .ibrac archive")->required();
  cmd->add_option("--out", o->out, "output folder")->required();
  cmd->add_flag("--quiet", o->quiet, "summary only");
  OnChosen(cmd, chosen, [o] { return RunDecode(*o); });
}

}  // namespace app
