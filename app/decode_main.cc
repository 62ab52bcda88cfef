// ibrac-decode: the client-side decoder. Links ibr, codec and libpng only.
#include "app/decode_command.h"

int main(int argc, char** argv) { return app::RunDecodeMain(argc, argv); }
