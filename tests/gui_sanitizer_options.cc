// Sanitizer defaults compiled into the GUI binaries under IBRAC_SANITIZE: leak checking off. Qt's
// D-Bus connection is never freed and the blocks hanging off it have no frame a suppression can
// name; address and undefined-behaviour checks stay on.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
