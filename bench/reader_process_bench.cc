// The cost of reading a volume in a child process (vol::LoadVolumeInChild, issue 14) against
// reading it in this process, in one run: `reader_process_bench VOLUME [ROUNDS] [HELPER]`,
// rounds alternating, medians and their ratio printed. The helper is HELPER (ibrac-reader, or
// the ibrac binary as it was before ibrac-reader) or else this program.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "volume/reader_process.h"

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  if (auto child = vol::RunVolumeReaderChild(argc, argv)) return *child;
  if (argc < 2) {
    std::fprintf(stderr, "usage: reader_process_bench VOLUME [ROUNDS]\n");
    return 2;
  }
  const int rounds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const std::string helper = argc > 3 ? argv[3] : vol::ThisProgram();
  std::vector<double> inProcess, inChild;
  size_t bytes = 0;
  for (int r = 0; r < rounds; ++r)
    for (bool child : {false, true}) {
      auto t0 = std::chrono::steady_clock::now();
      auto v = child ? vol::LoadVolumeInChild(helper, argv[1]) : vol::LoadVolume(argv[1]);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!v.ok()) {
        std::fprintf(stderr, "reader_process_bench: %s\n", v.status().message().c_str());
        return 1;
      }
      bytes = v->ByteSize();
      (child ? inChild : inProcess).push_back(ms);
    }
  std::printf("%s: %.1f MiB; in this process %.0f ms, in a child process %.0f ms (median of %d): "
              "%.2fx\n",
              argv[1], bytes / 1048576.0, Median(inProcess), Median(inChild), rounds,
              Median(inChild) / Median(inProcess));
  return 0;
}
