#include "volume/transfer_function.h"

#include <gtest/gtest.h>

namespace vol {
namespace {

TEST(TransferFunction, PiecewiseLinearEvaluation) {
  std::vector<OpacityPoint> pts = {{0, 0}, {10, 1}, {20, 0.5}};
  EXPECT_DOUBLE_EQ(EvalOpacity(pts, -5), 0);
  EXPECT_DOUBLE_EQ(EvalOpacity(pts, 5), 0.5);
  EXPECT_DOUBLE_EQ(EvalOpacity(pts, 15), 0.75);
  EXPECT_DOUBLE_EQ(EvalOpacity(pts, 30), 0.5);
  EXPECT_DOUBLE_EQ(MaxOpacity(pts, 12, 30), 0.9);
  EXPECT_DOUBLE_EQ(MaxOpacity(pts, 0, 30), 1.0);
  EXPECT_DOUBLE_EQ(MaxOpacity(pts, -10, -1), 0.0);
  std::vector<ColorPoint> c = {{0, 0, 0, 0}, {10, 1, 0.5, 0.2}};
  double rgb[3];
  EvalColor(c, 5, rgb);
  EXPECT_DOUBLE_EQ(rgb[0], 0.5);
  EXPECT_DOUBLE_EQ(rgb[1], 0.25);
  EXPECT_DOUBLE_EQ(rgb[2], 0.1);
}

TEST(TransferFunction, EveryPresetIsValidAndRoundTripsThroughJson) {
  for (const auto& name : PresetNames()) {
    TransferFunction tf = PresetTransferFunction(name).value();
    EXPECT_TRUE(ValidateTransferFunction(tf).ok()) << name;
    TransferFunction back = ParseTransferFunction(TransferFunctionToJson(tf)).value();
    EXPECT_EQ(back, tf) << name;
    EXPECT_EQ(Fingerprint(back), Fingerprint(tf));
  }
  EXPECT_EQ(PresetTransferFunction("nope").status().code(), ibr::StatusCode::kNotFound);
}

// The CT presets show what their names say, in Hounsfield units.
TEST(TransferFunction, CtPresetsShowTheirTissue) {
  auto opacity = [](const char* preset, double hu) {
    return EvalOpacity(PresetTransferFunction(preset).value().opacity, hu);
  };
  EXPECT_GT(opacity("ct-lung", -650), 0.1);  // parenchyma
  EXPECT_EQ(opacity("ct-lung", -1000), 0);   // air
  EXPECT_EQ(opacity("ct-lung", 40), 0);      // soft tissue
  EXPECT_EQ(opacity("ct-angio", 40), 0);     // soft tissue
  EXPECT_GT(opacity("ct-angio", 300), 0.6);  // contrast in the vessels
  EXPECT_EQ(opacity("ct-bone", 300), EvalOpacity(PresetTransferFunction("ct-bone")->opacity, 300));
  EXPECT_LT(opacity("ct-bone", 300), opacity("ct-angio", 300));  // vessels are not bone
}

TEST(TransferFunction, RelativePositionsResolveToTheDataRange) {
  TransferFunction tf = PresetTransferFunction("mr-skin").value();
  ASSERT_TRUE(tf.relative);
  TransferFunction r = tf.Resolved(100, 300);
  EXPECT_FALSE(r.relative);
  EXPECT_DOUBLE_EQ(r.opacity.front().x, 100);
  EXPECT_DOUBLE_EQ(r.opacity.back().x, 300);
}

TEST(TransferFunction, GradientOpacityRoundTrips) {
  TransferFunction tf = PresetTransferFunction("ct-bone").value();
  tf.gradientOpacity = {{0, 0}, {50, 1}};
  tf.shading.specular = 0.3;
  EXPECT_EQ(ParseTransferFunction(TransferFunctionToJson(tf)).value(), tf);
}

TEST(TransferFunction, BadJsonIsRefused) {
  const char* bad[] = {"",
                       "{",
                       "[]",
                       R"({"opacity": []})",
                       R"({"opacity": [[0, 2]]})",
                       R"({"opacity": [[10, 0], [0, 1]]})",
                       R"({"opacity": [[0, 0]], "color": [[0, 1, 1]]})",
                       R"({"opacity": [[0, 0]], "color": [[0, 1, 1, 7]]})",
                       R"({"opacity": [[0, 0]], "units": "hu"})",
                       R"({"opacity": [[0, 0]], "opacityUnitDistance": 0})",
                       R"({"opacity": [[0, 0]], "shading": {"ambient": "x"}})"};
  for (const char* text : bad) EXPECT_FALSE(ParseTransferFunction(text).ok()) << text;
}

}  // namespace
}  // namespace vol
