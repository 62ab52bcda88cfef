// ibrac-gui: the viewer. `ibrac-gui [FILE] [--screenshot OUT.png]`: FILE is a volume, a DICOM
// folder or an .ibrac archive; --screenshot opens it, saves the window and quits (how the
// README's picture is taken, by ctest gui_screenshot_sample_head).
#include <QVTKOpenGLNativeWidget.h>
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>
#include <cstdio>

#include "app/output/file_output.h"
#include "app/output/heap.h"
#include "app/pipeline/archive_encode.h"
#include "app/pipeline/scene_setup.h"
#include "codec/archive.h"
#include "ui/main_window.h"
#include "volume/reader_process.h"

int main(int argc, char** argv) {
  // A volume is read in a child process of this program (before Qt starts in that child).
  if (auto child = vol::RunVolumeReaderChild(argc, argv)) return *child;
  app::ReportFileSizeLimitAsError();
  app::KeepFrameBuffersInTheHeap();
  app::ReadVolumesInChildProcess(vol::ReaderProgram());
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication application(argc, argv);
  QCoreApplication::setOrganizationName("ibrac");
  QCoreApplication::setApplicationName("ibrac-gui");
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "ibrac: image-based rendering acceleration and compression of volumes");
  parser.addHelpOption();
  parser.addPositionalArgument("file", "a volume file, a DICOM folder or an .ibrac archive");
  QCommandLineOption screenshot("screenshot", "open FILE, save the window as a PNG here and quit",
                                "png");
  QCommandLineOption frames("frames", "frames of the generated orbit (volumes)", "n", "60");
  QCommandLineOption size("size", "image size WxH (volumes)", "WxH", "512x512");
  QCommandLineOption tf("tf", "transfer function preset or JSON file (volumes)", "tf", "mr-skin");
  QCommandLineOption frame("frame", "show this frame first", "k", "0");
  QCommandLineOption surface(
      "surface", "a mesh with the volume, FILE[:colour[@opacity]] (repeatable)", "mesh");
  QCommandLineOption isosurface("isosurface", "an isosurface of the volume (repeatable)", "value");
  QCommandLineOption labels("labels", "a label map: one surface per label", "file");
  parser.addOptions({screenshot, frames, size, tf, frame, surface, isosurface, labels});
  parser.process(application);
  ui::MainWindow window;
  window.show();
  const QStringList files = parser.positionalArguments();
  if (!files.isEmpty()) {
    const QString file = files.first();
    bool ok = false;
    if (codec::IsArchiveFile(file.toStdString())) {
      ok = window.openArchive(file);
    } else {
      app::SceneOptions o;
      o.frames = parser.value(frames).toInt();
      o.size = parser.value(size).toStdString();
      o.tf = parser.value(tf).toStdString();
      for (const QString& m : parser.values(surface))
        o.surfaces.surfaces.push_back(m.toStdString());
      for (const QString& v : parser.values(isosurface))
        o.surfaces.isosurfaces.push_back(v.toDouble());
      o.surfaces.labels = parser.value(labels).toStdString();
      ok = window.openVolume(file, &o);
    }
    if (!ok) {
      std::fprintf(stderr, "ibrac-gui: %s\n", window.error().toStdString().c_str());
      if (parser.isSet(screenshot)) return 1;
    }
  }
  if (window.frameCount() > 0) window.showFrame(parser.value(frame).toInt());
  if (parser.isSet(screenshot)) {
    for (int i = 0; i < 5; ++i) QApplication::processEvents();
    if (!window.grab().save(parser.value(screenshot))) {
      std::fprintf(stderr, "ibrac-gui: cannot write %s\n",
                   parser.value(screenshot).toStdString().c_str());
      return 1;
    }
    return 0;
  }
  return application.exec();
}
