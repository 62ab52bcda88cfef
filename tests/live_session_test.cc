// app::LiveSession, the GUI's live mode without Qt: frames a decoder reproduces bit for bit,
// redraws that encode nothing, the recording, and a restart that begins with an I-frame; and
// app::LiveWorker, which encodes it on its own thread: the newest pose wins.
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>

#include <gtest/gtest.h>

#include "app/pipeline/live_session.h"
#include "app/pipeline/live_worker.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/decoder.h"
#include "ibr/image_metrics.h"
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
    if (i == 0 || i == 6) {
      EXPECT_EQ(f->type, ibr::FrameType::kIFrame) << i;
    }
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

// Poses asked for while a frame is under way replace each other: the worker encodes the first
// and then only the newest; each finished frame is taken once, with its panes.
TEST(LiveWorker, ThePoseAskedForLastIsTheOneEncodedNext) {
  app::Scene scene = HeadScene();
  const std::vector<ibr::Camera> cameras = OrbitCameras(scene.bounds, 10, 20, 5);
  app::LiveSession live(scene);
  std::mutex m;
  std::condition_variable cv;
  int done = 0;
  bool release = false;
  {
    app::LiveWorker worker(live, scene.caster->background(), [&] {
      std::unique_lock lock(m);
      ++done;
      cv.notify_all();
      cv.wait(lock, [&] { return release; });  // the first frame's worker waits here
    });
    worker.Request(cameras[0].pose());
    {
      std::unique_lock lock(m);
      cv.wait(lock, [&] { return done == 1; });
    }
    EXPECT_FALSE(worker.idle()) << "a finished frame is left to take";
    for (size_t i = 1; i < cameras.size(); ++i) worker.Request(cameras[i].pose());
    std::optional<app::LiveWorker::Shown> first = worker.Take();
    ASSERT_TRUE(first.has_value());
    EXPECT_EQ(first->final.camera.pose(), cameras[0].pose());
    ASSERT_TRUE(first->reference.has_value()) << "an I-frame is its own reference";
    EXPECT_EQ(first->count, 1u);
    EXPECT_FALSE(worker.Take().has_value()) << "a frame is taken once";
    {
      std::lock_guard lock(m);
      release = true;
    }
    cv.notify_all();
    while (!worker.idle()) worker.Take();
    EXPECT_EQ(worker.With([](const app::LiveSession& s) { return s.count(); }), 2u);
  }  // the worker stops
  ASSERT_EQ(live.recorded().size(), 2u);
  EXPECT_EQ(live.recorded()[0], cameras[0].pose());
  EXPECT_EQ(live.recorded()[1], cameras.back().pose()) << "not the newest pose";
  EXPECT_EQ(done, 2);
}

// What the GUI shows for a pose before its frame is done: a codec::StreamDecoder's preview fed
// with the worker's I-frames and finished frames (R_I from the newest I-frame, possible hits from
// the frame shown); closer to the pose's frame than the shown frame unmoved; a coarse pass (2x2
// blocks) on a frame of more than 200,000 pixels.
TEST(LivePreview, ShowsTheNewPoseCloserThanTheUnmovedFrame) {
  app::Scene scene = HeadScene();
  const std::vector<ibr::Camera> cameras = OrbitCameras(scene.bounds, 3, 12, 96);
  app::LiveSession live(scene);
  scene.path.poses = {cameras[0].pose()};  // the header's image size, as the GUI's scene has it
  codec::StreamDecoder preview(scene.Header());
  EXPECT_EQ(preview.Preview(cameras[1]).status().code(), ibr::StatusCode::kNotFound);
  const ibr::EncodedFrame first = *live.Show(cameras[0].pose());
  ASSERT_EQ(first.type, ibr::FrameType::kIFrame);
  preview.AddIFrame(first.referenceId, *first.iframe);
  preview.SetShown(first.finalImage);
  auto shown = preview.Preview(cameras[1]);
  ASSERT_TRUE(shown.ok()) << shown.status().message();
  EXPECT_EQ(shown->camera.pose(), cameras[1].pose());
  const ibr::Frame exact = live.Show(cameras[1].pose())->finalImage;
  EXPECT_GT(ibr::Psnr(*shown, exact), ibr::Psnr(first.finalImage, exact) + 1.0)
      << ibr::Psnr(*shown, exact) << " vs unmoved " << ibr::Psnr(first.finalImage, exact);
  ibr::CameraPose large = cameras[1].pose();
  large.width = large.height = 520;
  const ibr::Camera big = ibr::Camera::FromPose(large).value();
  auto coarse = preview.Preview(big, codec::PreviewStep(520, 520));
  ASSERT_TRUE(coarse.ok());
  ASSERT_EQ(coarse->width(), 520);
  for (int y = 0; y < 520; y += 2)
    for (int x = 0; x < 520; x += 2)
      ASSERT_EQ(coarse->color[(y + 1) * 520 + x + 1], coarse->color[y * 520 + x]) << x << "," << y;
}

// Live mode in the video coding (the GUI's "compact" live coding): each pose coded as `ibrac
// serve --coding video` codes it and decoded by the client's decoder the session keeps (its
// frames equal the encoder's bit for bit, else ShowVideo fails); here an independent decoder
// fed the same payloads agrees too. Redraws code nothing, the paper's Show gives nothing, the
// frames stay close to full renders, and the preview warps the last frame into the next pose.
TEST(LiveSession, TheVideoCodingShowsWhatAClientDecodes) {
  app::Scene scene = HeadScene();
  const std::vector<ibr::Camera> cameras = OrbitCameras(scene.bounds, 8, 56, 64);  // 7 deg
  app::VideoOptions video;
  video.speed = 8, video.warpMinDegrees = 0, video.lookahead = 0, video.anchorEvery = 4;
  app::LiveSession live(scene, video);
  EXPECT_EQ(live.Show(cameras[0].pose()), nullptr) << "the paper's coding is off";
  codec::ArchiveHeader header = scene.Header();
  header.width = header.height = 64;
  app::SetVideoCoding(video, &header);
  ASSERT_TRUE(app::VideoSettingsFrom(video, &header.layout).ok());
  auto decoder = codec::VideoDecoder::Create(header.Video()).value();
  std::optional<ibr::Camera> before[3];
  uint32_t lastIndex = 0;
  int anchors = 0;
  for (size_t i = 0; i < cameras.size(); ++i) {
    auto shown = live.ShowVideo(cameras[i].pose());
    ASSERT_TRUE(shown.ok()) << i << ": " << shown.status().message();
    ASSERT_NE(*shown, nullptr) << i;
    const codec::EncodedVideoFrame& e = (*shown)->encoded;
    anchors += e.frame.anchor;
    auto redraw = live.ShowVideo(cameras[i].pose());
    ASSERT_TRUE(redraw.ok() && *redraw == nullptr) << "a redraw of frame " << i;
    const codec::VideoPayloadContext context = header.FrameContext(
        before[0] ? &*before[0] : nullptr, lastIndex,
        codec::PoseHistory{before[1] ? &*before[1] : nullptr, before[2] ? &*before[2] : nullptr});
    const std::vector<uint8_t> payload = codec::EncodeVideoPayload(e.frame, context);
    EXPECT_EQ(payload.size(), (*shown)->bytes) << i;
    auto parsed = codec::ParseVideoPayload(payload, 64, 64, context);
    ASSERT_TRUE(parsed.ok()) << i;
    auto frame = decoder->Decode(*parsed);
    ASSERT_TRUE(frame.ok()) << i << ": " << frame.status().message();
    EXPECT_EQ(frame->color, e.finalImage.color) << "frame " << i;
    ibr::Frame full(cameras[i]);
    scene.caster->RenderFrame(&full);
    EXPECT_GT(ibr::Psnr(e.finalImage, full), 28.0) << i;
    if (i + 1 < cameras.size()) {  // the next pose's preview: closer than the frame unmoved
      auto preview = (*shown)->previewer.Preview(cameras[i + 1]);
      if (i > 0) {
        ASSERT_TRUE(preview.ok()) << i;
        ibr::Frame next(cameras[i + 1]);
        scene.caster->RenderFrame(&next);
        EXPECT_GT(ibr::Psnr(*preview, next), ibr::Psnr(e.finalImage, next)) << i;
      }
    }
    before[2] = before[1], before[1] = before[0], before[0] = e.frame.camera;
    lastIndex = e.frame.frameIndex;
  }
  EXPECT_EQ(anchors, 2);  // frame 0 (no reference yet) and frame 4
  EXPECT_EQ(live.iframes(), 2);
  EXPECT_EQ(live.recorded().size(), cameras.size());
}

}  // namespace

// The compact coding at 12 degrees a frame on the sample head at 512x512, libaom at the
// interactive speed: every frame the session's client decodes equals the encoder's (ShowVideo
// fails with "diverged" otherwise). With libaom's encoder on two threads at cpu-used 8 (libaom
// 3.6) its reconstruction of frame 2 was not what the stream decodes to.
TEST(LiveSession, TheCompactCodingStaysExactWhenTheCameraTurnsFast) {
  const char* ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  if (!std::filesystem::exists(ch2)) GTEST_SKIP() << "mricron-data not installed";
  app::SceneOptions o;
  o.volume = ch2;
  o.frames = 3, o.degrees = 36;
  auto scene = app::PrepareScene(o);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  app::VideoOptions video;
  video.speed = 8, video.warpMinDegrees = 0, video.lookahead = 0;
  app::LiveSession live(*scene, video);
  for (size_t i = 0; i < scene->path.poses.size(); ++i) {
    auto shown = live.ShowVideo(scene->path.poses[i]);
    ASSERT_TRUE(shown.ok()) << "frame " << i << ": " << shown.status().message();
    ASSERT_NE(*shown, nullptr) << i;
  }
}
