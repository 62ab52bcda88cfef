#include "app/eval/jpegls_baseline.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>

#include <charls/charls.h>

#include "ibr/image_metrics.h"

namespace app {

ibr::StatusOr<VideoCodecRun> RunJpegLs(const std::vector<ibr::Frame>& frames, int nearLossless,
                                       int* maxError) {
  VideoCodecRun run;
  run.label = nearLossless == 0
                  ? std::string("JPEG-LS CharLS lossless (intra)")
                  : "JPEG-LS CharLS near-lossless " + std::to_string(nearLossless) + " (intra)";
  *maxError = 0;
  try {
    for (const ibr::Frame& f : frames) {
      const std::vector<uint8_t> rgb = ibr::RgbBytes(f);
      auto t0 = std::chrono::steady_clock::now();
      charls::jpegls_encoder encoder;
      encoder
          .frame_info({static_cast<uint32_t>(f.width()), static_cast<uint32_t>(f.height()), 8, 3})
          .interleave_mode(charls::interleave_mode::sample)
          .near_lossless(nearLossless);
      std::vector<uint8_t> coded(encoder.estimated_destination_size());
      encoder.destination(coded);
      coded.resize(encoder.encode(rgb));
      run.encodeMs +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      run.bytes += coded.size();
      std::vector<uint8_t> back;
      charls::jpegls_decoder::decode(coded, back);
      if (back.size() != rgb.size())
        return ibr::Status(ibr::StatusCode::kInternal, "JPEG-LS decoded another size");
      for (size_t i = 0; i < rgb.size(); ++i)
        *maxError = std::max(*maxError, std::abs(int{back[i]} - int{rgb[i]}));
      ibr::Frame decoded = f;
      for (size_t i = 0; i < f.PixelCount(); ++i)
        decoded.color[i] = {back[3 * i], back[3 * i + 1], back[3 * i + 2], f.color[i].a};
      run.psnr.push_back(ibr::Psnr(decoded, f));
      ++run.decodedFrames;
    }
  } catch (const charls::jpegls_error& e) {
    return ibr::Status(ibr::StatusCode::kInternal, std::string("CharLS: ") + e.what());
  }
  return run;
}

}  // namespace app
