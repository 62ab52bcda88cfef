// LeakSanitizer suppressions compiled into the test binaries under IBRAC_SANITIZE: third-party
// readers (ITK's NRRD, MetaImage and NIfTI code, GDCM) leak on their error paths; ours must not.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libITKNrrdIO\nleak:libITKMetaIO\nleak:libITKniftiio\nleak:libgdcm\n";
}
