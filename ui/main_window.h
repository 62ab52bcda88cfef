// The ibrac GUI's window: the main view (a VTK render window drawn by IbrPass), the reference,
// extracted and residual panes, the timeline with its per-frame chart, the controls, export.
// Heavy headers (VTK, the volume code) stay in main_window.cc.
#pragma once

#include <QImage>
#include <QMainWindow>
#include <QString>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "app/pipeline/live_worker.h"
#include "app/pipeline/scene_setup.h"
#include "ibr/encoder.h"

class QCheckBox;
class QHBoxLayout;
class QListWidget;
class QColor;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QAction;
class QKeySequence;
class QMenu;
class QSlider;
class QSpinBox;
class QTimer;
class QToolButton;
class QVTKOpenGLNativeWidget;

namespace vol {
struct TransferFunction;
}  // namespace vol
namespace app {
struct RemoteOptions;
}  // namespace app

namespace QtCharts {
class QChartView;
class QLineSeries;
class QValueAxis;
}  // namespace QtCharts

namespace ui {

class IbrPass;
class RemoteLink;
class Study;
struct LiveState;
class StudyDialog;
class TransferFunctionEditor;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // What the menus do, callable by tests. Each returns false with the reason in `error()`
  // (also shown in the status line and, from the menus, a message box).
  // Adds a mesh file to the study's surfaces and re-encodes; false (nothing changed) on a bad mesh.
  bool addSurface(const QString& file);
  // Shows or hides one surface of the study, or gives it a colour (by its row in the list);
  // both re-encode. False (nothing changed) when the study has no such surface.
  bool setSurfaceShown(int index, bool shown);
  bool setSurfaceColour(int index, const QColor& colour);
  bool openVolume(const QString& path, const app::SceneOptions* options = nullptr);
  bool openArchive(const QString& path);
  // A DICOM folder; with several series `choose` gets their descriptions and returns the index
  // of the one to open (< 0: cancel).
  bool openDicomFolder(const QString& folder, const std::function<int(const QStringList&)>& choose);
  // `series` not empty: that DICOM series of the server's PACS (protocol 3), else `volume`.
  bool connectTo(const QString& address, const QString& tokenFile, const QString& caFile = {},
                 int volume = 0, const std::string& series = {});
  // The connect dialog's choice: the server's study list, then the series the user picks.
  bool chooseAndConnect(const QString& address, const QString& tokenFile,
                        const std::function<bool(StudyDialog&)>& choose,
                        const QString& caFile = {});
  // kind: "orbit", "zoom" or "recorded" (the live interaction so far). coding: "paper" (exact:
  // lossless I-frames and the residual, format v1) or "video" (AV1 with the warp as a reference,
  // lossy, format v2: `ibrac encode --coding video`). `message` says what was written, also when
  // cancelled.
  bool exportArchive(const QString& file, const QString& kind, QString* message,
                     const QString& coding = "paper");
  bool exportVideo(const QString& file, QString* message);
  // Re-encodes the sequence with the controls' settings.
  bool applyControls();
  // The transfer-function editor (a dock): its edits re-render the live view at once; Apply
  // re-encodes the sequence with them; exports keep them (FILE.tf.json beside the archive).
  TransferFunctionEditor* transferFunctionEditor() const { return tfEditor_; }
  bool applyTransferFunction();

 protected:
  // Ctrl+drag on the main view: window/level of the transfer function (right widens the window,
  // down raises the level), re-rendered as the mouse moves.
  bool eventFilter(QObject* watched, QEvent* event) override;

 public:

  void showFrame(int k);
  int currentFrame() const { return current_; }
  int frameCount() const;
  void setLive(bool on);
  bool live() const { return live_; }
  // Live mode's coding: "paper" (exact, the default) or "video" (compact: as `ibrac serve
  // --coding video` streams it). A change restarts live mode's session.
  void setLiveCoding(const QString& coding);
  void setPlaying(bool on);

  // For tests: the images the panes show now (0 reference, 1 extracted, 2 residual), the main
  // view's pixels as drawn (read back from the render window), and the newest live frames (32).
  QImage paneImage(int pane) const { return paneImages_[pane]; }
  QImage mainViewPixels();
  QVTKOpenGLNativeWidget* mainView() const { return view_; }
  std::vector<ibr::EncodedFrame> liveFrames() const;
  // The video coding's newest live frame as the client decoded it (none in the paper's coding).
  std::optional<ibr::Frame> lastLiveVideoFrame() const;
  // Processes events until the live worker has drawn the newest pose's frame (false after
  // `timeoutMs`); at once when live mode is off.
  bool waitForLive(int timeoutMs = 20000);
  Study* study() const { return study_.get(); }
  QString error() const { return error_; }
  // Remote: frames received, and the last exact frame shown (not a preview).
  int remoteFramesReceived() const;
  QImage lastRemoteImage() const;
  // Cancels the next export after this many frames (tests); < 0: never.
  void setCancelExportAfter(int frames) { cancelAfter_ = frames; }

 private:
  void buildMenus();
  void buildViewMenu();
  QAction* addMenuAction(QMenu* menu, const QString& text, const QKeySequence& key,
                         std::function<void()> fn);
  void buildControls();
  QHBoxLayout* buildToggles();
  void buildTransferFunctionEditor();
  bool remoteOptions(const QString& address, const QString& tokenFile, const QString& caFile,
                     app::RemoteOptions* options);
  void buildTimeline();
  void loadControls(const app::SceneOptions& o);
  QWidget* surfaceRow();
  void refreshSurfaceList();  // the list from the study's surfaces and surfaces_
  app::SceneOptions controlsOptions() const;
  bool encodeStudy();
  void showStudy();
  void adopt(std::unique_ptr<Study> study, const QString& path);
  void refreshChart();
  void refreshStatus();
  void fail(const QString& message);
  void addRecent(const QString& path);
  void rebuildRecentMenu();
  // Encodes `path` into `file` with the coding, the progress dialog following; frames and bytes
  // written (also when cancelled).
  ibr::StatusOr<std::pair<size_t, uint64_t>> encodeExport(const app::SceneOptions& o,
                                                          const ibr::CameraPath& path,
                                                          const QString& file,
                                                          const QString& coding, bool* cancelled);
  ibr::StatusOr<ibr::CameraPath> exportPath(const QString& file, const QString& kind,
                                            app::SceneOptions* o);
  const ibr::Frame* sourceFrame(const ibr::CameraPose& pose);
  const ibr::Frame* liveFrame(const ibr::CameraPose& pose);
  void showLiveCounters(const app::LiveWorker::Shown& shown);
  const ibr::Frame* remoteFrame(const ibr::CameraPose& pose);
  void remoteArrived(const ibr::Frame& frame, bool iframe, size_t bytes, uint32_t residualPixels);
  void updateMainImage();
  void setPanes(const ibr::Frame& reference, const ibr::Frame& extracted,
                const ibr::Frame& residual);
  void closeEvent(QCloseEvent* event) override;

  std::unique_ptr<Study> study_;
  std::unique_ptr<RemoteLink> remote_;
  std::unique_ptr<LiveState> liveState_;
  QString tempDir_;
  QString error_;
  int current_ = 0;
  bool live_ = false;
  bool livePaused_ = false;  // an export is using the scene: no live frames meanwhile
  int cancelAfter_ = -1;

  QVTKOpenGLNativeWidget* view_ = nullptr;
  IbrPass* pass_ = nullptr;
  std::unique_ptr<ibr::Frame> currentFinal_;  // the timeline frame's final image, decoded once
  std::unique_ptr<ibr::Frame> shown_;         // what the main view draws (final, R_M or difference)
  bool shownChanged_ = false;
  QLabel* panes_[3] = {};
  QImage paneImages_[3];
  QLabel* liveLabel_ = nullptr;
  QCheckBox* fullToggle_ = nullptr;
  QCheckBox* diffToggle_ = nullptr;
  QCheckBox* liveToggle_ = nullptr;
  QComboBox* liveCoding_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* frameLabel_ = nullptr;
  QToolButton* playButton_ = nullptr;
  QTimer* playTimer_ = nullptr;
  QtCharts::QChartView* chart_ = nullptr;
  QtCharts::QLineSeries* residualSeries_ = nullptr;
  QtCharts::QLineSeries* bytesSeries_ = nullptr;
  QtCharts::QLineSeries* psnrSeries_ = nullptr;
  QtCharts::QValueAxis* axisX_ = nullptr;
  QtCharts::QValueAxis* axisLeft_ = nullptr;
  QtCharts::QValueAxis* axisRight_ = nullptr;
  QtCharts::QValueAxis* axisBytes_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  // Controls.
  QComboBox* tf_ = nullptr;
  TransferFunctionEditor* tfEditor_ = nullptr;
  std::string editedTf_;  // the editor's function as JSON; empty: the preset as it is
  bool windowing_ = false;  // a Ctrl+drag on the view is under way
  QPoint windowFrom_;
  std::unique_ptr<vol::TransferFunction> windowStart_;
  QDoubleSpinBox* opacity_ = nullptr;
  // The study's surfaces (docs/surfaces.md), kept while the toggle hides them.
  QCheckBox* surfacesToggle_ = nullptr;
  QListWidget* surfaceList_ = nullptr;  // one checkable row per surface; double-click: colour
  app::SurfaceOptions surfaces_;
  QDoubleSpinBox* level_ = nullptr;
  QComboBox* light_ = nullptr;
  QDoubleSpinBox* step_ = nullptr;
  QDoubleSpinBox* threshold_ = nullptr;
  QSpinBox* iframeEvery_ = nullptr;
  QDoubleSpinBox* iframeThreshold_ = nullptr;
  QComboBox* generator_ = nullptr;
  QSpinBox* frames_ = nullptr;
  QComboBox* size_ = nullptr;
  QWidget* controls_ = nullptr;
};

}  // namespace ui
