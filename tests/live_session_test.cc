// app::LiveSession, the GUI's live mode without Qt: frames a decoder reproduces bit for bit,
// redraws that encode nothing, the recording, and a restart that begins with an I-frame.
#include <optional>

#include <gtest/gtest.h>

#include "app/pipeline/live_session.h"
#include "ibr/decoder.h"
#include "scene_util.h"

namespace {

app::Scene HeadScene() {
  app::Scene s;
  s.volume = std::make_unique<vol::Volume>(HeadPhantom(48));
  s.tf = vol::PresetTransferFunction("ct-bone").value();
  s.caster = vol::RayCaster::Create(*s.volume, s.tf, {}).value();
  s.bounds = s.caster->visibleBounds();
  s.encoder.prediction.concavityThreshold = 220.0 / 48;  // one voxel, as PrepareScene sets it
  s.encoder.policy.iframeEvery = 4;
  return s;
}

TEST(LiveSession, FramesDecodeBitExactRedrawsEncodeNothingAndRestartBeginsWithAnIFrame) {
  app::Scene scene = HeadScene();
  const std::vector<ibr::Camera> cameras = OrbitCameras(scene.bounds, 10, 20, 64);
  app::LiveSession live(scene);
  std::optional<ibr::Decoder> decoder;
  int predicted = 0;
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (i == 6) live.Restart(scene);  // a new stream: its decoder starts afresh
    if (i == 0 || i == 6) decoder.emplace(scene.bounds, scene.encoder.prediction, 8);
    const ibr::EncodedFrame* f = live.Show(cameras[i].pose());
    ASSERT_NE(f, nullptr) << i;
    EXPECT_EQ(live.Show(cameras[i].pose()), nullptr) << "a redraw of frame " << i;
    if (i == 0 || i == 6) EXPECT_EQ(f->type, ibr::FrameType::kIFrame) << i;
    ASSERT_NE(live.Reference(f->referenceId), nullptr) << i;
    if (f->type == ibr::FrameType::kIFrame) {
      decoder->AddIFrame(f->referenceId, std::make_shared<ibr::Frame>(f->finalImage));
      continue;
    }
    ++predicted;
    auto decoded = decoder->DecodePredicted(f->references(), f->camera, f->residual, f->checksum);
    ASSERT_TRUE(decoded.ok()) << i << ": " << decoded.status().ToString();
    EXPECT_EQ(decoded->color, f->finalImage.color) << i;
  }
  EXPECT_GE(predicted, 4);                            // most frames are predicted and decode
  EXPECT_EQ(live.recorded().size(), cameras.size());  // redraws are not recorded
  EXPECT_EQ(live.count(), cameras.size());
  EXPECT_EQ(live.iframes(), static_cast<int>(cameras.size()) - predicted);
  EXPECT_EQ(live.frames().size(), cameras.size());
  EXPECT_EQ(live.Show(ibr::CameraPose{}), nullptr);  // no valid camera
}

TEST(LiveSession, KeepsOnlyTheNewestFrames) {
  app::Scene scene = HeadScene();
  app::LiveSession live(scene);
  const std::vector<ibr::Camera> cameras = OrbitCameras(scene.bounds, 40, 40, 16);
  for (const ibr::Camera& c : cameras) ASSERT_NE(live.Show(c.pose()), nullptr);
  EXPECT_EQ(live.frames().size(), app::LiveSession::kKeptFrames);
  EXPECT_EQ(live.frames().back().camera.pose(), cameras.back().pose());
  EXPECT_EQ(live.recorded().size(), cameras.size());
}

}  // namespace
