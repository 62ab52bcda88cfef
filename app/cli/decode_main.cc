// ibrac-decode: the client-side decoder. Links ibr, codec and libpng only.
#include "app/cli/decode_command.h"
#include "app/output/file_output.h"

int main(int argc, char** argv) {
  app::ReportFileSizeLimitAsError();
  return app::RunDecodeMain(argc, argv);
}
