// Soak of a running `ibrac serve` (issue 14): N good clients that connect, move along a random
// orbit for a random number of frames, leave and come back, for S seconds; the misbehaving ones
// run beside it (scripts/soak.sh). Every W seconds prints the window's frames, sessions, latency
// from pose to the decoded, checksum-checked final image (p50, p99), errors, and the server's
// resident memory and open descriptors (from /proc/PID). Exits 1 on any error of a good client.
// Usage: remote_soak HOST:PORT --token-file F --server-pid PID [--clients 4] [--seconds 1800]
//        [--window 300] [--json OUT]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <thread>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/remote/remote_client.h"
#include "ibr/camera_path.h"

namespace {

using Clock = std::chrono::steady_clock;

// What the good clients did in one window.
struct Window {
  std::vector<double> latencyMs;
  size_t sessions = 0, errors = 0;
  std::string firstError;
};

struct Server {
  long rssKiB = -1;
  long descriptors = -1;
};

Server Sample(int pid) {
  Server s;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) s.rssKiB = std::stol(line.substr(6));
  std::error_code ec;
  std::filesystem::directory_iterator fds("/proc/" + std::to_string(pid) + "/fd", ec);
  if (!ec) s.descriptors = std::distance(fds, std::filesystem::directory_iterator());
  return s;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * v.size())) - 1)];
}

// The shared record: the window now open and those closed.
struct Record {
  std::mutex mutex;
  Window open;
  void Latency(double ms) {
    std::lock_guard lock(mutex);
    open.latencyMs.push_back(ms);
  }
  void Session(const std::string& error) {
    std::lock_guard lock(mutex);
    ++open.sessions;
    if (error.empty()) return;
    ++open.errors;
    if (open.firstError.empty()) open.firstError = error;
  }
  Window Close() {
    std::lock_guard lock(mutex);
    return std::exchange(open, Window{});
  }
};

// One session: a random orbit, a random number of frames; "" or the first error.
std::string OneSession(const app::RemoteOptions& ro, std::mt19937& rng, Clock::time_point end,
                       Record& record) {
  auto session = app::RemoteSession::Open(ro);
  if (!session.ok()) return session.status().message();
  const auto& h = (*session)->header();
  ibr::OrbitParams op;
  op.frames = std::uniform_int_distribution<int>(12, 180)(rng);
  op.elevationDegrees = std::uniform_real_distribution<double>(-60, 60)(rng);
  auto path = ibr::GenerateOrbit(op, h.bounds, h.width, h.height);
  if (!path.ok()) return path.status().message();
  const int frames = std::uniform_int_distribution<int>(1, 120)(rng);
  size_t k = std::uniform_int_distribution<size_t>(0, path->poses.size() - 1)(rng);
  for (int f = 0; f < frames && Clock::now() < end; ++f) {
    const auto t0 = Clock::now();
    if (auto s = (*session)->SendPose(path->poses[k++ % path->poses.size()]); !s.ok())
      return s.message();
    auto got = (*session)->ReceiveFrame();
    if (!got.ok()) return got.status().message();
    record.Latency(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return "";
}

void GoodClient(const app::RemoteOptions& ro, int c, Clock::time_point end, Record& record) {
  std::mt19937 rng(1000 + c);  // a fixed schedule per client
  while (Clock::now() < end) {
    std::string error = OneSession(ro, rng, end, record);
    record.Session(error.empty() ? "" : fmt::format("client {}: {}", c, error));
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 200)(rng)));
  }
}

std::string PrintWindow(int i, double atSeconds, const Window& w, const Server& s) {
  fmt::print(
      "window {:2d} at {:6.0f} s: {:6d} frames, {:4d} sessions, p50 {:6.1f} ms, p99 {:6.1f} ms, "
      "errors {}, server RSS {} KiB, {} descriptors\n",
      i, atSeconds, w.latencyMs.size(), w.sessions, Percentile(w.latencyMs, 0.5),
      Percentile(w.latencyMs, 0.99), w.errors, s.rssKiB, s.descriptors);
  std::fflush(stdout);
  return fmt::format(
      "{{\"window\": {}, \"atSeconds\": {:.1f}, \"frames\": {}, \"sessions\": {}, \"p50Ms\": "
      "{:.2f}, "
      "\"p99Ms\": {:.2f}, \"errors\": {}, \"rssKiB\": {}, \"descriptors\": {}}}",
      i, atSeconds, w.latencyMs.size(), w.sessions, Percentile(w.latencyMs, 0.5),
      Percentile(w.latencyMs, 0.99), w.errors, s.rssKiB, s.descriptors);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli("soak of a running ibrac server: good clients coming and going, per window");
  app::RemoteOptions ro;
  std::string tokenFile, json;
  int clients = 4, pid = 0;
  double seconds = 1800, window = 300;
  cli.add_option("address", ro.address, "HOST:PORT")->required();
  cli.add_option("--token-file", tokenFile, "the server's token")->required();
  cli.add_option("--server-pid", pid, "the server's process, for memory and descriptors")
      ->required();
  cli.add_option("--clients", clients, "concurrent good clients")->check(CLI::Range(1, 64));
  cli.add_option("--seconds", seconds, "duration")->check(CLI::Range(1.0, 86400.0));
  cli.add_option("--window", window, "seconds per report")->check(CLI::Range(1.0, 86400.0));
  cli.add_option("--json", json, "also write the windows here");
  CLI11_PARSE(cli, argc, argv);
  auto token = app::ReadToken(tokenFile);
  if (!token.ok()) {
    fmt::print(stderr, "remote_soak: {}\n", token.status().message());
    return 1;
  }
  ro.token = *token;
  const Server first = Sample(pid);
  fmt::print("start: server RSS {} KiB, {} descriptors\n", first.rssKiB, first.descriptors);
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  Record record;
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] { GoodClient(ro, c, end, record); });
  std::vector<std::string> rows;
  size_t frames = 0, errors = 0;
  std::string firstError;
  for (int i = 1; Clock::now() < end; ++i) {
    auto next = std::min(end, start + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(window * i)));
    std::this_thread::sleep_until(next);
    if (next == end)
      for (auto& t : threads) t.join();
    Window w = record.Close();
    frames += w.latencyMs.size();
    errors += w.errors;
    if (firstError.empty()) firstError = w.firstError;
    const double at = std::chrono::duration<double>(Clock::now() - start).count();
    rows.push_back(PrintWindow(i, at, w, Sample(pid)));
  }
  const Server last = Sample(pid);
  fmt::print("end: {} frames, {} errors; server RSS {} -> {} KiB, descriptors {} -> {}\n", frames,
             errors, first.rssKiB, last.rssKiB, first.descriptors, last.descriptors);
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\"clients\": " << clients << ", \"seconds\": " << seconds << ", \"frames\": " << frames
        << ", \"errors\": " << errors << ", \"startRssKiB\": " << first.rssKiB
        << ", \"endRssKiB\": " << last.rssKiB << ", \"startDescriptors\": " << first.descriptors
        << ", \"endDescriptors\": " << last.descriptors << ",\n \"windows\": [\n  ";
    for (size_t i = 0; i < rows.size(); ++i) out << (i ? ",\n  " : "") << rows[i];
    out << "]}\n";
  }
  if (errors > 0) {
    fmt::print(stderr, "remote_soak: {} errors of good clients; first: {}\n", errors, firstError);
    return 1;
  }
  return 0;
}
