// ibrac: the command line. All logic lives in app/cli/commands.cc.
#include "app/cli/commands.h"
#include "app/output/file_output.h"
#include "app/output/heap.h"
#include "app/pipeline/scene_setup.h"
#include "volume/reader_process.h"

int main(int argc, char** argv) {
  if (auto child = vol::RunVolumeReaderChild(argc, argv)) return *child;
  app::ReportFileSizeLimitAsError();
  app::KeepFrameBuffersInTheHeap();
  app::ReadVolumesInChildProcess(vol::ReaderProgram());
  return app::RunIbrac(argc, argv);
}
