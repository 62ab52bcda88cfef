#include "ibr/decoder.h"

#include <tbb/parallel_for.h>

#include "ibr/checksum.h"

namespace ibr {

std::vector<uint32_t> PossibleHitsInScanlineOrder(const ExtractedImage& extracted) {
  const int W = extracted.frame.width(), H = extracted.frame.height();
  std::vector<uint32_t> perRow(H + 1, 0);
  tbb::parallel_for(0, H, [&](int y) {
    uint32_t n = 0;
    for (int x = 0; x < W; ++x)
      n += extracted.classes[static_cast<size_t>(y) * W + x] == PixelClass::kPossibleHit;
    perRow[y + 1] = n;
  });
  for (int y = 0; y < H; ++y) perRow[y + 1] += perRow[y];  // exclusive prefix sum
  std::vector<uint32_t> order(perRow[H]);
  tbb::parallel_for(0, H, [&](int y) {
    uint32_t n = perRow[y];
    for (int x = 0; x < W; ++x) {
      size_t i = static_cast<size_t>(y) * W + x;
      if (extracted.classes[i] == PixelClass::kPossibleHit) order[n++] = static_cast<uint32_t>(i);
    }
  });
  return order;
}

Decoder::Decoder(const Box3& bounds, const PredictionSettings& settings, int cachedIFrames)
    : bounds_(bounds), settings_(settings), cache_(cachedIFrames) {}

void Decoder::AddIFrame(uint32_t id, std::shared_ptr<const Frame> iframe) {
  cache_.Add(id, std::move(iframe), bounds_, settings_);
}

bool Decoder::HasIFrame(uint32_t id) const { return cache_.Find(id) != nullptr; }

const Frame* Decoder::FindIFrame(uint32_t id) const { return cache_.Find(id); }

StatusOr<Decoder::Prediction> Decoder::Predict(const References& refs, const Camera& camera) const {
  const ImageBasedRenderer* renderers[2] = {nullptr, nullptr};
  if (auto missing = cache_.FindRenderers(refs, renderers))
    return Status(StatusCode::kNotFound, "I-frame " + std::to_string(*missing) + " is not cached");
  for (int k = 0; k < refs.count(); ++k)
    if (renderers[k]->iframe().width() != camera.width() ||
        renderers[k]->iframe().height() != camera.height())
      return Status(StatusCode::kCorrupt, "frame size differs from its I-frame's");
  return PredictAnySize(refs, camera);
}

StatusOr<Decoder::Prediction> Decoder::PredictAnySize(const References& refs,
                                                      const Camera& camera) const {
  const ImageBasedRenderer* renderers[2] = {nullptr, nullptr};
  if (auto missing = cache_.FindRenderers(refs, renderers))
    return Status(StatusCode::kNotFound, "I-frame " + std::to_string(*missing) + " is not cached");
  Prediction p{ExtractedImage(camera), {}};
  ExtractFromReferences(std::span(renderers, refs.count()), &p.extracted);
  p.order = PossibleHitsInScanlineOrder(p.extracted);
  return p;
}

StatusOr<Frame> Decoder::Compose(Prediction p, std::span<const uint8_t> residual,
                                 uint32_t checksum) const {
  const std::vector<uint32_t>& order = p.order;
  if (residual.size() != order.size() * 3)
    return Status(StatusCode::kCorrupt, "residual holds " + std::to_string(residual.size()) +
                                            " bytes, the prediction needs " +
                                            std::to_string(order.size() * 3));
  Frame& f = p.extracted.frame;
  tbb::parallel_for(size_t{0}, order.size(), size_t{4096}, [&](size_t begin) {
    size_t end = std::min(order.size(), begin + 4096);
    for (size_t n = begin; n < end; ++n) {
      // A residual pixel is drawn opaque; its depth is not transmitted (nothing reads it).
      f.color[order[n]] = {residual[3 * n], residual[3 * n + 1], residual[3 * n + 2], 255};
      f.depth[order[n]] = kBackgroundDepth;
    }
  });
  if (FrameChecksum(f) != checksum)
    return Status(StatusCode::kCorrupt, "final image checksum differs: the decoder diverged");
  return std::move(f);
}

StatusOr<Frame> Decoder::DecodePredicted(const References& references, const Camera& camera,
                                         std::span<const uint8_t> residual, uint32_t checksum,
                                         ExtractedImage* extractedOut) const {
  auto p = Predict(references, camera);
  if (!p.ok()) return p.status();
  if (extractedOut) *extractedOut = p->extracted;
  return Compose(std::move(p).value(), residual, checksum);
}

}  // namespace ibr
