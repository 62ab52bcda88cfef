// ibrac: the command line. All logic lives in app/commands.cc.
#include "app/commands.h"
#include "app/file_output.h"
#include "app/scene_setup.h"
#include "volume/reader_process.h"

int main(int argc, char** argv) {
  if (auto child = vol::RunVolumeReaderChild(argc, argv)) return *child;
  app::ReportFileSizeLimitAsError();
  app::ReadVolumesInChildProcess(vol::ThisProgram());
  return app::RunIbrac(argc, argv);
}
