#include "app/plate_images.h"

namespace app {

// The paper's Plate 1 residual image: black where R_I decided, blue where a possible hit turned
// out to show nothing, the rendered colour where it showed something.
ibr::Frame ResidualImage(const ibr::EncodedFrame& f, const ibr::Frame& truth) {
  ibr::Frame r(f.camera);
  for (size_t i = 0; i < r.PixelCount(); ++i) {
    if (f.classes.empty() || f.classes[i] != ibr::PixelClass::kPossibleHit) {
      r.color[i] = {0, 0, 0, 255};
    } else if (truth.color[i].a == 0) {
      r.color[i] = {40, 60, 230, 255};
    } else {
      r.color[i] = f.finalImage.color[i];
    }
  }
  return r;
}

// The extracted image I_E: R_I's hits and misses, possible hits marked magenta.
ibr::Frame ExtractedImage(const ibr::EncodedFrame& f) {
  ibr::Frame e = f.finalImage;
  for (size_t i = 0; i < e.PixelCount(); ++i)
    if (!f.classes.empty() && f.classes[i] == ibr::PixelClass::kPossibleHit)
      e.color[i] = {255, 0, 255, 255};
  return e;
}

ibr::Frame ResidualImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final,
                         ibr::Rgba8 background) {
  ibr::EncodedFrame f(final.camera, final);
  f.classes = classes;
  ibr::Frame shown = final;  // alpha 0 where the final colour is the background's
  for (auto& c : shown.color)
    if (c.r == background.r && c.g == background.g && c.b == background.b) c.a = 0;
  return ResidualImage(f, shown);
}

ibr::Frame ExtractedImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final) {
  ibr::EncodedFrame f(final.camera, final);
  f.classes = classes;
  return ExtractedImage(f);
}

}  // namespace app
