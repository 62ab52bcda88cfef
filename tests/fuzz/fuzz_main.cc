// The plain runner for fuzz targets, used in CI where libFuzzer is absent: replays every file
// of the corpus folders given, then (with --mutate N) N deterministic mutants of each (bit flips,
// truncations, byte insertions and duplications). A crash or a sanitizer report fails the run, and
// so does a hang: an input that runs longer than --timeout S (default 60) seconds ends the run
// with exit code 3 (the input is kept by IBRAC_FUZZ_LAST). --seed N picks another (still
// deterministic) mutation sequence, so a rerun explores further; the default is 12345.
// Built with clang's -fsanitize=fuzzer instead, the same target is a coverage-guided fuzzer.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> Mutate(const std::vector<uint8_t>& in, std::mt19937& rng) {
  std::vector<uint8_t> out = in;
  int edits = 1 + rng() % 4;
  for (int e = 0; e < edits; ++e) {
    size_t n = out.size();
    switch (rng() % 5) {
      case 0:  // flip a bit
        if (n) out[rng() % n] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // truncate
        if (n) out.resize(rng() % n);
        break;
      case 2:  // insert a random byte
        out.insert(out.begin() + (n ? rng() % (n + 1) : 0), static_cast<uint8_t>(rng()));
        break;
      case 3:  // overwrite with an interesting byte
        if (n) {
          static const uint8_t interesting[] = {0, 1, 0x7f, 0x80, 0xff, '9', '-', '"', '[', '{'};
          out[rng() % n] = interesting[rng() % sizeof(interesting)];
        }
        break;
      case 4:  // duplicate a slice
        if (n > 1) {
          size_t a = rng() % n, len = 1 + rng() % std::min<size_t>(n - a, 64);
          std::vector<uint8_t> slice(out.begin() + a, out.begin() + a + len);
          out.insert(out.begin() + rng() % (out.size() + 1), slice.begin(), slice.end());
        }
        break;
    }
  }
  return out;
}

int reportFd = 2;  // stderr as it was at start (a target may silence its libraries' stderr)

void OnTimeout(int) {
  static const char kLine[] = "an input ran longer than --timeout: a hang\n";
  (void)!write(reportFd, kLine, sizeof kLine - 1);
  _exit(3);
}

}  // namespace

int main(int argc, char** argv) {
  int mutants = 0;
  double seconds = 0;
  unsigned timeout = 60;
  unsigned seed = 12345;
  std::vector<std::string> dirs;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--mutate") == 0 && i + 1 < argc)
      mutants = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--timeout") == 0 && i + 1 < argc)
      timeout = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc)
      seed = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    else
      dirs.push_back(argv[i]);
  }
  // IBRAC_FUZZ_LAST=FILE keeps the input being run, so a crash leaves its reproducer behind.
  const char* lastFile = std::getenv("IBRAC_FUZZ_LAST");
  reportFd = dup(2);
  std::signal(SIGALRM, OnTimeout);
  size_t runs = 0;
  auto run = [&](const std::vector<uint8_t>& bytes) {
    if (lastFile) {
      std::ofstream last(lastFile, std::ios::binary | std::ios::trunc);
      last.write(reinterpret_cast<const char*>(bytes.data()),
                 static_cast<std::streamsize>(bytes.size()));
    }
    alarm(timeout);  // 0: none
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    alarm(0);
    ++runs;
  };
  std::vector<std::vector<uint8_t>> inputs;
  for (const auto& dir : dirs) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      inputs.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      run(inputs.back());
    }
  }
  // Mutants round-robin over the inputs: N rounds (--mutate N), or rounds until --seconds S have
  // passed, with a progress line a minute so a run stopped from outside still reports.
  std::mt19937 rng(seed);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  double nextReport = 60;
  for (int round = 0; !inputs.empty() && (round < mutants || elapsed() < seconds); ++round) {
    for (const auto& bytes : inputs) run(Mutate(bytes, rng));
    if (elapsed() >= nextReport) {
      std::printf("ran %zu inputs in %.0f s\n", runs, elapsed());
      std::fflush(stdout);
      nextReport += 60;
    }
  }
  std::printf("ran %zu inputs\n", runs);
  return runs > 0 ? 0 : 1;
}
