// ibrac: the command line. All logic lives in app/commands.cc.
#include "app/commands.h"

int main(int argc, char** argv) { return app::RunIbrac(argc, argv); }
