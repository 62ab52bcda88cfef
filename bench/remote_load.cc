// Load on a running `ibrac serve`: N concurrent clients, each its own session walking its own
// orbit (poses sent one after the other as fast as frames come back), for S seconds. Reports
// frames served, latency from pose to the decoded, checksum-checked final image (p50, p99,
// max), errors, and the ratio against one client alone measured first in the same run.
// Exits 1 on any error. Usage: remote_load HOST:PORT --token-file F [--clients 8] [--seconds 60]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <thread>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/remote/remote_client.h"
#include "ibr/camera_path.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Phase {
  std::vector<double> latencyMs;
  std::vector<size_t> perClient;
  size_t errors = 0;
  std::string firstError;
  double seconds = 0;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * v.size())) - 1)];
}

Phase Run(const app::RemoteOptions& ro, int clients, double seconds) {
  Phase phase;
  phase.perClient.assign(clients, 0);
  std::mutex mutex;
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(seconds));
  auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      std::vector<double> mine;
      std::string error;
      auto session = app::RemoteSession::Open(ro);
      if (session.ok()) {
        const auto& h = (*session)->header();
        ibr::OrbitParams op;
        op.frames = 90;  // 4 degrees a frame
        op.elevationDegrees = 10.0 + 5.0 * c;
        auto path = ibr::GenerateOrbit(op, h.bounds, h.width, h.height);
        size_t k = static_cast<size_t>(c) * 11;
        while (path.ok() && Clock::now() < end) {
          auto t0 = Clock::now();
          auto s = (*session)->SendPose(path->poses[k++ % path->poses.size()]);
          if (!s.ok()) {
            error = s.message();
            break;
          }
          auto got = (*session)->ReceiveFrame();
          if (!got.ok()) {
            error = got.status().message();
            break;
          }
          mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
        if (!path.ok()) error = path.status().message();
      } else {
        error = session.status().message();
      }
      std::lock_guard lock(mutex);
      phase.perClient[c] = mine.size();
      phase.latencyMs.insert(phase.latencyMs.end(), mine.begin(), mine.end());
      if (!error.empty()) {
        ++phase.errors;
        if (phase.firstError.empty()) phase.firstError = fmt::format("client {}: {}", c, error);
      }
    });
  }
  for (auto& t : threads) t.join();
  phase.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return phase;
}

void Print(const char* name, const Phase& p) {
  auto [lo, hi] = std::minmax_element(p.perClient.begin(), p.perClient.end());
  fmt::print(
      "{:9s} {:2d} clients {:6.1f} s: {:6d} frames ({:6.1f}/s), latency p50 {:7.1f} ms p99 {:7.1f} "
      "ms max "
      "{:7.1f} ms, frames per client {}..{}, errors {}\n",
      name, p.perClient.size(), p.seconds, p.latencyMs.size(), p.latencyMs.size() / p.seconds,
      Percentile(p.latencyMs, 0.5), Percentile(p.latencyMs, 0.99), Percentile(p.latencyMs, 1.0),
      *lo, *hi, p.errors);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli("load on a running ibrac server: concurrent clients, latency percentiles, errors");
  app::RemoteOptions ro;
  std::string tokenFile, json;
  int clients = 8;
  double seconds = 60, baselineSeconds = 10;
  cli.add_option("address", ro.address, "HOST:PORT")->required();
  cli.add_option("--token-file", tokenFile, "the server's token")->required();
  cli.add_option("--clients", clients, "concurrent clients")->check(CLI::Range(1, 256));
  cli.add_option("--seconds", seconds, "duration of the load")->check(CLI::Range(0.1, 3600.0));
  cli.add_option("--baseline-seconds", baselineSeconds, "one client alone first, for the ratio")
      ->check(CLI::Range(0.1, 3600.0));
  auto* tls = cli.add_flag("--tls", ro.tls.enabled, "TLS");
  cli.add_option("--tls-ca", ro.tls.caFile, "trust this certificate")->needs(tls);
  cli.add_option("--json", json, "also write the figures here");
  CLI11_PARSE(cli, argc, argv);
  auto token = app::ReadToken(tokenFile);
  if (!token.ok()) {
    fmt::print(stderr, "remote_load: {}\n", token.status().message());
    return 1;
  }
  ro.token = *token;
  Phase alone = Run(ro, 1, baselineSeconds);
  Print("baseline", alone);
  Phase load = Run(ro, clients, seconds);
  Print("load", load);
  const double ratioP50 =
      Percentile(load.latencyMs, 0.5) / std::max(1e-9, Percentile(alone.latencyMs, 0.5));
  const double throughput = (load.latencyMs.size() / load.seconds) /
                            std::max(1e-9, alone.latencyMs.size() / alone.seconds);
  fmt::print("{} clients against 1: p50 latency {:.2f}x, frames per second served {:.2f}x\n",
             clients, ratioP50, throughput);
  if (!json.empty()) {
    std::ofstream out(json);
    out << fmt::format(
        "{{\"clients\": {}, \"seconds\": {:.2f}, \"frames\": {}, \"p50Ms\": {:.2f}, \"p99Ms\": "
        "{:.2f}, \"maxMs\": {:.2f}, "
        "\"errors\": {}, \"baselineP50Ms\": {:.2f}, \"baselineFramesPerSecond\": {:.2f}, "
        "\"p50Ratio\": {:.3f}, "
        "\"throughputRatio\": {:.3f}}}\n",
        clients, load.seconds, load.latencyMs.size(), Percentile(load.latencyMs, 0.5),
        Percentile(load.latencyMs, 0.99), Percentile(load.latencyMs, 1.0),
        load.errors + alone.errors, Percentile(alone.latencyMs, 0.5),
        alone.latencyMs.size() / alone.seconds, ratioP50, throughput);
  }
  if (load.errors + alone.errors > 0) {
    fmt::print(stderr, "remote_load: {} errors; first: {}\n", load.errors + alone.errors,
               !alone.firstError.empty() ? alone.firstError : load.firstError);
    return 1;
  }
  return 0;
}
