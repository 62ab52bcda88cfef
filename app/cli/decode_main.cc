// ibrac-decode: the client-side decoder. Links ibr, codec and libpng only.
#include "app/cli/decode_command.h"
#include "app/output/file_output.h"
#include "app/output/heap.h"

int main(int argc, char** argv) {
  app::ReportFileSizeLimitAsError();
  app::KeepFrameBuffersInTheHeap();
  return app::RunDecodeMain(argc, argv);
}
