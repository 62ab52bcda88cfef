#include "volume/phantom.h"

#include <gtest/gtest.h>

namespace vol {
namespace {

TEST(Phantom, SphereIsCentredWithTheRightRadius) {
  PhantomSpec spec;
  spec.dims = {41, 41, 41};
  Volume v = MakePhantom(spec).value();
  EXPECT_EQ(v.At(20, 20, 20), 255);
  EXPECT_EQ(v.At(0, 0, 0), 0);
  Vec3 c;
  double r;
  SpherePhantomGeometry(spec, &c, &r);
  EXPECT_NEAR(r, 0.35 * 41, 1e-12);
  // Voxel (20 + 14, 20, 20) is at distance 14 > r = 14.35 - 0.5: on the ramp.
  EXPECT_GT(v.At(34, 20, 20), 0);
  EXPECT_LT(v.At(34, 20, 20), 255);
}

TEST(Phantom, HeadHasSkullBrainAndAir) {
  PhantomSpec spec;
  spec.kind = PhantomKind::kHead;
  spec.dims = {64, 64, 64};
  spec.spacing = {3.5, 3.5, 3.5};
  Volume v = MakePhantom(spec).value();
  EXPECT_EQ(v.type(), ScalarType::kInt16);
  EXPECT_EQ(v.minValue(), -1000);
  EXPECT_GE(v.maxValue(), 900);           // bone
  EXPECT_NEAR(v.At(32, 32, 32), 30, 30);  // brain near the centre
}

TEST(Phantom, UnknownNameIsRefused) {
  EXPECT_FALSE(ParsePhantomKind("cube").ok());
  EXPECT_TRUE(ParsePhantomKind("vhct").ok());
}

TEST(Phantom, AllocationBeyondMemoryIsRefused) {
  PhantomSpec spec;
  spec.dims = {100000, 100000, 100000};
  EXPECT_EQ(MakePhantom(spec).status().code(), ibr::StatusCode::kTooLarge);
}

}  // namespace
}  // namespace vol
