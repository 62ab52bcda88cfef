// `ibrac phantom`: a synthetic volume, written as a file or a DICOM series.
#include "app/cli/command_line.h"

#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "ibr/stopwatch.h"
#include "volume/phantom.h"
#include "volume/volume_io.h"

namespace app {

namespace fs = std::filesystem;
using ibr::Clock;

namespace {

// ---- phantom ------------------------------------------------------------------------------
struct PhantomOptions {
  std::string kind;
  std::string size;
  std::string spacing;
  bool oblique = false;
  std::string out;
  std::string dicomSeries = "1.2.826.0.1.3680043.2.1125.1";
};

ibr::Status RunPhantom(const PhantomOptions& o) {
  vol::PhantomSpec spec;
  IBR_ASSIGN_OR_RETURN(spec.kind, vol::ParsePhantomKind(o.kind));
  if (spec.kind == vol::PhantomKind::kVisibleHumanCt) {
    spec.dims = {512, 512, 1871};
    spec.spacing = {0.9375, 0.9375, 1.0};
  } else if (spec.kind == vol::PhantomKind::kHead) {
    spec.dims = {128, 128, 128};
    spec.spacing = {1.75, 1.75, 1.75};
  }
  if (!o.size.empty()) {
    int a, b, c;
    char x1, x2, extra;
    int n = std::sscanf(o.size.c_str(), "%d%c%d%c%d%c", &a, &x1, &b, &x2, &c, &extra);
    if (n == 1) {
      spec.dims = {a, a, a};
    } else if (n == 5 && x1 == 'x' && x2 == 'x') {
      spec.dims = {a, b, c};
    } else {
      return Usage("--size must be N or NXxNYxNZ");
    }
  }
  if (!o.spacing.empty() && !ParseVec(o.spacing, &spec.spacing))
    return Usage("--spacing must be x,y,z (mm)");
  if (o.oblique) spec.direction = vol::ObliqueDirection();
  auto t0 = Clock::now();
  IBR_ASSIGN_OR_RETURN(vol::Volume v, vol::MakePhantom(spec));
  double ms = ibr::MsSince(t0);
  if (fs::path(o.out).extension().empty() || fs::is_directory(o.out))
    IBR_RETURN_IF_ERROR(
        vol::WriteDicomSeries(v, o.out, o.dicomSeries, "ibrac " + o.kind + " phantom"));
  else
    IBR_RETURN_IF_ERROR(vol::WriteVolume(v, o.out));
  fmt::print("phantom {} {}x{}x{} {} generated in {:.0f} ms, written to {}\n", o.kind, v.dims()[0],
             v.dims()[1], v.dims()[2], vol::ScalarTypeName(v.type()), ms, o.out);
  return ibr::Status::Ok();
}

}  // namespace

void AddPhantomCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<PhantomOptions>();
  auto* cmd = cli->add_subcommand("phantom", "generate a synthetic phantom volume");
  cmd->add_option("kind", o->kind, "sphere, slab, notch, head or vhct")->required();
  cmd->add_option("--size", o->size, "N or NXxNYxNZ voxels");
  cmd->add_option("--spacing", o->spacing, "voxel spacing x,y,z in mm");
  cmd->add_flag("--oblique", o->oblique, "rotate the grid (an oblique acquisition)");
  cmd->add_option("--dicom-series", o->dicomSeries, "series UID for a DICOM folder");
  cmd->add_option("--out", o->out, "file (.nii[.gz] .nrrd .mha .vti) or DICOM folder")->required();
  OnChosen(cmd, chosen, [o] { return Exit(RunPhantom(*o)); });
}

}  // namespace app
