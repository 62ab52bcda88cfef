#include "ui/main_window.h"

#include <QVTKOpenGLNativeWidget.h>

#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QColorDialog>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QThread>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkUnsignedCharArray.h>

#include "app/output/file_output.h"
#include "app/pipeline/archive_encode.h"
#include "app/pipeline/live_session.h"
#include "app/pipeline/live_worker.h"
#include "app/pipeline/plate_images.h"
#include "app/pipeline/video_encode.h"
#include "app/pipeline/video_export.h"
#include "app/remote/remote_client.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/camera_path.h"
#include "ibr/stopwatch.h"
#include "ui/frame_image.h"
#include "ui/ibr_pass.h"
#include "ui/remote_link.h"
#include "ui/study.h"
#include "ui/study_dialog.h"
#include "ui/tf_editor.h"
#include "volume/ray_caster.h"
#include "volume/transfer_function.h"
#include "volume/volume_io.h"

namespace ui {

using namespace QtCharts;

// What the window keeps of live mode besides the local session (app::LiveSession): the worker
// that encodes it, the image shown, and the remote session's counters.
struct LiveState {
  std::unique_ptr<app::LiveSession> session;  // a local volume's live frames
  std::unique_ptr<app::LiveWorker> worker;    // its worker thread, while live mode is on
  // What a moved pose shows before its frame: R_I from the newest I-frame, as a remote client's;
  // in the video coding the warp of the last frame (codec::VideoPreviewer).
  std::optional<codec::StreamDecoder> preview;
  std::optional<codec::VideoPreviewer> videoPreview;
  bool video = false;  // the live coding: the paper's (exact) or the video coding (compact)
  std::vector<ibr::CameraPose> remotePoses;   // the remote interaction
  std::optional<ibr::CameraPose> last;        // the pose requested last
  ibr::Frame image{ibr::Camera()};
  int iframes = 0;
  bool exactPending = false;  // remote: an exact frame arrived for the pose shown: draw it
  int remoteFrames = 0;
  ibr::Frame exact{ibr::Camera()};  // the last exact frame shown
  ibr::Clock::time_point requested{};
  std::vector<ibr::CameraPose> recorded() const {
    if (worker) return worker->With([](const app::LiveSession& s) { return s.recorded(); });
    return session ? session->recorded() : remotePoses;
  }
  // The worker stops (after the frame under way); the next live draw starts another.
  void stopWorker() {
    worker.reset();
    preview.reset();
    videoPreview.reset();
    last.reset();
  }
};

namespace {

// Live mode's video coding: `ibrac serve --coding video` as it streams (low delay, the warp
// however slowly the camera moves), at libaom's speed 8 so that a frame follows a drag.
app::VideoOptions LiveVideoOptions() {
  app::VideoOptions v;
  v.warpMinDegrees = 0;
  v.lookahead = 0;
  v.speed = 8;
  return v;
}

// A chart view that jumps to the frame clicked.
class TimelineChart : public QChartView {
 public:
  TimelineChart(QChart* chart, std::function<void(int)> jump)
      : QChartView(chart), jump_(std::move(jump)) {
    setRenderHint(QPainter::Antialiasing);
  }

 protected:
  void mousePressEvent(QMouseEvent* e) override {
    if (!chart()->series().isEmpty()) {
      QPointF v = chart()->mapToValue(e->pos(), chart()->series().first());
      jump_(static_cast<int>(std::lround(v.x())));
    }
    QChartView::mousePressEvent(e);
  }

 private:
  std::function<void(int)> jump_;
};

QString Qs(const std::string& s) { return QString::fromStdString(s); }

ibr::Frame Difference(const ibr::Frame& a, const ibr::Frame& b, int gain) {
  ibr::Frame d = a;
  for (size_t i = 0; i < d.PixelCount(); ++i) {
    auto amp = [&](uint8_t x, uint8_t y) {
      return static_cast<uint8_t>(std::min(255, gain * std::abs(int(x) - int(y))));
    };
    d.color[i] = {amp(a.color[i].r, b.color[i].r), amp(a.color[i].g, b.color[i].g),
                  amp(a.color[i].b, b.color[i].b), 255};
  }
  return d;
}

constexpr int kPaneSide = 256;

}  // namespace

// The row under the main view: live mode, its coding, R_M's full render, the difference.
QHBoxLayout* MainWindow::buildToggles() {
  auto* toggles = new QHBoxLayout;
  liveToggle_ = new QCheckBox("Live (L)");
  fullToggle_ = new QCheckBox("Full render R_M");
  diffToggle_ = new QCheckBox("Difference x8");
  liveToggle_->setObjectName("liveToggle");
  fullToggle_->setObjectName("fullToggle");
  diffToggle_->setObjectName("diffToggle");
  liveCoding_ = new QComboBox;
  liveCoding_->setObjectName("liveCoding");
  liveCoding_->addItem("exact", "paper");
  liveCoding_->addItem("compact", "video");
  liveCoding_->setToolTip(
      "live coding: exact (the paper's: lossless I-frames and the residual) or compact (the "
      "video coding as `ibrac serve --coding video` streams it, decoded as a client would)");
  toggles->addWidget(liveToggle_);
  toggles->addWidget(liveCoding_);
  for (auto* t : {fullToggle_, diffToggle_}) toggles->addWidget(t);
  connect(liveToggle_, &QCheckBox::toggled, this, [this](bool on) { setLive(on); });
  connect(liveCoding_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { setLiveCoding(liveCoding_->currentData().toString()); });
  connect(fullToggle_, &QCheckBox::toggled, this, [this] { updateMainImage(); });
  connect(diffToggle_, &QCheckBox::toggled, this, [this] { updateMainImage(); });
  return toggles;
}

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent), liveState_(std::make_unique<LiveState>()) {
  setWindowTitle("ibrac");
  tempDir_ = QDir::temp().filePath(QString("ibrac-gui-%1").arg(QCoreApplication::applicationPid()));
  QDir().mkpath(tempDir_);

  auto* central = new QWidget;
  auto* row = new QHBoxLayout(central);
  auto* left = new QVBoxLayout;
  auto* title = new QLabel("<b>Final image</b> (drag to move the camera: live IBR)");
  left->addWidget(title);
  view_ = new QVTKOpenGLNativeWidget;
  view_->setFixedSize(512, 512);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  view_->setRenderWindow(window);
  vtkNew<vtkRenderer> renderer;
  pass_ = IbrPass::New();
  renderer->SetPass(pass_);
  window->AddRenderer(renderer);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  window->GetInteractor()->SetInteractorStyle(style);
  pass_->SetSource([this](const ibr::CameraPose& pose) { return sourceFrame(pose); });
  // A drag on a volume or a server goes live.
  vtkNew<vtkCallbackCommand> onStart;
  onStart->SetClientData(this);
  onStart->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
    auto* w = static_cast<MainWindow*>(self);
    if (!w->live_ && ((w->study_ && w->study_->hasVolume()) || w->remote_)) w->setLive(true);
  });
  style->AddObserver(vtkCommand::StartInteractionEvent, onStart);
  view_->installEventFilter(this);  // Ctrl+drag: window/level, before VTK sees it
  left->addWidget(view_);
  left->addLayout(buildToggles());
  liveLabel_ = new QLabel("live: off");
  liveLabel_->setObjectName("liveLabel");
  left->addWidget(liveLabel_);
  left->addStretch();
  row->addLayout(left);

  auto* grid = new QGridLayout;
  const char* names[3] = {"Reference (I-frame)", "Extracted (possible hits by rule)",
                          "Residual (Plate 1)"};
  for (int i = 0; i < 3; ++i) {
    auto* box = new QVBoxLayout;
    box->addWidget(new QLabel(QString("<b>%1</b>").arg(names[i])));
    panes_[i] = new QLabel;
    panes_[i]->setFixedSize(kPaneSide, kPaneSide);
    panes_[i]->setStyleSheet("background: black");
    panes_[i]->setObjectName(QString("pane%1").arg(i));
    if (i == 1)
      panes_[i]->setToolTip(
          "Possible hits by the rule that made them: magenta silhouette guard, red unconnected "
          "crossing, yellow behind at the first pixel, orange unseen start, cyan leaves the "
          "image, green the front rule");
    box->addWidget(panes_[i]);
    grid->addLayout(box, i / 2, i % 2);
  }
  row->addLayout(grid);
  setCentralWidget(central);

  buildTimeline();
  buildControls();
  buildMenus();
  statusBar()->showMessage(
      "Open a volume (File > Open volume) or an archive (File > Open archive)");
  QSettings settings;  // organisation and application names set by main()
  restoreGeometry(settings.value("geometry").toByteArray());
  restoreState(settings.value("windowState").toByteArray());
  rebuildRecentMenu();
}

MainWindow::~MainWindow() {
  remote_.reset();  // joins the link's thread before anything it reports to goes away
  pass_->Delete();
  QDir(tempDir_).removeRecursively();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  QSettings settings;  // organisation and application names set by main()
  settings.setValue("geometry", saveGeometry());
  settings.setValue("windowState", saveState());
  QMainWindow::closeEvent(event);
}

QAction* MainWindow::addMenuAction(QMenu* menu, const QString& text, const QKeySequence& key,
                                   std::function<void()> fn) {
  QAction* a = menu->addAction(text);
  a->setShortcut(key);
  connect(a, &QAction::triggered, this, std::move(fn));
  return a;
}

void MainWindow::buildMenus() {
  auto act = [this](QMenu* m, const QString& text, const QKeySequence& key,
                    std::function<void()> fn) {
    return addMenuAction(m, text, key, std::move(fn));
  };
  QMenu* file = menuBar()->addMenu("&File");
  act(file, "Open &volume...", QKeySequence::Open, [this] {
    QString f = QFileDialog::getOpenFileName(
        this, "Open a volume", {},
        "Volumes (*.nii *.nii.gz *.nrrd *.nhdr *.mha *.mhd *.vti);;All files (*)");
    if (!f.isEmpty() && !openVolume(f)) QMessageBox::warning(this, "ibrac", error_);
  });
  act(file, "Open &DICOM folder...", {}, [this] {
    QString d = QFileDialog::getExistingDirectory(this, "Open a DICOM series folder");
    if (d.isEmpty()) return;
    auto choose = [this](const QStringList& items) {
      bool ok = false;
      QString pick = QInputDialog::getItem(
          this, "DICOM series", "This folder holds several series:", items, 0, false, &ok);
      return ok ? static_cast<int>(items.indexOf(pick)) : -1;
    };
    if (!openDicomFolder(d, choose) && !error_.isEmpty())
      QMessageBox::warning(this, "ibrac", error_);
  });
  act(file, "Open &archive...", QKeySequence("Ctrl+Shift+O"), [this] {
    QString f =
        QFileDialog::getOpenFileName(this, "Open an archive", {}, "ibrac archives (*.ibrac)");
    if (!f.isEmpty() && !openArchive(f)) QMessageBox::warning(this, "ibrac", error_);
  });
  act(file, "&Connect to a server...", {}, [this] {
    bool ok = false;
    QString address = QInputDialog::getText(this, "Connect", "Server HOST:PORT", QLineEdit::Normal,
                                            "127.0.0.1:7000", &ok);
    if (!ok) return;
    QString token = QFileDialog::getOpenFileName(this, "The server's token file");
    if (token.isEmpty()) return;
    if (!chooseAndConnect(address, token, [](StudyDialog& d) { return d.exec() == QDialog::Accepted; }))
      QMessageBox::warning(this, "ibrac", error_);
  });
  recentMenu_ = file->addMenu("&Recent");
  file->addSeparator();
  act(file, "&Export archive...", QKeySequence("Ctrl+E"), [this] {
    QStringList kinds{"orbit", "zoom"};
    if (!liveState_->recorded().empty()) kinds << "recorded";
    bool ok = false;
    QString kind =
        QInputDialog::getItem(this, "Export archive", "Camera path", kinds, 0, false, &ok);
    if (!ok) return;
    const QStringList codings{"exact: lossless I-frames and the residual (the paper's coding)",
                              "compact: AV1 with the warp as a reference (lossy, far fewer bytes)"};
    const QString coding =
        QInputDialog::getItem(this, "Export archive", "Coding", codings, 0, false, &ok);
    if (!ok) return;
    QString f = QFileDialog::getSaveFileName(this, "Export archive", "export.ibrac",
                                             "ibrac archives (*.ibrac)");
    if (f.isEmpty()) return;
    QString message;
    if (!exportArchive(f, kind, &message, coding == codings[0] ? "paper" : "video"))
      QMessageBox::warning(this, "ibrac", error_);
    else
      QMessageBox::information(this, "ibrac", message);
  });
  act(file, "Export &video (MP4)...", {}, [this] {
    QString f =
        QFileDialog::getSaveFileName(this, "Export video", "frames.mp4", "MP4 video (*.mp4)");
    if (f.isEmpty()) return;
    QString message;
    if (!exportVideo(f, &message))
      QMessageBox::warning(this, "ibrac", error_);
    else
      QMessageBox::information(this, "ibrac", message);
  });
  file->addSeparator();
  act(file, "&Quit", QKeySequence::Quit, [this] { close(); });
  buildViewMenu();
}

void MainWindow::buildViewMenu() {
  QMenu* view = menuBar()->addMenu("&View");
  addMenuAction(view, "&Play / pause", QKeySequence(Qt::Key_Space),
                [this] { setPlaying(!playTimer_->isActive()); });
  addMenuAction(view, "Step &forward", QKeySequence(Qt::Key_Right),
                [this] { showFrame(current_ + 1); });
  addMenuAction(view, "Step &back", QKeySequence(Qt::Key_Left),
                [this] { showFrame(current_ - 1); });
  addMenuAction(view, "&Live mode", QKeySequence(Qt::Key_L), [this] { setLive(!live_); });
}

void MainWindow::buildTimeline() {
  auto* dock = new QDockWidget("Timeline", this);
  dock->setObjectName("timeline");
  auto* w = new QWidget;
  auto* v = new QVBoxLayout(w);
  auto* bar = new QHBoxLayout;
  auto* back = new QToolButton;
  back->setText("<");
  playButton_ = new QToolButton;
  playButton_->setText("Play");
  auto* fwd = new QToolButton;
  fwd->setText(">");
  slider_ = new QSlider(Qt::Horizontal);
  slider_->setRange(0, 0);
  frameLabel_ = new QLabel("frame -");
  for (QWidget* x : {static_cast<QWidget*>(back), static_cast<QWidget*>(playButton_),
                     static_cast<QWidget*>(fwd)})
    bar->addWidget(x);
  bar->addWidget(slider_, 1);
  bar->addWidget(frameLabel_);
  v->addLayout(bar);
  connect(back, &QToolButton::clicked, this, [this] { showFrame(current_ - 1); });
  connect(fwd, &QToolButton::clicked, this, [this] { showFrame(current_ + 1); });
  connect(playButton_, &QToolButton::clicked, this,
          [this] { setPlaying(!playTimer_->isActive()); });
  connect(slider_, &QSlider::valueChanged, this, [this](int k) {
    if (k != current_) showFrame(k);
  });
  playTimer_ = new QTimer(this);
  playTimer_->setInterval(1000 / 15);
  connect(playTimer_, &QTimer::timeout, this, [this] {
    if (frameCount() > 0) showFrame((current_ + 1) % frameCount());
  });

  auto* chart = new QChart;
  chart->legend()->setAlignment(Qt::AlignRight);
  residualSeries_ = new QLineSeries;
  residualSeries_->setName("residual %");
  bytesSeries_ = new QLineSeries;
  bytesSeries_->setName("KiB");
  psnrSeries_ = new QLineSeries;
  psnrSeries_->setName("PSNR dB");
  axisX_ = new QValueAxis;
  axisX_->setLabelFormat("%d");
  axisX_->setTitleText("frame (click to jump)");
  axisLeft_ = new QValueAxis;
  axisLeft_->setTitleText("residual %");
  axisBytes_ = new QValueAxis;
  axisBytes_->setTitleText("KiB");
  axisRight_ = new QValueAxis;
  axisRight_->setTitleText("PSNR dB");
  chart->addAxis(axisX_, Qt::AlignBottom);
  chart->addAxis(axisLeft_, Qt::AlignLeft);
  chart->addAxis(axisBytes_, Qt::AlignLeft);
  chart->addAxis(axisRight_, Qt::AlignRight);
  for (QLineSeries* s : {residualSeries_, bytesSeries_, psnrSeries_}) {
    chart->addSeries(s);
    s->attachAxis(axisX_);
    s->attachAxis(s == psnrSeries_ ? axisRight_ : s == bytesSeries_ ? axisBytes_ : axisLeft_);
  }
  chart_ = new TimelineChart(chart, [this](int k) { showFrame(k); });
  chart_->setObjectName("timeline");
  chart_->setMinimumHeight(180);
  v->addWidget(chart_);
  dock->setWidget(w);
  addDockWidget(Qt::BottomDockWidgetArea, dock);
}

void MainWindow::buildControls() {
  auto* dock = new QDockWidget("Controls", this);
  dock->setObjectName("controls");
  controls_ = new QWidget;
  auto* form = new QFormLayout(controls_);
  tf_ = new QComboBox;
  for (const auto& n : vol::PresetNames()) tf_->addItem(Qs(n));
  opacity_ = new QDoubleSpinBox;
  opacity_->setRange(0.05, 20);
  opacity_->setSingleStep(0.1);
  opacity_->setValue(1);
  level_ = new QDoubleSpinBox;
  level_->setRange(-1e6, 1e6);
  level_->setDecimals(3);
  level_->setSingleStep(0.01);
  light_ = new QComboBox;
  light_->addItems({"scene", "camera"});
  step_ = new QDoubleSpinBox;
  step_->setRange(0, 10);
  step_->setDecimals(3);
  step_->setSpecialValueText("auto (half a voxel)");
  threshold_ = new QDoubleSpinBox;
  threshold_->setRange(0, 100);
  threshold_->setDecimals(3);
  threshold_->setSpecialValueText("one voxel");
  iframeEvery_ = new QSpinBox;
  iframeEvery_->setObjectName("iframeEvery");
  iframeEvery_->setRange(1, 100000);
  iframeThreshold_ = new QDoubleSpinBox;
  iframeThreshold_->setRange(0, 1);
  iframeThreshold_->setSingleStep(0.05);
  generator_ = new QComboBox;
  generator_->addItems({"orbit", "zoom"});
  frames_ = new QSpinBox;
  frames_->setRange(1, 10000);
  size_ = new QComboBox;
  size_->addItems({"128x128", "256x256", "384x384", "512x512"});
  form->addRow("Transfer function", tf_);
  form->addRow("Opacity scale", opacity_);
  form->addRow("Level shift", level_);
  form->addRow("Light fixed to", light_);
  form->addRow("Ray step mm", step_);
  form->addRow("Concavity threshold mm", threshold_);
  form->addRow("I-frame every", iframeEvery_);
  form->addRow("I-frame above residual", iframeThreshold_);
  form->addRow("Camera path", generator_);
  form->addRow("Frames", frames_);
  form->addRow("Image size", size_);
  form->addRow("Surfaces", surfaceRow());
  form->addRow(surfaceList_);
  auto* apply = new QPushButton("Apply (re-encode)");
  form->addRow(apply);
  connect(apply, &QPushButton::clicked, this, [this] {
    if (!applyControls()) QMessageBox::warning(this, "ibrac", error_);
  });
  app::SceneOptions defaults;
  defaults.frames = 60;
  defaults.size = "512x512";
  loadControls(defaults);
  dock->setWidget(controls_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  buildTransferFunctionEditor();
}

QWidget* MainWindow::surfaceRow() {
  // Shows or hides the study's surfaces (re-encoding), and adds a mesh file to them.
  auto* row = new QWidget;
  auto* h = new QHBoxLayout(row);
  h->setContentsMargins(0, 0, 0, 0);
  surfacesToggle_ = new QCheckBox("shown");
  surfacesToggle_->setObjectName("surfacesToggle");
  surfacesToggle_->setEnabled(false);
  auto* add = new QPushButton("Add mesh...");
  h->addWidget(surfacesToggle_);
  h->addWidget(add);
  surfaceList_ = new QListWidget;
  surfaceList_->setObjectName("surfaceList");
  surfaceList_->setMaximumHeight(120);
  surfaceList_->setToolTip("Check to show; double-click to choose a colour");
  connect(surfaceList_, &QListWidget::itemChanged, this, [this](QListWidgetItem* item) {
    if (!setSurfaceShown(surfaceList_->row(item), item->checkState() == Qt::Checked))
      QMessageBox::warning(this, "ibrac", error_);
  });
  connect(surfaceList_, &QListWidget::itemDoubleClicked, this, [this](QListWidgetItem* item) {
    const QColor c = QColorDialog::getColor(item->foreground().color(), this, item->text());
    if (c.isValid() && !setSurfaceColour(surfaceList_->row(item), c))
      QMessageBox::warning(this, "ibrac", error_);
  });
  connect(surfacesToggle_, &QCheckBox::toggled, this, [this] {
    if (study_ && study_->hasVolume() && !applyControls())
      QMessageBox::warning(this, "ibrac", error_);
  });
  connect(add, &QPushButton::clicked, this, [this] {
    const QString file = QFileDialog::getOpenFileName(this, "Add a surface mesh", {},
                                                      "Meshes (*.stl *.ply *.obj *.vtp *.vtk)");
    if (!file.isEmpty() && !addSurface(file)) QMessageBox::warning(this, "ibrac", error_);
  });
  return row;
}

bool MainWindow::addSurface(const QString& file) {
  const app::SurfaceOptions before = surfaces_;
  // The new mesh comes after the files: the isosurfaces' and labels' indices move up by one.
  const uint32_t at = static_cast<uint32_t>(surfaces_.surfaces.size());
  for (uint32_t& h : surfaces_.hidden) h += h >= at ? 1 : 0;
  std::map<uint32_t, std::array<float, 3>> colours;
  for (const auto& [i, c] : surfaces_.colours) colours[i >= at ? i + 1 : i] = c;
  surfaces_.colours = std::move(colours);
  surfaces_.surfaces.push_back(file.toStdString());
  {
    const QSignalBlocker quiet(surfacesToggle_);
    surfacesToggle_->setEnabled(true);
    surfacesToggle_->setChecked(true);
  }
  if (!study_ || !study_->hasVolume()) return true;  // kept for the next volume
  if (applyControls()) return true;
  surfaces_ = before;  // a bad mesh changes nothing
  return false;
}

bool MainWindow::setSurfaceShown(int index, bool shown) {
  if (!study_ || !study_->hasVolume() || index < 0 ||
      index >= static_cast<int>(study_->scene()->surfaceNames.size())) {
    fail("no such surface");
    return false;
  }
  const app::SurfaceOptions before = surfaces_;
  auto& hidden = surfaces_.hidden;
  hidden.erase(std::remove(hidden.begin(), hidden.end(), static_cast<uint32_t>(index)),
               hidden.end());
  if (!shown) hidden.push_back(static_cast<uint32_t>(index));
  std::sort(hidden.begin(), hidden.end());
  if (applyControls()) return true;
  surfaces_ = before;
  return false;
}

bool MainWindow::setSurfaceColour(int index, const QColor& c) {
  if (!study_ || !study_->hasVolume() || index < 0 ||
      index >= static_cast<int>(study_->scene()->surfaceNames.size()) || !c.isValid()) {
    fail("no such surface");
    return false;
  }
  const app::SurfaceOptions before = surfaces_;
  surfaces_.colours[static_cast<uint32_t>(index)] = {
      static_cast<float>(c.redF()), static_cast<float>(c.greenF()), static_cast<float>(c.blueF())};
  if (applyControls()) return true;
  surfaces_ = before;
  return false;
}

void MainWindow::refreshSurfaceList() {
  const QSignalBlocker quiet(surfaceList_);
  surfaceList_->clear();
  if (!study_ || !study_->scene()) return;
  const app::Scene& scene = *study_->scene();
  const vol::SurfaceTracer* shown = scene.caster->surfaces();
  size_t next = 0;  // the next shown surface in the tracer
  for (size_t i = 0; i < scene.surfaceNames.size(); ++i) {
    auto* item = new QListWidgetItem(Qs(scene.surfaceNames[i]), surfaceList_);
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    const bool hidden = std::count(surfaces_.hidden.begin(), surfaces_.hidden.end(), i) > 0;
    item->setCheckState(hidden ? Qt::Unchecked : Qt::Checked);
    if (!hidden && shown && next < shown->meshes().size()) {
      const auto& rgb = shown->meshes()[next++].colour;
      item->setForeground(QColor::fromRgbF(rgb[0], rgb[1], rgb[2]));
    }
  }
}

void MainWindow::buildTransferFunctionEditor() {
  auto* dock = new QDockWidget("Transfer function", this);
  dock->setObjectName("transferFunction");
  tfEditor_ = new TransferFunctionEditor;
  if (auto preset = vol::PresetTransferFunction(tf_->currentText().toStdString()); preset.ok())
    tfEditor_->setTransferFunction(*preset);
  connect(tf_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    editedTf_.clear();  // a preset chosen: the editor starts from it
    if (auto preset = vol::PresetTransferFunction(name.toStdString()); preset.ok())
      tfEditor_->setTransferFunction(*preset);
  });
  connect(tfEditor_, &TransferFunctionEditor::changed, this, [this] {
    if (!applyTransferFunction()) statusBar()->showMessage("Error: " + error_);
  });
  dock->setWidget(tfEditor_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
  const auto type = event->type();
  if (watched != view_ || (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
                           type != QEvent::MouseButtonRelease))
    return QMainWindow::eventFilter(watched, event);
  auto* mouse = static_cast<QMouseEvent*>(event);
  if (type == QEvent::MouseButtonPress && mouse->button() == Qt::LeftButton &&
      (mouse->modifiers() & Qt::ControlModifier) && study_ && study_->hasVolume()) {
    windowing_ = true;
    windowFrom_ = mouse->pos();
    windowStart_ = std::make_unique<vol::TransferFunction>(tfEditor_->transferFunction());
    return true;
  }
  if (!windowing_) return QMainWindow::eventFilter(watched, event);
  if (type == QEvent::MouseButtonRelease) windowing_ = false;
  const QPoint d = mouse->pos() - windowFrom_;
  const vol::Volume& v = *study_->scene()->volume;
  tfEditor_->setWindowLevel(*windowStart_, std::exp(d.x() / 150.0),
                            (v.maxValue() - v.minValue()) * d.y() / 300.0);
  return true;
}

bool MainWindow::applyTransferFunction() {
  editedTf_ = vol::TransferFunctionToJson(tfEditor_->transferFunction());
  if (!study_ || !study_->hasVolume()) return true;  // kept for the next volume
  setLive(false);                                    // the live worker stops before R_M changes
  if (auto st = study_->Reconfigure(controlsOptions()); !st.ok()) {
    fail(Qs(st.message()));
    return false;
  }
  // The live view shows the change at once (a fresh encoder on the new R_M).
  setLive(true);
  view_->renderWindow()->Render();
  return true;
}

void MainWindow::loadControls(const app::SceneOptions& o) {
  tf_->setCurrentText(Qs(o.tf));
  editedTf_ = o.tfJson;
  if (auto tf = o.tfJson.empty() ? vol::LoadTransferFunction(o.tf) : vol::ParseTransferFunction(o.tfJson);
      tf.ok() && tfEditor_)
    tfEditor_->setTransferFunction(*tf);
  opacity_->setValue(o.opacityScale);
  level_->setValue(o.levelShift);
  light_->setCurrentText(Qs(o.light));
  step_->setValue(o.step);
  threshold_->setValue(o.threshold);
  iframeEvery_->setValue(o.iframeEvery);
  iframeThreshold_->setValue(o.iframeThreshold);
  generator_->setCurrentText(Qs(o.generator));
  frames_->setValue(o.frames);
  if (size_->findText(Qs(o.size)) < 0) size_->addItem(Qs(o.size));
  size_->setCurrentText(Qs(o.size));
  if (!o.surfaces.Empty()) surfaces_ = o.surfaces;
  const QSignalBlocker quiet(surfacesToggle_);
  surfacesToggle_->setEnabled(!surfaces_.Empty());
  surfacesToggle_->setChecked(!o.surfaces.Empty());
}

app::SceneOptions MainWindow::controlsOptions() const {
  app::SceneOptions o = study_ && study_->hasVolume() ? study_->options() : app::SceneOptions{};
  o.tf = tf_->currentText().toStdString();
  o.tfJson = editedTf_;
  o.opacityScale = opacity_->value();
  o.levelShift = level_->value();
  o.light = light_->currentText().toStdString();
  o.step = step_->value();
  o.threshold = threshold_->value();
  o.iframeEvery = iframeEvery_->value();
  o.iframeThreshold = iframeThreshold_->value();
  o.generator = generator_->currentText().toStdString();
  o.frames = frames_->value();
  o.size = size_->currentText().toStdString();
  o.surfaces = surfacesToggle_->isChecked() ? surfaces_ : app::SurfaceOptions{};
  return o;
}

void MainWindow::fail(const QString& message) {
  error_ = message;
  statusBar()->showMessage("Error: " + message);
}

bool MainWindow::openVolume(const QString& path, const app::SceneOptions* options) {
  app::SceneOptions o = options ? *options : controlsOptions();
  o.volume = path.toStdString();
  QApplication::setOverrideCursor(Qt::WaitCursor);
  auto study = Study::OpenVolume(o);
  QApplication::restoreOverrideCursor();
  if (!study.ok()) {
    fail(Qs(study.status().message()));
    return false;
  }
  adopt(std::move(*study), path);
  loadControls(o);
  return encodeStudy();
}

bool MainWindow::openDicomFolder(const QString& folder,
                                 const std::function<int(const QStringList&)>& choose) {
  error_.clear();
  app::SceneOptions o = controlsOptions();
  o.volume = folder.toStdString();
  auto series = app::ReadDicomSeriesList(o.volume);
  if (!series.ok()) {
    fail(Qs(series.status().message()));
    return false;
  }
  if (series->size() > 1) {  // the user picks one
    QStringList items;
    for (const auto& s : *series)
      items << QString("%1  (%2 files)  %3").arg(Qs(s.uid)).arg(s.fileCount).arg(Qs(s.description));
    const int k = choose(items);
    if (k < 0 || k >= items.size()) return false;  // cancelled
    o.series = (*series)[k].uid;
  }
  return openVolume(folder, &o);
}

// A newly opened study replaces whatever was open (a study or a server connection).
void MainWindow::adopt(std::unique_ptr<Study> study, const QString& path) {
  setLive(false);
  remote_.reset();
  study_ = std::move(study);
  currentFinal_.reset();
  addRecent(path);
  if (study_->hasVolume()) {
    const vol::Volume& v = *study_->scene()->volume;
    tfEditor_->setHistogram(vol::Histogram(v, 256), v.minValue(), v.maxValue());
  }
}

bool MainWindow::applyControls() {
  if (!study_ || !study_->hasVolume()) {
    fail("the controls need a volume (File > Open volume)");
    return false;
  }
  setLive(false);
  if (auto st = study_->Reconfigure(controlsOptions()); !st.ok()) {
    fail(Qs(st.message()));
    return false;
  }
  return encodeStudy();
}

bool MainWindow::encodeStudy() {
  refreshSurfaceList();
  QProgressDialog progress("Encoding the sequence (prediction, residual, PSNR against R_M)...",
                           "Cancel", 0, study_->scene()->path.poses.size(), this);
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(300);
  const QString archive = QDir(tempDir_).filePath("sequence.ibrac");
  auto sum = study_->Encode(
      archive.toStdString(),
      [&](size_t done, size_t) {
        progress.setValue(static_cast<int>(done));
        QCoreApplication::processEvents();
        return !progress.wasCanceled();
      },
      true);
  progress.reset();
  if (!sum.ok()) {
    fail(Qs(sum.status().message()));
    return false;
  }
  if (sum->frames == 0) {
    fail("encoding cancelled before the first frame");
    return false;
  }
  showStudy();
  return true;
}

// After a study is loaded or encoded: the view's size, the timeline, the first frame.
void MainWindow::showStudy() {
  view_->setFixedSize(study_->header().width, study_->header().height);
  pass_->SetFrameSize(study_->header().width, study_->header().height);
  slider_->setRange(0, static_cast<int>(frameCount()) - 1);
  refreshChart();
  current_ = -1;
  showFrame(0);
  refreshStatus();
}

bool MainWindow::openArchive(const QString& path) {
  auto study = Study::OpenArchive(path.toStdString());
  if (!study.ok()) {
    fail(Qs(study.status().message()));
    return false;
  }
  adopt(std::move(*study), path);
  showStudy();
  return true;
}

// The connection's options: the address, the token read from its file, TLS when a CA is given.
bool MainWindow::remoteOptions(const QString& address, const QString& tokenFile,
                               const QString& caFile, app::RemoteOptions* ro) {
  auto token = app::ReadToken(tokenFile.toStdString());
  if (!token.ok()) {
    fail(Qs(token.status().message()));
    return false;
  }
  ro->address = address.toStdString();
  ro->token = *token;
  ro->timeoutSeconds = 120;  // a PACS series may be retrieved and loaded first
  if (!caFile.isEmpty()) ro->tls = {true, caFile.toStdString()};
  return true;
}

bool MainWindow::chooseAndConnect(const QString& address, const QString& tokenFile,
                                  const std::function<bool(StudyDialog&)>& choose,
                                  const QString& caFile) {
  app::RemoteOptions ro;
  if (!remoteOptions(address, tokenFile, caFile, &ro)) return false;
  auto studies = app::ListStudies(ro);
  if (!studies.ok()) {
    fail(Qs(studies.status().message()));
    return false;
  }
  StudyDialog dialog(*studies, this);
  std::string series;
  int volume = 0;
  if (!choose(dialog) || !dialog.chosen(&series, &volume)) {
    fail("no series chosen");
    return false;
  }
  return connectTo(address, tokenFile, caFile, std::max(volume, 0), series);
}

bool MainWindow::connectTo(const QString& address, const QString& tokenFile, const QString& caFile,
                           int volume, const std::string& series) {
  app::RemoteOptions ro;
  if (!remoteOptions(address, tokenFile, caFile, &ro)) return false;
  ro.volume = static_cast<uint32_t>(volume);
  ro.series = series;
  auto session = app::RemoteSession::Open(ro);
  if (!session.ok()) {
    fail(Qs(session.status().message()));
    return false;
  }
  setLive(false);
  study_.reset();
  remote_.reset();
  const codec::ArchiveHeader h = (*session)->header();
  const bool tls = (*session)->tls();
  const uint32_t id = (*session)->sessionId();
  remote_ = std::make_unique<RemoteLink>(
      std::move(*session), [this](ibr::StatusOr<app::RemoteSession::Received> got) {
        // On the link's thread: hand the frame to the window's.
        auto shared = std::make_shared<ibr::StatusOr<app::RemoteSession::Received>>(std::move(got));
        QMetaObject::invokeMethod(
            this,
            [this, shared] {
              if (!shared->ok()) {
                fail("the server connection ended: " + Qs(shared->status().message()));
                setLive(false);
                return;
              }
              remoteArrived((*shared)->frame, (*shared)->iframe, (*shared)->bytes,
                            (*shared)->residualPixels);
            },
            Qt::QueuedConnection);
      });
  view_->setFixedSize(h.width, h.height);
  pass_->SetFrameSize(h.width, h.height);
  ibr::OrbitParams op;
  op.frames = 1;
  auto start = ibr::GenerateOrbit(op, h.bounds, h.width, h.height);
  if (start.ok()) {
    vtkRenderer* r = view_->renderWindow()->GetRenderers()->GetFirstRenderer();
    IbrPass::SetCamera(start->poses[0], r->GetActiveCamera());
  }
  slider_->setRange(0, 0);
  refreshChart();
  setLive(true);
  statusBar()->showMessage(QString("connected to %1%2 (session %3): drag to move")
                               .arg(address, tls ? " over TLS" : "", QString::number(id)));
  return true;
}

void MainWindow::setPanes(const ibr::Frame& reference, const ibr::Frame& extracted,
                          const ibr::Frame& residual) {
  const ibr::Frame* shown[3] = {&reference, &extracted, &residual};
  for (int i = 0; i < 3; ++i) {
    paneImages_[i] = FrameToImage(*shown[i]);
    panes_[i]->setPixmap(QPixmap::fromImage(paneImages_[i].scaled(
        kPaneSide, kPaneSide, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
  }
}

int MainWindow::frameCount() const { return study_ ? static_cast<int>(study_->frameCount()) : 0; }

void MainWindow::refreshChart() {
  residualSeries_->clear();
  bytesSeries_->clear();
  psnrSeries_->clear();
  double maxLeft = 1, maxBytes = 1, minP = 1e9, maxP = 0;
  for (int k = 0; k < frameCount(); ++k) {
    const FrameStats& s = study_->stats(k);
    residualSeries_->append(k, s.residualPercent);
    bytesSeries_->append(k, s.bytes / 1024.0);
    maxLeft = std::max(maxLeft, s.residualPercent);
    maxBytes = std::max(maxBytes, s.bytes / 1024.0);
    if (std::isfinite(s.psnr)) {
      psnrSeries_->append(k, s.psnr);
      minP = std::min(minP, s.psnr);
      maxP = std::max(maxP, s.psnr);
    }
  }
  axisX_->setRange(0, std::max(1, frameCount() - 1));
  axisX_->setTickCount(std::clamp(frameCount(), 2, 11));
  axisLeft_->setRange(0, maxLeft * 1.05);
  axisBytes_->setRange(0, maxBytes * 1.05);
  if (maxP > 0)
    axisRight_->setRange(std::floor(minP - 1), std::ceil(maxP + 1));
  else
    axisRight_->setRange(0, 1);
}

void MainWindow::refreshStatus() {
  if (!study_) return;
  statusBar()->showMessage(Qs(study_->Describe()));
}

void MainWindow::showFrame(int k) {
  if (!study_ || frameCount() == 0) return;
  k = std::clamp(k, 0, frameCount() - 1);
  if (live_) setLive(false);
  auto panes = study_->Decode(k);
  if (!panes.ok()) {
    fail(Qs(panes.status().message()));
    return;
  }
  current_ = k;
  setPanes(panes->reference, panes->extracted, panes->residual);
  currentFinal_ = std::make_unique<ibr::Frame>(std::move(panes->final));
  vtkRenderer* r = view_->renderWindow()->GetRenderers()->GetFirstRenderer();
  ibr::CameraPose pose = currentFinal_->camera.pose();
  IbrPass::SetCamera(pose, r->GetActiveCamera());
  {
    QSignalBlocker block(slider_);
    slider_->setValue(k);
  }
  const FrameStats& s = study_->stats(k);
  frameLabel_->setText(
      QString("frame %1/%2  %3  residual %4 %  %5 bytes%6")
          .arg(k)
          .arg(frameCount())
          .arg(s.iframe ? "I" : "P")
          .arg(s.residualPercent, 0, 'f', 2)
          .arg(s.bytes)
          .arg(std::isfinite(s.psnr) ? QString("  PSNR %1 dB").arg(s.psnr, 0, 'f', 2) : QString()));
  updateMainImage();
}

// The final image, or R_M's full render, or their difference: what the main view draws.
void MainWindow::updateMainImage() {
  if (!study_ || live_ || !currentFinal_) {
    view_->renderWindow()->Render();
    return;
  }
  ibr::Frame image = *currentFinal_;
  if ((fullToggle_->isChecked() || diffToggle_->isChecked()) && study_->hasVolume()) {
    auto full = study_->FullRender(current_);
    if (full.ok())
      image = diffToggle_->isChecked() ? Difference(image, *full, 8) : std::move(*full);
  }
  shown_ = std::make_unique<ibr::Frame>(std::move(image));
  shownChanged_ = true;
  view_->renderWindow()->Render();
}

const ibr::Frame* MainWindow::sourceFrame(const ibr::CameraPose& pose) {
  if (live_ && remote_) return remoteFrame(pose);
  if (live_ && study_ && study_->hasVolume()) return liveFrame(pose);
  if (shownChanged_) {  // otherwise a redraw: the image uploaded last stands
    shownChanged_ = false;
    return shown_.get();
  }
  return nullptr;
}

// The newest pose goes to the worker; the frame it finished last is drawn (the worker asks for a
// draw when one is done), so the window never waits on the encoder; until then a pose that moved
// shows its preview (codec::StreamDecoder::Preview: R_I from the newest I-frame).
const ibr::Frame* MainWindow::liveFrame(const ibr::CameraPose& pose) {
  LiveState& L = *liveState_;
  if (livePaused_) return nullptr;  // an export uses the scene: the image stands
  if (!L.session) {
    std::optional<app::VideoOptions> video;
    if (L.video) video = LiveVideoOptions();
    L.session = std::make_unique<app::LiveSession>(*study_->scene(), video);
  }
  if (!L.worker)
    L.worker = std::make_unique<app::LiveWorker>(
        *L.session, study_->scene()->caster->background(), [this] {
          QMetaObject::invokeMethod(
              this, [this] { view_->renderWindow()->Render(); }, Qt::QueuedConnection);
        });
  if (!L.preview) L.preview.emplace(study_->scene()->Header());
  const bool moved = !L.last || !(*L.last == pose);
  if (moved) {
    L.last = pose;
    L.worker->Request(pose);
  }
  if (std::optional<app::LiveWorker::Shown> shown = L.worker->Take()) {
    if (!shown->error.empty()) {
      statusBar()->showMessage("live: " + QString::fromStdString(shown->error));
      return nullptr;
    }
    if (shown->iframe) L.preview->AddIFrame(shown->iframeId, *shown->iframe);
    L.preview->SetShown(shown->final);
    if (shown->previewer) L.videoPreview = std::move(shown->previewer);
    // A frame of a pose the user has already left stays unseen (as a server's exact frame
    // does): the newer pose's preview is shown and its own frame follows.
    if (shown->pose == *L.last) {
      showLiveCounters(*shown);
      L.image = std::move(shown->final);
      return &L.image;
    }
  }
  // The pose's frame is not done: a pose that moved shows its preview at once.
  auto camera = ibr::Camera::FromPose(pose);
  if (!moved || !camera.ok()) return nullptr;  // the image stands
  const int step = codec::PreviewStep(camera->width(), camera->height());
  auto preview =
      !L.video ? L.preview->Preview(*camera, step)
      : L.videoPreview
          ? L.videoPreview->Preview(*camera, step)
          : ibr::StatusOr<ibr::Frame>(ibr::Status(ibr::StatusCode::kNotFound, "no frame yet"));
  if (!preview.ok()) return nullptr;  // before the first I-frame
  L.image = std::move(*preview);
  return &L.image;
}

// The panes and the line under the view follow the live frame shown.
void MainWindow::showLiveCounters(const app::LiveWorker::Shown& shown) {
  if (liveState_->video) {  // no residual: the panes keep what they showed
    liveLabel_->setText(QString("live (compact): %1 frames/s, %2 bytes this frame, %3 anchors in "
                                "%4 frames")
                            .arg(shown.framesPerSecond, 0, 'f', 1)
                            .arg(shown.bytes)
                            .arg(shown.iframes)
                            .arg(shown.count));
    return;
  }
  if (shown.reference) setPanes(*shown.reference, shown.extracted, shown.residual);
  liveLabel_->setText(QString("live: %1 frames/s, residual %2 %, %3 I-frames in %4 frames")
                          .arg(shown.framesPerSecond, 0, 'f', 1)
                          .arg(shown.residualPercent, 0, 'f', 1)
                          .arg(shown.iframes)
                          .arg(shown.count));
}

void MainWindow::setLiveCoding(const QString& coding) {
  const bool video = coding == "video";
  {
    QSignalBlocker b(liveCoding_);
    liveCoding_->setCurrentIndex(video ? 1 : 0);
  }
  if (video == liveState_->video) return;
  const bool wasLive = live_;
  setLive(false);  // the worker stops before the session changes
  liveState_->video = video;
  liveState_->session.reset();  // the next live frame begins a session in this coding
  if (wasLive) setLive(true);
}

bool MainWindow::waitForLive(int timeoutMs) {
  const ibr::Clock::time_point start = ibr::Clock::now();
  while (liveState_->worker && !liveState_->worker->idle()) {
    if (ibr::MsSince(start) > timeoutMs) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    QThread::msleep(1);
  }
  return true;
}

const ibr::Frame* MainWindow::remoteFrame(const ibr::CameraPose& pose) {
  LiveState& L = *liveState_;
  if (L.exactPending) {  // the exact frame of the pose shown has arrived
    L.exactPending = false;
    return &L.image;
  }
  if (L.last && *L.last == pose) return nullptr;
  auto cam = ibr::Camera::FromPose(pose);
  if (!cam.ok()) return nullptr;
  L.last = pose;
  L.remotePoses.push_back(pose);
  L.requested = ibr::Clock::now();
  remote_->Request(pose);
  // At once, before any byte comes back: R_I from the newest cached I-frame (a coarse pass on
  // large frames, codec::PreviewStep; the exact frame follows).
  auto preview = remote_->Preview(*cam, codec::PreviewStep(cam->width(), cam->height()));
  if (!preview.ok()) return nullptr;  // before the first I-frame: nothing to show yet
  L.image = std::move(*preview);
  return &L.image;
}

void MainWindow::remoteArrived(const ibr::Frame& frame, bool iframe, size_t bytes,
                               uint32_t residualPixels) {
  LiveState& L = *liveState_;
  ++L.remoteFrames;
  if (iframe) ++L.iframes;
  const double residual = 100.0 * residualPixels / static_cast<double>(frame.PixelCount());
  const double ms = ibr::MsSince(L.requested);
  liveLabel_->setText(
      QString(
          "remote: %1 frames, last %2 %3 bytes, residual %4 %, %5 I-frames; %6 ms pose to exact")
          .arg(L.remoteFrames)
          .arg(iframe ? "I" : "P")
          .arg(bytes)
          .arg(residual, 0, 'f', 1)
          .arg(L.iframes)
          .arg(ms, 0, 'f', 0));
  // An exact frame of a pose the user has already left stays unseen: its newer pose's preview
  // is on screen and that pose's own exact frame follows.
  if (!L.last || !(frame.camera.pose() == *L.last)) return;
  L.image = frame;
  L.exact = frame;
  L.exactPending = true;
  view_->renderWindow()->Render();
}

int MainWindow::remoteFramesReceived() const { return liveState_->remoteFrames; }
QImage MainWindow::lastRemoteImage() const { return FrameToImage(liveState_->exact); }

void MainWindow::setLive(bool on) {
  if (on && !((study_ && study_->hasVolume()) || remote_)) {
    on = false;
    statusBar()->showMessage(
        "live mode needs a volume or a server (an archive alone holds only its frames)");
  }
  if (on == live_) {
    QSignalBlocker b(liveToggle_);
    liveToggle_->setChecked(on);
    return;
  }
  live_ = on;
  {
    QSignalBlocker b(liveToggle_);
    liveToggle_->setChecked(on);
  }
  if (on) {
    setPlaying(false);
    liveState_->last.reset();
    if (liveState_->session && study_ && study_->hasVolume())
      liveState_->session->Restart(*study_->scene());  // its next frame is an I-frame
    liveLabel_->setText("live: drag to rotate, wheel or right-drag to zoom, middle-drag to pan");
  } else {
    liveState_->stopWorker();
    liveLabel_->setText(
        QString("live: off (%1 live frames recorded)").arg(liveState_->recorded().size()));
    shownChanged_ = shown_ != nullptr;  // back to the timeline's frame
  }
  view_->renderWindow()->Render();
}

void MainWindow::setPlaying(bool on) {
  if (on && frameCount() > 1) {
    if (live_) setLive(false);
    playTimer_->start();
    playButton_->setText("Pause");
  } else {
    playTimer_->stop();
    playButton_->setText("Play");
  }
}

std::vector<ibr::EncodedFrame> MainWindow::liveFrames() const {
  const LiveState& L = *liveState_;
  if (L.worker) return L.worker->With([](const app::LiveSession& s) { return s.frames(); });
  return L.session ? L.session->frames() : std::vector<ibr::EncodedFrame>{};
}

std::optional<ibr::Frame> MainWindow::lastLiveVideoFrame() const {
  const LiveState& L = *liveState_;
  auto last = [](const app::LiveSession& s) -> std::optional<ibr::Frame> {
    if (const app::LiveSession::VideoShown* v = s.lastVideo()) return v->encoded.finalImage;
    return std::nullopt;
  };
  if (L.worker) return L.worker->With(last);
  return L.session ? last(*L.session) : std::nullopt;
}

QImage MainWindow::mainViewPixels() {
  vtkRenderWindow* w = view_->renderWindow();
  w->Render();
  const int* size = w->GetSize();
  vtkNew<vtkUnsignedCharArray> data;
  w->GetPixelData(0, 0, size[0] - 1, size[1] - 1, 0, data);
  // In frame pixels: one sample per frame pixel when the screen has more (HiDPI).
  const int s = pass_->scale(), iw = size[0] / s, ih = size[1] / s;
  QImage img(iw, ih, QImage::Format_RGB888);
  for (int y = 0; y < ih; ++y)
    for (int x = 0; x < iw; ++x) {
      const unsigned char* p =
          data->GetPointer((static_cast<vtkIdType>(size[1] - 1 - y * s) * size[0] + x * s) * 3);
      img.setPixel(x, y, qRgb(p[0], p[1], p[2]));
    }
  return img;
}

// The export's path: a generated one of `kind`, or the recorded interaction (written beside the
// archive as FILE.path.json and read back, so `ibrac encode --path` reproduces it). `o` names it.
ibr::StatusOr<ibr::CameraPath> MainWindow::exportPath(const QString& file, const QString& kind,
                                                      app::SceneOptions* o) {
  const auto bounds = study_->scene()->volume->geometry().WorldBounds();
  if (kind != "recorded") {
    o->path.clear();
    o->generator = kind.toStdString();
    return app::MakePath(*o, bounds);
  }
  ibr::CameraPath recorded;
  recorded.poses = liveState_->recorded();
  if (recorded.poses.empty())
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "nothing recorded yet: drag in the main view first");
  const std::string pathFile = file.toStdString() + ".path.json";
  if (auto st = app::WriteTextReplacing(pathFile, ibr::CameraPathToJson(recorded)); !st.ok())
    return st;
  o->path = pathFile;
  return app::MakePath(*o, bounds);
}

ibr::StatusOr<std::pair<size_t, uint64_t>> MainWindow::encodeExport(const app::SceneOptions& o,
                                                                    const ibr::CameraPath& path,
                                                                    const QString& file,
                                                                    const QString& coding,
                                                                    bool* cancelled) {
  app::Scene& scene = *study_->scene();
  QProgressDialog progress("Exporting " + file, "Cancel", 0, static_cast<int>(path.poses.size()),
                           this);
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(300);
  auto going = [&](size_t done) {  // shows the progress; false once cancelled
    progress.setValue(static_cast<int>(done));
    QCoreApplication::processEvents();
    if (cancelAfter_ >= 0 && static_cast<int>(done) >= cancelAfter_) progress.cancel();
    return !progress.wasCanceled();
  };
  if (coding == "video") {
    auto sum = app::EncodeVideoArchive(
        scene, o, app::VideoOptions{}, file.toStdString(),
        [&](size_t i, size_t, const codec::EncodedVideoFrame&, double) { return going(i + 1); },
        &path);
    if (!sum.ok()) return sum.status();
    *cancelled = sum->cancelled;
    return std::make_pair(sum->frames, sum->bytes);
  }
  auto sum = app::EncodeArchive(
      scene, o, file.toStdString(), codec::kDefaultResidualCoder,
      [&](const app::EncodeProgress& p, const ibr::EncodedFrame&) { return going(p.done); }, &path);
  if (!sum.ok()) return sum.status();
  *cancelled = sum->cancelled;
  return std::make_pair(sum->frames, sum->bytes);
}

bool MainWindow::exportArchive(const QString& file, const QString& kind, QString* message,
                               const QString& coding) {
  if (!study_ || !study_->hasVolume()) {
    fail("exporting an archive needs the volume (File > Open volume)");
    return false;
  }
  if (coding != "paper" && coding != "video") {
    fail("the export's coding must be paper or video");
    return false;
  }
  // The export uses the scene's R_M: the live worker stops until it is done.
  liveState_->stopWorker();
  livePaused_ = true;
  struct Resume {
    bool* paused;
    ~Resume() { *paused = false; }
  } resume{&livePaused_};
  app::SceneOptions o = study_->options();
  if (!o.tfJson.empty()) {  // an edited function, kept so `ibrac encode --tf FILE.tf.json` agrees
    if (auto st = app::WriteTextReplacing(file.toStdString() + ".tf.json", o.tfJson); !st.ok()) {
      fail(Qs(st.message()));
      return false;
    }
  }
  auto made = exportPath(file, kind, &o);
  if (!made.ok()) {
    fail(Qs(made.status().message()));
    return false;
  }
  const ibr::CameraPath path = std::move(*made);
  bool cancelled = false;
  auto sum = encodeExport(o, path, file, coding, &cancelled);
  if (!sum.ok()) {
    fail(Qs(sum.status().message()));
    return false;
  }
  const auto [frames, bytes] = *sum;
  if (cancelled && frames == 0)
    *message = "cancelled before the first frame: no archive was written";
  else if (cancelled)
    *message =
        QString(
            "cancelled after %1 of %2 frames: %3 is a valid archive of those %1 frames (%4 bytes)")
            .arg(frames)
            .arg(path.poses.size())
            .arg(file)
            .arg(bytes);
  else
    *message = QString("wrote %1: %2 frames, %3 bytes").arg(file).arg(frames).arg(bytes);
  statusBar()->showMessage(*message);
  return true;
}

bool MainWindow::exportVideo(const QString& file, QString* message) {
  if (!study_ || frameCount() == 0) {
    fail("nothing to export: open a volume or an archive first");
    return false;
  }
  auto writer =
      app::Mp4Writer::Create(file.toStdString(), study_->header().width, study_->header().height);
  if (!writer.ok()) {
    fail(Qs(writer.status().message()));
    return false;
  }
  QProgressDialog progress("Exporting " + file, "Cancel", 0, frameCount(), this);
  progress.setWindowModality(Qt::WindowModal);
  progress.setMinimumDuration(300);
  for (int k = 0; k < frameCount(); ++k) {
    auto panes = study_->Decode(k);
    if (!panes.ok()) {
      fail(Qs(panes.status().message()));
      return false;
    }
    if (auto s = (*writer)->Add(panes->final); !s.ok()) {
      fail(Qs(s.message()));
      return false;
    }
    progress.setValue(k + 1);
    QCoreApplication::processEvents();
    if (progress.wasCanceled()) {
      *message = "cancelled: no video was written";
      return true;  // the writer removes its partial file
    }
  }
  if (auto s = (*writer)->Finish(); !s.ok()) {
    fail(Qs(s.message()));
    return false;
  }
  *message = QString("wrote %1: %2 frames of H.264").arg(file).arg(frameCount());
  statusBar()->showMessage(*message);
  return true;
}

void MainWindow::addRecent(const QString& path) {
  QSettings settings;  // organisation and application names set by main()
  QStringList recent = settings.value("recentFiles").toStringList();
  const QString abs = QFileInfo(path).absoluteFilePath();
  recent.removeAll(abs);
  recent.prepend(abs);
  while (recent.size() > 8) recent.removeLast();
  settings.setValue("recentFiles", recent);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  QSettings settings;  // organisation and application names set by main()
  for (const QString& f : settings.value("recentFiles").toStringList()) {
    recentMenu_->addAction(f, this, [this, f] {
      const bool ok = codec::IsArchiveFile(f.toStdString()) ? openArchive(f) : openVolume(f);
      if (!ok) QMessageBox::warning(this, "ibrac", error_);
    });
  }
  recentMenu_->setEnabled(!recentMenu_->isEmpty());
}

}  // namespace ui
