#include "app/pipeline/plate_images.h"

namespace app {

ibr::Frame ResidualImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final,
                         ibr::Rgba8 background) {
  ibr::Frame r(final.camera);
  for (size_t i = 0; i < r.PixelCount(); ++i) {
    const ibr::Rgba8& c = final.color[i];
    if (classes.empty() || classes[i] != ibr::PixelClass::kPossibleHit)
      r.color[i] = {0, 0, 0, 255};
    else if (c.r == background.r && c.g == background.g && c.b == background.b)
      r.color[i] = {40, 60, 230, 255};
    else
      r.color[i] = c;
  }
  return r;
}

ibr::Frame ResidualImage(const ibr::EncodedFrame& f, ibr::Rgba8 background) {
  return ResidualImage(f.classes, f.finalImage, background);
}

ibr::Rgba8 PossibleHitColor(ibr::PossibleHitRule rule) {
  switch (rule) {
    case ibr::PossibleHitRule::kUnseenStart:
      return {255, 140, 0, 255};  // orange
    case ibr::PossibleHitRule::kBehindFirst:
      return {255, 230, 0, 255};  // yellow
    case ibr::PossibleHitRule::kUnconnected:
      return {230, 30, 30, 255};  // red
    case ibr::PossibleHitRule::kGuard:
      return {255, 0, 255, 255};  // magenta
    case ibr::PossibleHitRule::kLeavesImage:
      return {0, 220, 255, 255};  // cyan
    case ibr::PossibleHitRule::kFront:
      return {60, 220, 60, 255};  // green
    default:
      return {255, 0, 255, 255};
  }
}

ibr::Frame ExtractedImage(const std::vector<ibr::PixelClass>& classes,
                          const std::vector<ibr::PossibleHitRule>& rules, const ibr::Frame& final) {
  ibr::Frame e = final;
  for (size_t i = 0; i < e.PixelCount(); ++i)
    if (!classes.empty() && classes[i] == ibr::PixelClass::kPossibleHit)
      e.color[i] = PossibleHitColor(i < rules.size() ? rules[i] : ibr::PossibleHitRule::kNone);
  return e;
}

ibr::Frame ExtractedImage(const ibr::EncodedFrame& f) {
  return ExtractedImage(f.classes, f.rules, f.finalImage);
}

}  // namespace app
