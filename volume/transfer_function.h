// Transfer functions: piecewise-linear scalar opacity and colour, optional gradient opacity,
// and shading parameters; presets and JSON load/save (schema in docs/transfer-function.md).
#pragma once

#include <string>
#include <vector>

#include "ibr/status.h"

namespace vol {

struct OpacityPoint {
  double x, a;
  bool operator==(const OpacityPoint&) const = default;
};
struct ColorPoint {
  double x, r, g, b;
  bool operator==(const ColorPoint&) const = default;
};

struct Shading {
  bool enabled = true;
  double ambient = 0.25;
  double diffuse = 0.75;
  double specular = 0.0;  // off by default: highlights move with the view (DESIGN.md rule 6)
  double specularPower = 16.0;
  bool operator==(const Shading&) const = default;
};

struct TransferFunction {
  std::string name;
  // Scalar positions are data values, or fractions of the volume's [min, max] when `relative`.
  bool relative = false;
  std::vector<OpacityPoint> opacity;          // opacity per opacityUnitDistance mm
  std::vector<ColorPoint> color;              // r, g, b in [0, 1]
  std::vector<OpacityPoint> gradientOpacity;  // factor by gradient magnitude (value/mm); empty: off
  double opacityUnitDistance = 1.0;
  Shading shading;

  // Returns a copy whose positions are data values for a volume of range [lo, hi].
  TransferFunction Resolved(double lo, double hi) const;
  bool operator==(const TransferFunction&) const = default;
};

// Piecewise-linear evaluation, clamped to the end values outside the points.
double EvalOpacity(const std::vector<OpacityPoint>& points, double x);
void EvalColor(const std::vector<ColorPoint>& points, double x, double rgb[3]);
// Maximum opacity over [lo, hi] (exact for a piecewise-linear function).
double MaxOpacity(const std::vector<OpacityPoint>& points, double lo, double hi);

// Fails kInvalidArgument on unsorted or non-finite points, opacity outside [0, 1], an empty list.
ibr::Status ValidateTransferFunction(const TransferFunction& tf);

// Presets: mr-skin, mr-brain, ct-bone, ct-soft, ct-skin, ct-lung, ct-angio. Unknown: kNotFound.
ibr::StatusOr<TransferFunction> PresetTransferFunction(const std::string& name);
std::vector<std::string> PresetNames();

ibr::StatusOr<TransferFunction> ParseTransferFunction(const std::string& json);
std::string TransferFunctionToJson(const TransferFunction& tf);
// A preset name or a JSON file path.
ibr::StatusOr<TransferFunction> LoadTransferFunction(const std::string& presetOrFile);

uint64_t Fingerprint(const TransferFunction& tf);

}  // namespace vol
