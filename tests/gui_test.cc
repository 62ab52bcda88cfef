// The GUI under a real X server (xvfb-run): open a volume, step frames and compare each pane's
// pixels with the library's own output for that frame; export from the GUI and from the CLI's
// code path and compare bytes; cancel an export; drag the mouse in live mode and decode the
// frames it produced; open the archive alone; bad input. Screenshots go to test_artifacts/.
#include <QVTKOpenGLNativeWidget.h>
#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QMouseEvent>
#include <QProcess>
#include <QRegularExpression>
#include <QSpinBox>
#include <QSurfaceFormat>
#include <QThread>
#include <QtCharts/QChartView>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include <QListWidget>

#include <gtest/gtest.h>

#include "app/cli/encode_command.h"
#include "app/pipeline/plate_images.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/camera_coder.h"
#include "codec/frame_payload.h"
#include "ibr/image_metrics.h"
#include "ibr/path_encoder.h"
#include "test_util.h"
#include "ui/frame_image.h"
#include "ui/ibr_pass.h"
#include "ui/main_window.h"
#include "ui/study.h"
#include "ui/study_dialog.h"
#include "ui/tf_editor.h"
#include "volume/phantom.h"
#include "volume/volume_io.h"

namespace {

namespace fs = std::filesystem;

std::string Artifacts() {
  const char* base = std::getenv("IBRAC_TEST_TMP");
  fs::path p = fs::path(base ? base : fs::temp_directory_path().string()) / "test_artifacts";
  fs::create_directories(p);
  return p.string();
}

std::vector<char> Bytes(const std::string& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The head phantom and the options every test opens it with.
app::SceneOptions HeadScene(const std::string& dir, int frames = 8) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {48, 48, 48};
  auto v = vol::MakePhantom(spec);
  EXPECT_TRUE(v.ok());
  const std::string file = dir + "/head.nrrd";
  EXPECT_TRUE(vol::WriteVolume(*v, file).ok());
  app::SceneOptions o;
  o.volume = file;
  o.tf = "ct-skin";
  o.size = "96x96";
  o.frames = frames;
  o.degrees = 60;
  return o;
}

class GuiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    window = std::make_unique<ui::MainWindow>();
    window->show();
    QApplication::processEvents();
  }
  void Screenshot(const std::string& name) {
    QApplication::processEvents();
    window->grab().save(QString::fromStdString(Artifacts() + "/" + name + ".png"));
  }
  // Starts `ibrac serve` with the options, connects, drags, and checks that the view ends on the
  // server's exact frame.
  void ConnectDragAndCheck(const QStringList& serveOptions, const std::string& shot);
  std::unique_ptr<ui::MainWindow> window;
};

TEST_F(GuiTest, EachPaneShowsTheLibrarysOutputForEveryFrame) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o))
      << window->error().toStdString();
  ASSERT_EQ(window->frameCount(), o.frames);
  // The library on its own: the same scene, the same encoder over the same path (its frames
  // come in encoding order), then frame by frame in display order.
  auto scene = app::PrepareScene(o);
  ASSERT_TRUE(scene.ok());
  ibr::Encoder encoder(*scene->caster, scene->bounds, scene->encoder);
  auto cameras = app::PathCameras(scene->path);
  ASSERT_TRUE(cameras.ok());
  ibr::PathEncoder path(encoder, *cameras);
  std::map<uint32_t, ibr::EncodedFrame> frames;
  std::map<uint32_t, std::shared_ptr<const ibr::Frame>> iframes;  // by id
  while (auto next = path.Next()) {
    if (next->frame.type == ibr::FrameType::kIFrame)
      iframes[next->frame.referenceId] = std::make_shared<ibr::Frame>(next->frame.finalImage);
    frames.emplace(next->index, std::move(next->frame));
  }
  ASSERT_EQ(frames.size(), static_cast<size_t>(o.frames));
  EXPECT_TRUE(std::any_of(frames.begin(), frames.end(), [](const auto& f) {
    return f.second.secondReferenceId.has_value();
  })) << "the export predicts from two references";
  for (int k = 0; k < o.frames; ++k) {
    window->showFrame(k);
    ASSERT_EQ(window->currentFrame(), k);
    const ibr::EncodedFrame& enc = frames.at(k);
    const ibr::Camera* cam = &enc.camera;
    std::shared_ptr<const ibr::Frame> iframe = iframes.at(enc.referenceId);  // the primary
    ibr::Frame truth(*cam);
    scene->caster->RenderFrame(&truth);
    EXPECT_EQ(window->paneImage(0), ui::FrameToImage(*iframe)) << "reference pane, frame " << k;
    EXPECT_EQ(window->paneImage(1), ui::FrameToImage(app::ExtractedImage(enc)))
        << "extracted pane, frame " << k;
    EXPECT_EQ(window->paneImage(2),
              ui::FrameToImage(app::ResidualImage(enc, scene->caster->background())))
        << "residual pane, frame " << k;
    const QImage drawn = window->mainViewPixels();
    EXPECT_EQ(drawn, ui::FrameToImage(enc.finalImage))
        << "main view, frame " << k << ": " << drawn.width() << "x" << drawn.height();
    // The timeline's figures are the encoder's.
    const ui::FrameStats& st = window->study()->stats(k);
    EXPECT_EQ(st.iframe, enc.type == ibr::FrameType::kIFrame);
    EXPECT_NEAR(st.residualPercent, 100.0 * enc.residualPixels / (96.0 * 96.0), 1e-9);
    const double psnr = ibr::Psnr(enc.finalImage, truth);
    if (std::isfinite(psnr)) {
      EXPECT_DOUBLE_EQ(st.psnr, psnr) << "frame " << k;
    }
  }
  Screenshot("gui_volume");
}

TEST_F(GuiTest, ExportGivesTheCliBytesAndCancelLeavesAValidShorterArchive) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 6);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  QString message;
  const std::string gui = dir + "/gui.ibrac", cli = dir + "/cli.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(gui), "orbit", &message))
      << window->error().toStdString();
  app::EncodeOptions eo;
  eo.scene = o;
  eo.out = cli;
  eo.quiet = true;
  ASSERT_EQ(app::RunEncode(eo), 0);
  EXPECT_EQ(Bytes(gui), Bytes(cli)) << "the GUI's export differs from ibrac encode";
  EXPECT_GT(Bytes(gui).size(), 1000u);

  window->setCancelExportAfter(3);
  const std::string cut = dir + "/cut.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(cut), "zoom", &message));
  EXPECT_NE(message.indexOf("valid archive of those 3 frames"), -1) << message.toStdString();
  auto reader = codec::ArchiveReader::Open(cut);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_EQ((*reader)->frameCount(), 3u);
  codec::ArchiveDecoder decoder(**reader);
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(decoder.DecodeFrame(k).ok());
  EXPECT_FALSE(fs::exists(cut + ".partial"));

  const std::string mp4 = dir + "/frames.mp4";
  ASSERT_TRUE(window->exportVideo(QString::fromStdString(mp4), &message))
      << window->error().toStdString();
  auto video = Bytes(mp4);
  ASSERT_GT(video.size(), 100u);
  EXPECT_EQ(std::string(video.begin() + 4, video.begin() + 8), "ftyp");
}

// The compact export (the video coding): the bytes of `ibrac encode --coding video` on the same
// scene, and a cancelled one is a valid, shorter archive whose frames decode.
TEST_F(GuiTest, CompactExportGivesTheCliVideoBytesAndCancelKeepsAValidArchive) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 8);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  QString message;
  const std::string gui = dir + "/gui_video.ibrac", cli = dir + "/cli_video.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(gui), "orbit", &message, "video"))
      << window->error().toStdString();
  app::EncodeOptions eo;
  eo.scene = o;
  eo.out = cli;
  eo.quiet = true;
  eo.coding = "video";
  ASSERT_EQ(app::RunEncode(eo), 0);
  EXPECT_EQ(Bytes(gui), Bytes(cli)) << "the GUI's compact export differs from ibrac encode";
  auto whole = codec::ArchiveReader::Open(gui);
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  EXPECT_EQ((*whole)->header().coding, codec::Coding::kVideo);
  EXPECT_EQ((*whole)->frameCount(), 8u);

  window->setCancelExportAfter(3);
  const std::string cut = dir + "/cut_video.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(cut), "zoom", &message, "video"));
  EXPECT_NE(message.indexOf("valid archive of those 3 frames"), -1) << message.toStdString();
  auto reader = codec::ArchiveReader::Open(cut);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_EQ((*reader)->frameCount(), 3u);
  codec::ArchiveDecoder decoder(**reader);
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(decoder.DecodeFrame(k).ok()) << k;
  EXPECT_FALSE(fs::exists(cut + ".partial"));
  EXPECT_FALSE(
      window->exportArchive(QString::fromStdString(dir + "/x.ibrac"), "orbit", &message, "mpeg"));
  EXPECT_NE(window->error().indexOf("paper or video"), -1) << window->error().toStdString();
}

// The transfer-function editor: a real mouse drag of a control point re-renders the live view
// at once; points are added and removed (two stay); the export keeps the edited function beside
// the archive, and `ibrac encode --tf` with it gives the same bytes.
TEST_F(GuiTest, TransferFunctionEditsRenderLiveAndExportAsTheCliWould) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  ui::TransferFunctionEditor* editor = window->transferFunctionEditor();
  ASSERT_EQ(editor->pointCount(), 4);  // ct-skin
  window->setLive(true);
  window->mainViewPixels();  // the live worker gets the pose
  ASSERT_TRUE(window->waitForLive()) << "no live frame";
  const QImage before = window->mainViewPixels();
  QWidget* viewport = editor->chartView()->viewport();
  const QPointF at = editor->pointPosition(1), to = at + QPointF(0, -60);
  auto send = [&](QEvent::Type type, QPointF p, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, p, viewport->mapToGlobal(p.toPoint()), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(viewport, &e);
  };
  ASSERT_EQ(editor->pointAt(at), 1);
  send(QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
  send(QEvent::MouseMove, to, Qt::NoButton, Qt::LeftButton);
  send(QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton);
  const vol::TransferFunction edited = editor->transferFunction();
  EXPECT_GT(edited.opacity[1].a, 0.2) << "the drag did not raise the point";
  EXPECT_EQ(edited.name, "edited");
  EXPECT_TRUE(window->live());
  ASSERT_TRUE(window->waitForLive()) << "no live frame after the edit";
  EXPECT_NE(window->mainViewPixels(), before) << "the live view did not re-render";
  const int k = editor->addPoint(1000, 0.5);
  EXPECT_EQ(editor->pointCount(), 5);
  EXPECT_LT(editor->transferFunction().opacity[k - 1].x, 1000);
  EXPECT_TRUE(editor->removePoint(k));
  while (editor->pointCount() > 2) ASSERT_TRUE(editor->removePoint(2));
  EXPECT_FALSE(editor->removePoint(0)) << "fewer than two points";
  editor->setTransferFunction(edited);
  editor->movePoint(1, edited.opacity[1].x, edited.opacity[1].a);  // applies it again

  // Window/level: Ctrl+drag on the view, down raises the level (the inner points move up the
  // data axis, the ends stay), right widens the window; the view re-renders, the camera stays.
  QWidget* view = window->mainView();
  const QImage leveled = window->mainViewPixels();
  auto drag = [&](QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, p, view->mapToGlobal(p), button, buttons, Qt::ControlModifier);
    QApplication::sendEvent(view, &e);
  };
  drag(QEvent::MouseButtonPress, {100, 100}, Qt::LeftButton, Qt::LeftButton);
  drag(QEvent::MouseMove, {100, 130}, Qt::NoButton, Qt::LeftButton);
  drag(QEvent::MouseButtonRelease, {100, 130}, Qt::LeftButton, Qt::NoButton);
  const vol::TransferFunction wl = editor->transferFunction();
  ASSERT_EQ(wl.opacity.size(), edited.opacity.size());
  EXPECT_GT(wl.opacity[1].x, edited.opacity[1].x) << "the level did not rise";
  EXPECT_EQ(wl.opacity.front().x, edited.opacity.front().x);
  EXPECT_EQ(wl.opacity.back().x, edited.opacity.back().x);
  ASSERT_TRUE(window->waitForLive()) << "no live frame after window/level";
  EXPECT_NE(window->mainViewPixels(), leveled) << "window/level did not re-render";
  drag(QEvent::MouseButtonPress, {100, 100}, Qt::LeftButton, Qt::LeftButton);
  drag(QEvent::MouseMove, {160, 100}, Qt::NoButton, Qt::LeftButton);
  drag(QEvent::MouseButtonRelease, {160, 100}, Qt::LeftButton, Qt::NoButton);
  const auto& o2 = editor->transferFunction().opacity;
  EXPECT_GT(o2[2].x - o2[1].x, wl.opacity[2].x - wl.opacity[1].x) << "the window did not widen";
  QString message;
  const std::string gui = dir + "/edited.ibrac", cli = dir + "/edited_cli.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(gui), "orbit", &message))
      << window->error().toStdString();
  ASSERT_TRUE(fs::exists(gui + ".tf.json"));
  app::EncodeOptions eo;
  eo.scene = o;
  eo.scene.tf = gui + ".tf.json";
  eo.out = cli;
  eo.quiet = true;
  ASSERT_EQ(app::RunEncode(eo), 0);
  EXPECT_EQ(Bytes(gui), Bytes(cli)) << "the edited function's export differs from ibrac encode";
}

TEST_F(GuiTest, MouseDragInLiveModeGivesFramesTheDecoderReproduces) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  QWidget* view = window->mainView();
  const QPoint c(48, 48);
  auto send = [&](QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, p, view->mapToGlobal(p), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(view, &e);
    QApplication::processEvents();
  };
  // A user slower than the encoder: each move's frame is drawn before the next move.
  auto sendAndWait = [&](QEvent::Type type, QPoint p, Qt::MouseButton button,
                         Qt::MouseButtons buttons) {
    send(type, p, button, buttons);
    ASSERT_TRUE(window->waitForLive()) << "the live worker did not finish a frame";
  };
  sendAndWait(QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= 8; ++i)
    sendAndWait(QEvent::MouseMove, c + QPoint(3 * i, i), Qt::NoButton, Qt::LeftButton);
  sendAndWait(QEvent::MouseButtonRelease, c + QPoint(24, 8), Qt::LeftButton, Qt::NoButton);
  EXPECT_TRUE(window->live()) << "a drag on a volume goes live";
  const auto& frames = window->liveFrames();
  ASSERT_GE(frames.size(), 5u) << "the drag made too few frames";
  EXPECT_FALSE(frames.front().camera.pose() == frames.back().camera.pose())
      << "the drag did not move the camera";
  // Every live frame through the codec and the decoder alone: the same final image.
  auto archive = codec::ArchiveReader::Open(window->study()->archivePath());
  ASSERT_TRUE(archive.ok());
  codec::StreamDecoder decoder((*archive)->header());
  size_t predicted = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const ibr::EncodedFrame& f = frames[k];
    const bool iframe = f.type == ibr::FrameType::kIFrame;
    std::vector<uint8_t> payload =
        iframe ? codec::EncodeIFramePayload(k, f.referenceId, *f.iframe, f.checksum, 1,
                                            codec::PlaneCoding::kZstd,
                                            (*archive)->header().depthQuantum)
               : codec::EncodePredictedPayload(k, f.referenceId, f.finalImage, f.order, f.residual,
                                               f.checksum, codec::ResidualCoder::kPredictedZstd);
    auto stored = codec::ParseFramePayload(iframe, payload, 96, 96);
    ASSERT_TRUE(stored.ok()) << stored.status().message();
    auto decoded = decoder.Decode(*stored);
    ASSERT_TRUE(decoded.ok()) << "live frame " << k << ": " << decoded.status().message();
    EXPECT_EQ(decoded->color, f.finalImage.color) << "live frame " << k;
    predicted += !iframe;
  }
  EXPECT_GT(predicted, 0u) << "every live frame was an I-frame";
  EXPECT_EQ(window->mainViewPixels(), ui::FrameToImage(frames.back().finalImage))
      << "the view shows the last frame";
  Screenshot("gui_live");
  // Moves sent without waiting for their frames: the last frame drawn is the last pose's (that
  // poses asked for while a frame is under way give way to the newest: LiveWorker's unit test).
  send(QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= 8; ++i)
    send(QEvent::MouseMove, c - QPoint(4 * i, 2 * i), Qt::NoButton, Qt::LeftButton);
  send(QEvent::MouseButtonRelease, c - QPoint(32, 16), Qt::LeftButton, Qt::NoButton);
  ASSERT_TRUE(window->waitForLive()) << "the live worker did not finish";
  const auto burst = window->liveFrames();
  vtkCamera* camera =
      window->mainView()->renderWindow()->GetRenderers()->GetFirstRenderer()->GetActiveCamera();
  EXPECT_TRUE(burst.back().camera.pose() == ui::IbrPass::PoseFromCamera(camera, 96, 96))
      << "the last frame is not the last pose's";
  EXPECT_EQ(window->mainViewPixels(), ui::FrameToImage(burst.back().finalImage))
      << "the view does not show the last pose's frame";
  // The recorded interaction exports like any path, and the CLI reproduces it from the JSON.
  QString message;
  const std::string rec = dir + "/recorded.ibrac";
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(rec), "recorded", &message))
      << window->error().toStdString();
  app::EncodeOptions eo;
  eo.scene = o;
  eo.scene.path = rec + ".path.json";
  eo.out = dir + "/recorded_cli.ibrac";
  eo.quiet = true;
  ASSERT_EQ(app::RunEncode(eo), 0);
  EXPECT_EQ(Bytes(rec), Bytes(eo.out));
}

// Live mode in the compact coding (the video coding as a server streams it): a drag gives
// frames that the session's client decoder reproduced bit for bit (else the status line names the
// error), the view shows the newest, the line under it counts bytes and anchors, and switching
// back to exact gives the paper's frames again.
TEST_F(GuiTest, CompactLiveModeShowsWhatAClientDecodes) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  window->setLiveCoding("video");
  auto* coding = window->findChild<QComboBox*>("liveCoding");
  ASSERT_NE(coding, nullptr);
  EXPECT_EQ(coding->currentData().toString(), "video");
  QWidget* view = window->mainView();
  const QPoint c(48, 48);
  auto sendAndWait = [&](QEvent::Type type, QPoint p, Qt::MouseButton button,
                         Qt::MouseButtons buttons) {
    QMouseEvent e(type, p, view->mapToGlobal(p), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(view, &e);
    QApplication::processEvents();
    ASSERT_TRUE(window->waitForLive()) << "the live worker did not finish a frame";
  };
  sendAndWait(QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= 8; ++i)
    sendAndWait(QEvent::MouseMove, c + QPoint(4 * i, i), Qt::NoButton, Qt::LeftButton);
  sendAndWait(QEvent::MouseButtonRelease, c + QPoint(32, 8), Qt::LeftButton, Qt::NoButton);
  EXPECT_TRUE(window->live());
  EXPECT_TRUE(window->error().isEmpty()) << window->error().toStdString();
  const QString line = window->findChild<QLabel*>("liveLabel")->text();
  EXPECT_TRUE(line.startsWith("live (compact):")) << line.toStdString();
  const QRegularExpressionMatch frames = QRegularExpression("in (\\d+) frames").match(line);
  ASSERT_TRUE(frames.hasMatch()) << line.toStdString();
  EXPECT_GE(frames.captured(1).toInt(), 8) << "a frame for each move";
  EXPECT_TRUE(window->liveFrames().empty()) << "the paper's coding ran too";
  const std::optional<ibr::Frame> last = window->lastLiveVideoFrame();
  ASSERT_TRUE(last.has_value());
  vtkCamera* camera =
      window->mainView()->renderWindow()->GetRenderers()->GetFirstRenderer()->GetActiveCamera();
  EXPECT_TRUE(last->camera.pose() ==
              codec::Binary32Pose(ui::IbrPass::PoseFromCamera(camera, 96, 96)))
      << "the last frame is not the last pose's";
  EXPECT_EQ(window->mainViewPixels(), ui::FrameToImage(*last)) << "the view shows the last frame";
  window->setLiveCoding("paper");
  EXPECT_TRUE(window->live()) << "a change of coding keeps live mode on";
  sendAndWait(QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
  sendAndWait(QEvent::MouseMove, c - QPoint(6, 2), Qt::NoButton, Qt::LeftButton);
  sendAndWait(QEvent::MouseButtonRelease, c - QPoint(6, 2), Qt::LeftButton, Qt::NoButton);
  EXPECT_FALSE(window->liveFrames().empty()) << "exact live mode made no frame";
  EXPECT_FALSE(window->lastLiveVideoFrame().has_value());
}

TEST_F(GuiTest, AnArchiveAloneShowsTheSamePanesAndRefusesLiveMode) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 7);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  std::vector<QImage> withVolume[3];
  for (int k = 0; k < 7; ++k) {
    window->showFrame(k);
    for (int p = 0; p < 3; ++p) withVolume[p].push_back(window->paneImage(p));
  }
  const std::string file = dir + "/a.ibrac";
  QString message;
  ASSERT_TRUE(window->exportArchive(QString::fromStdString(file), "orbit", &message));
  ui::MainWindow client;
  client.show();
  ASSERT_TRUE(client.openArchive(QString::fromStdString(file))) << client.error().toStdString();
  ASSERT_EQ(client.frameCount(), 7);
  EXPECT_FALSE(client.study()->hasVolume());
  for (int k = 6; k >= 0; --k) {  // backwards: random access
    client.showFrame(k);
    for (int p = 0; p < 3; ++p)
      EXPECT_EQ(client.paneImage(p), withVolume[p][k]) << "pane " << p << " frame " << k;
  }
  client.setLive(true);
  EXPECT_FALSE(client.live());
}

TEST_F(GuiTest, AVideoCodedArchivePlaysBackItsFinalImages) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 6);
  auto scene = app::PrepareScene(o);
  ASSERT_TRUE(scene.ok());
  app::VideoOptions video;
  video.speed = 8;
  video.anchorEvery = 3;
  std::vector<ibr::Frame> finals;
  auto keep = [&](size_t, size_t, const codec::EncodedVideoFrame& e, double) {
    finals.push_back(e.finalImage);
    return true;
  };
  const std::string file = dir + "/v.ibrac";
  ASSERT_TRUE(app::EncodeVideoArchive(*scene, o, video, file, keep).ok());
  ui::MainWindow client;
  client.show();
  ASSERT_TRUE(client.openArchive(QString::fromStdString(file))) << client.error().toStdString();
  ASSERT_EQ(client.frameCount(), 6);
  for (int k : {5, 2, 3, 0, 4}) {  // random access: decoded on from the key frame
    client.showFrame(k);
    EXPECT_EQ(client.mainViewPixels(), ui::FrameToImage(finals[k])) << "frame " << k;
    for (int p = 0; p < 3; ++p) EXPECT_EQ(client.paneImage(p), ui::FrameToImage(finals[k]));
  }
}

TEST_F(GuiTest, ADicomFolderWithTwoSeriesOpensTheOneChosen) {
  const std::string dir = TestDir();
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {32, 32, 24};
  auto head = vol::MakePhantom(spec);
  spec.kind = vol::PhantomKind::kSphere;
  auto sphere = vol::MakePhantom(spec);
  ASSERT_TRUE(head.ok() && sphere.ok());
  ASSERT_TRUE(vol::WriteDicomSeries(*head, dir + "/study/a", "1.2.3.4.301", "head").ok());
  ASSERT_TRUE(vol::WriteDicomSeries(*sphere, dir + "/b", "1.2.3.4.302", "sphere").ok());
  for (const auto& e : fs::directory_iterator(dir + "/b"))  // one folder, two series
    fs::rename(e.path(), dir + "/study/a/b_" + e.path().filename().string());
  app::SceneOptions o;
  o.tf = "ct-skin";
  o.size = "64x64";
  o.frames = 3;
  QStringList offered;
  // Cancelled: nothing opens.
  EXPECT_FALSE(window->openDicomFolder(QString::fromStdString(dir + "/study/a"),
                                       [&](const QStringList& items) {
                                         offered = items;
                                         return -1;
                                       }));
  ASSERT_EQ(offered.size(), 2);
  EXPECT_TRUE(offered.join(" ").contains("sphere"));
  EXPECT_EQ(window->frameCount(), 0);
  // The second series: the sphere, as the loader reads it with that UID.
  const int pick = offered[0].contains("sphere") ? 0 : 1;
  ASSERT_TRUE(window->openDicomFolder(QString::fromStdString(dir + "/study/a"),
                                      [&](const QStringList&) { return pick; }))
      << window->error().toStdString();
  EXPECT_EQ(window->study()->options().series.rfind("1.2.3.4.302", 0), 0u)
      << window->study()->options().series;
  EXPECT_GT(window->frameCount(), 0);
  // Its voxels are the sphere's, not the head's.
  vol::LoadOptions lo;
  lo.seriesUid = window->study()->options().series;
  auto chosen = vol::LoadVolume(dir + "/study/a", lo);
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ(window->study()->scene()->volume->Fingerprint(), chosen->Fingerprint());
  EXPECT_NE(chosen->Fingerprint(), head->Fingerprint());
}

TEST_F(GuiTest, BadInputIsOneLineAndChangesNothing) {
  const std::string dir = TestDir();
  EXPECT_FALSE(window->openVolume(QString::fromStdString(dir + "/missing.nii")));
  EXPECT_FALSE(window->error().isEmpty());
  EXPECT_EQ(window->error().indexOf('\n'), -1);
  std::ofstream(dir + "/junk.ibrac") << "IBRAC\r\n\x1a\nnot an archive at all";
  EXPECT_FALSE(window->openArchive(QString::fromStdString(dir + "/junk.ibrac")));
  EXPECT_EQ(window->frameCount(), 0);
  QString message;
  EXPECT_FALSE(window->exportArchive(QString::fromStdString(dir + "/x.ibrac"), "orbit", &message));
  EXPECT_FALSE(fs::exists(dir + "/x.ibrac"));
  EXPECT_FALSE(window->connectTo("127.0.0.1:1", QString::fromStdString(dir + "/no-token")));
  // A file a library aborts on (GDCM asserts on this RT Dose, issue 14), read in a child process
  // as ibrac-gui does: one line, and the window lives on to open a good volume.
  ASSERT_EQ(std::system(("/usr/bin/python3 " IBRAC_TESTS_DIR "/make_dicom.py " + dir).c_str()), 0);
  app::ReadVolumesInChildProcess(IBRAC_BIN);
  EXPECT_FALSE(window->openVolume(QString::fromStdString(dir + "/rtdose_one_frame.dcm")));
  EXPECT_NE(window->error().indexOf("refused"), -1) << window->error().toStdString();
  EXPECT_EQ(window->error().indexOf('\n'), -1);
  app::SceneOptions o = HeadScene(dir, 4);
  EXPECT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  app::ReadVolumesInChildProcess("");
}

TEST_F(GuiTest, ChartClickTogglesAndControls) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 10);
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o));
  // A click on the chart jumps to the frame under the cursor.
  auto* chart = window->findChild<QtCharts::QChartView*>("timeline");
  ASSERT_NE(chart, nullptr);
  QApplication::processEvents();
  auto series = chart->chart()->series().first();
  const QPointF at = chart->chart()->mapToPosition(QPointF(7, 0), series);
  QMouseEvent click(QEvent::MouseButtonPress, at.toPoint(),
                    chart->viewport()->mapToGlobal(at.toPoint()), Qt::LeftButton, Qt::LeftButton,
                    Qt::NoModifier);
  QApplication::sendEvent(chart->viewport(), &click);
  EXPECT_EQ(window->currentFrame(), 7);
  // Full render and the difference image in the main view.
  auto scene = app::PrepareScene(o);
  ASSERT_TRUE(scene.ok());
  ibr::Frame truth(window->study()->camera(7));
  scene->caster->RenderFrame(&truth);
  auto* full = window->findChild<QCheckBox*>("fullToggle");
  auto* diff = window->findChild<QCheckBox*>("diffToggle");
  ASSERT_TRUE(full && diff);
  full->setChecked(true);
  EXPECT_EQ(window->mainViewPixels(), ui::FrameToImage(truth));
  full->setChecked(false);
  diff->setChecked(true);
  QImage d = window->mainViewPixels();
  auto panes = window->study()->Decode(7);
  ASSERT_TRUE(panes.ok());
  const ibr::Rgba8 a = panes->final.color[48 * 96 + 40], b = truth.color[48 * 96 + 40];
  EXPECT_EQ(qRed(d.pixel(40, 48)), std::min(255, 8 * std::abs(int(a.r) - int(b.r))));
  diff->setChecked(false);
  // The controls re-encode: an I-frame every 2 frames.
  auto* every = window->findChild<QSpinBox*>("iframeEvery");
  ASSERT_NE(every, nullptr);
  every->setValue(2);
  ASSERT_TRUE(window->applyControls()) << window->error().toStdString();
  for (int k = 0; k < window->frameCount(); ++k)
    EXPECT_EQ(window->study()->stats(k).iframe, k % 2 == 0) << k;
  EXPECT_EQ(window->study()->options().iframeEvery, 2);
}

// Surfaces (issue 17): a study opened with an isosurface shows it, the toggle hides and shows it
// again (re-encoding), a mesh added from a file joins it, a bad mesh changes nothing.
TEST_F(GuiTest, SurfacesToggleAndAMeshAddedFromAFile) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  o.surfaces.isosurfaces = {500};
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o))
      << window->error().toStdString();
  auto* toggle = window->findChild<QCheckBox*>("surfacesToggle");
  ASSERT_NE(toggle, nullptr);
  EXPECT_TRUE(toggle->isEnabled() && toggle->isChecked());
  ASSERT_NE(window->study()->scene()->caster->surfaces(), nullptr);
  const QImage with = window->mainViewPixels();
  toggle->setChecked(false);
  EXPECT_EQ(window->study()->scene()->caster->surfaces(), nullptr);
  EXPECT_TRUE(window->study()->options().surfaces.Empty());
  EXPECT_NE(window->mainViewPixels(), with);
  toggle->setChecked(true);
  EXPECT_EQ(window->mainViewPixels(), with);  // the same scene again, the same pixels
  std::ofstream(dir + "/bad.stl") << "solid x\nendsolid x\n";
  EXPECT_FALSE(window->addSurface(QString::fromStdString(dir + "/bad.stl")));
  EXPECT_EQ(window->study()->options().surfaces.surfaces.size(), 0u);
  std::ofstream(dir + "/tri.stl")
      << "solid t\nfacet normal 0 0 1\nouter loop\nvertex -300 -300 0\nvertex 300 -300 0\n"
         "vertex 0 300 0\nendloop\nendfacet\nendsolid t\n";
  ASSERT_TRUE(window->addSurface(QString::fromStdString(dir + "/tri.stl")))
      << window->error().toStdString();
  EXPECT_EQ(window->study()->scene()->caster->surfaces()->meshes().size(), 2u);
  EXPECT_NE(window->mainViewPixels(), with);
  Screenshot("gui_surfaces");
}

// The list of surfaces: one row per label of a label map; unchecking one leaves it out of R_M's
// scene, a colour given to one replaces its palette colour; both survive into the archive's META.
TEST_F(GuiTest, EachSurfaceShowsHidesAndTakesAColour) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 3);
  vol::VolumeGeometry g;
  g.dims = {24, 24, 24};
  g.spacing = {8, 8, 8};
  g.origin = {-92, -92, -92};
  vol::Volume labels = vol::Volume::Allocate(g, vol::ScalarType::kUInt8).value();
  for (int k = 2; k < 22; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 2; i < 22; ++i) labels.Set(i, j, k, i < 8 ? 1 : (i < 15 ? 2 : 3));  // in front
  ASSERT_TRUE(vol::WriteVolume(labels, dir + "/labels.nrrd").ok());
  o.surfaces.labels = dir + "/labels.nrrd";
  ASSERT_TRUE(window->openVolume(QString::fromStdString(o.volume), &o))
      << window->error().toStdString();
  auto* list = window->findChild<QListWidget*>("surfaceList");
  ASSERT_NE(list, nullptr);
  ASSERT_EQ(list->count(), 3);
  EXPECT_EQ(list->item(1)->text(), "label 2");
  const QImage all = window->mainViewPixels();
  ASSERT_TRUE(window->setSurfaceShown(1, false)) << window->error().toStdString();
  const auto* tracer = window->study()->scene()->caster->surfaces();
  ASSERT_NE(tracer, nullptr);
  ASSERT_EQ(tracer->meshes().size(), 2u);
  EXPECT_EQ(tracer->meshes()[1].name, "label 3");
  EXPECT_EQ(list->item(1)->checkState(), Qt::Unchecked);
  EXPECT_NE(window->mainViewPixels(), all);
  ASSERT_TRUE(window->setSurfaceColour(2, QColor(0, 255, 0))) << window->error().toStdString();
  tracer = window->study()->scene()->caster->surfaces();
  EXPECT_EQ(tracer->meshes()[1].colour, (std::array<float, 3>{0, 1, 0}));
  EXPECT_FALSE(window->setSurfaceShown(7, false));  // no such surface: nothing changes
  EXPECT_EQ(window->study()->scene()->caster->surfaces()->meshes().size(), 2u);
  // The archive's META keeps the choice: verify re-renders the same scene.
  const std::string meta = window->study()->scene()->MetaJson(window->study()->options());
  EXPECT_NE(meta.find("\"hidden\":[1]"), std::string::npos) << meta;
  ASSERT_TRUE(window->setSurfaceShown(1, true));
  EXPECT_EQ(window->study()->scene()->caster->surfaces()->meshes().size(), 3u);
  Screenshot("gui_surface_list");
}

// Both codings: the paper's (protocol 1 frames) and the video coding (protocol 2, VFRM).
TEST_F(GuiTest, ConnectsToARealServerAndShowsItsExactFrames) {
  for (const char* coding : {"paper", "video"}) {
    SCOPED_TRACE(coding);
    window = std::make_unique<ui::MainWindow>();
    window->show();
    ConnectDragAndCheck({"--coding", coding, "--speed", "8"}, std::string("gui_remote_") + coding);
  }
}

// The connect dialog's study list: sortable by any column (files as numbers), filtered by a
// text in any column, case-insensitively; the chosen row names its series or volume.
TEST_F(GuiTest, TheStudyListSortsFiltersAndNamesTheChosenSeries) {
  codec::StudyEntry a{"1.2.1", "Doe^Jane", "P1", "20261201", "CT head", "CT", {}};
  a.series = {{"1.2.1.1", -1, "CT", "axial 5 mm", 40}, {"1.2.1.2", -1, "CT", "axial 1 mm", 312}};
  codec::StudyEntry b{"1.2.2", "Roe^Richard", "P2", "20261215", "MR brain", "MR", {}};
  b.series = {{"1.2.2.1", -1, "MR", "T1 MPRAGE", 176}};
  ui::StudyDialog dialog({a, b});
  ASSERT_EQ(dialog.visibleRows(), 3);
  EXPECT_EQ(dialog.cell(0, 0), "Roe^Richard") << "newest study first";
  EXPECT_EQ(dialog.cell(0, 2), "2026-12-15");
  dialog.sortBy(6, Qt::DescendingOrder);
  EXPECT_EQ(dialog.cell(0, 6), "312");
  EXPECT_EQ(dialog.cell(2, 6), "40") << "files sort as numbers";
  dialog.setFilter("doe^");
  ASSERT_EQ(dialog.visibleRows(), 2);
  dialog.setFilter("mprage");
  ASSERT_EQ(dialog.visibleRows(), 1);
  dialog.select(0);
  std::string uid;
  int index = 0;
  ASSERT_TRUE(dialog.chosen(&uid, &index));
  EXPECT_EQ(uid, "1.2.2.1");
  EXPECT_EQ(index, -1);
  dialog.setFilter("nothing like it");
  EXPECT_EQ(dialog.visibleRows(), 0);
}

// Through a real server: its list (two volume files), the one chosen by a filter opens.
TEST_F(GuiTest, ConnectsToTheSeriesChosenInTheServersStudyList) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kSphere;
  spec.dims = {32, 32, 32};
  ASSERT_TRUE(vol::WriteVolume(vol::MakePhantom(spec).value(), dir + "/sphere.nrrd").ok());
  std::ofstream(dir + "/token") << "gui-token\n";
  QProcess server;
  server.setProcessChannelMode(QProcess::MergedChannels);
  server.start(IBRAC_BIN, {"serve", QString::fromStdString(o.volume),
                           QString::fromStdString(dir + "/sphere.nrrd"), "--size", "64x64",
                           "--listen", "127.0.0.1:0", "--token-file",
                           QString::fromStdString(dir + "/token")});
  ASSERT_TRUE(server.waitForStarted(5000));
  QString port;
  for (int i = 0; i < 200 && port.isEmpty(); ++i) {
    server.waitForReadyRead(100);
    while (server.canReadLine() && port.isEmpty()) {
      QString line = server.readLine();
      if (line.startsWith("listening on 127.0.0.1:")) port = line.mid(23).trimmed();
    }
  }
  ASSERT_FALSE(port.isEmpty()) << "the server did not start";
  window = std::make_unique<ui::MainWindow>();
  window->show();
  int rows = 0;
  ASSERT_TRUE(window->chooseAndConnect("127.0.0.1:" + port, QString::fromStdString(dir + "/token"),
                                       [&](ui::StudyDialog& d) {
                                         rows = d.visibleRows();
                                         d.setFilter("sphere");
                                         d.select(0);
                                         return d.visibleRows() == 1;
                                       }))
      << window->error().toStdString();
  EXPECT_EQ(rows, 2);
  for (int i = 0; i < 300 && window->remoteFramesReceived() < 1; ++i) {
    QApplication::processEvents();
    QThread::msleep(10);
  }
  EXPECT_GE(window->remoteFramesReceived(), 1);
  EXPECT_EQ(window->mainView()->width(), 64);
  // Cancelled: nothing connects, and the reason is one line.
  EXPECT_FALSE(window->chooseAndConnect("127.0.0.1:" + port,
                                        QString::fromStdString(dir + "/token"),
                                        [](ui::StudyDialog&) { return false; }));
  EXPECT_EQ(window->error(), "no series chosen");
  window.reset();
  server.kill();
  server.waitForFinished();
}

void GuiTest::ConnectDragAndCheck(const QStringList& serveOptions, const std::string& shot) {
  const std::string dir = TestDir();
  app::SceneOptions o = HeadScene(dir, 4);
  std::ofstream(dir + "/token") << "gui-token\n";
  QProcess server;
  server.setProcessChannelMode(QProcess::MergedChannels);
  server.start(IBRAC_BIN,
               QStringList{"serve", QString::fromStdString(o.volume), "--tf", "ct-skin", "--size",
                           "96x96", "--listen", "127.0.0.1:0", "--token-file",
                           QString::fromStdString(dir + "/token")} +
                   serveOptions);
  ASSERT_TRUE(server.waitForStarted(5000));
  QString port;
  for (int i = 0; i < 100 && port.isEmpty(); ++i) {
    server.waitForReadyRead(100);
    QString line = server.readLine();
    if (line.startsWith("listening on 127.0.0.1:")) port = line.mid(23).trimmed();
  }
  ASSERT_FALSE(port.isEmpty()) << "the server did not start";
  ASSERT_TRUE(window->connectTo("127.0.0.1:" + port, QString::fromStdString(dir + "/token")))
      << window->error().toStdString();
  EXPECT_TRUE(window->live());
  auto waitFor = [&](int frames) {
    for (int i = 0; i < 200 && window->remoteFramesReceived() < frames; ++i) {
      QApplication::processEvents();
      QThread::msleep(10);
    }
  };
  waitFor(1);
  ASSERT_GE(window->remoteFramesReceived(), 1) << "no frame from the server";
  QWidget* view = window->mainView();
  auto send = [&](QEvent::Type type, QPoint p, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, p, view->mapToGlobal(p), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(view, &e);
    QApplication::processEvents();
  };
  send(QEvent::MouseButtonPress, {48, 48}, Qt::LeftButton, Qt::LeftButton);
  for (int i = 1; i <= 6; ++i)
    send(QEvent::MouseMove, QPoint(48 + 4 * i, 48), Qt::NoButton, Qt::LeftButton);
  send(QEvent::MouseButtonRelease, {72, 48}, Qt::LeftButton, Qt::NoButton);
  waitFor(2);
  // Let the last pose's exact frame arrive, then the view shows it.
  for (int i = 0; i < 100; ++i) {
    QApplication::processEvents();
    QThread::msleep(10);
  }
  EXPECT_GE(window->remoteFramesReceived(), 2);
  EXPECT_EQ(window->mainViewPixels(), window->lastRemoteImage())
      << "the view does not show the exact frame";
  EXPECT_FALSE(window->lastRemoteImage().isNull());
  Screenshot(shot);
  window.reset();  // closes the session
  server.kill();
  server.waitForFinished();
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Listing the tests (gtest_discover_tests at build time) needs no X server.
  if (::testing::GTEST_FLAG(list_tests)) return RUN_ALL_TESTS();
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QCoreApplication::setOrganizationName("ibrac-test");  // QSettings away from the user's
  return RUN_ALL_TESTS();
}
