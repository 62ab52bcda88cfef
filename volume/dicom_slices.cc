#include "volume/dicom_slices.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vol {

using ibr::Status;
using ibr::StatusCode;
using ibr::StatusOr;
using ibr::Vec3;

namespace {

// DICOM positions are decimal strings of a few digits: agree within 0.01 mm and 0.5 %.
double Tolerance(double spacing) { return 0.01 + 0.005 * std::abs(spacing); }

std::string Mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g mm", v);
  return buf;
}

// A file by its name alone: the folder is in the caller's message.
std::string Name(const DicomSlice& s) { return s.file.substr(s.file.find_last_of('/') + 1); }

Status Refuse(const std::string& what) {
  return Status(StatusCode::kUnsupported, "DICOM series refused: " + what);
}

Status CheckOrientations(const std::vector<DicomSlice>& slices) {
  for (size_t i = 0; i < slices.size(); ++i) {
    if (!slices[i].hasGeometry)
      return Refuse(Name(slices[i]) + " has no Image Position or Orientation (Patient)");
    const DicomSlice& a = slices.front();
    const DicomSlice& b = slices[i];
    if (Length(a.row - b.row) > 1e-4 || Length(a.column - b.column) > 1e-4)
      return Refuse("its slices have different orientations (" + Name(a) + " and " + Name(b) +
                    "): several stacks in one series?");
  }
  return Status::Ok();
}

// The gaps between sorted positions along `axis` are all equal, and no slice lies off the line.
Status CheckSpacing(const std::vector<DicomSlice>& s, Vec3 axis, double spacing) {
  std::vector<double> gaps;
  for (size_t i = 0; i + 1 < s.size(); ++i)
    gaps.push_back(Dot(s[i + 1].position - s[i].position, axis));
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t i = 0; i < gaps.size(); ++i) {
    if (gaps[i] < Tolerance(median))
      return Refuse(Name(s[i]) + " and " + Name(s[i + 1]) +
                    " lie at one position: several acquisitions in one series?");
  }
  const double tol = Tolerance(median);
  size_t worst = 0;
  for (size_t i = 0; i < gaps.size(); ++i)
    if (std::abs(gaps[i] - median) > std::abs(gaps[worst] - median)) worst = i;
  if (std::abs(gaps[worst] - median) > tol) {
    const double ratio = gaps[worst] / median;
    const bool missing = ratio > 1.5 && std::abs(ratio - std::round(ratio)) < 0.1;
    return Refuse("uneven slice spacing, " + Mm(gaps[worst]) + " between " + Name(s[worst]) +
                  " and " + Name(s[worst + 1]) + " where most are " + Mm(median) +
                  (missing ? " (a missing slice?)" : ""));
  }
  for (size_t i = 0; i < s.size(); ++i) {
    Vec3 expected = s.front().position + (spacing * static_cast<double>(i)) * axis;
    if (Length(s[i].position - expected) > tol)
      return Refuse(Name(s[i]) + " is " + Mm(Length(s[i].position - expected)) +
                    " off the line through the other slices");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<SliceStack> StackSlices(std::vector<DicomSlice> slices) {
  if (slices.size() < 2) return Status(StatusCode::kInvalidArgument, "fewer than two slices");
  IBR_RETURN_IF_ERROR(CheckOrientations(slices));
  const Vec3 normal = Normalize(Cross(slices.front().row, slices.front().column));
  if (!(Length(normal) > 0.5)) return Refuse("its Image Orientation (Patient) is degenerate");
  std::stable_sort(slices.begin(), slices.end(), [&](const DicomSlice& a, const DicomSlice& b) {
    return Dot(a.position, normal) < Dot(b.position, normal);
  });
  const Vec3 span = slices.back().position - slices.front().position;
  SliceStack stack;
  stack.spacing = Length(span) / static_cast<double>(slices.size() - 1);
  if (!(stack.spacing > 0)) return Refuse("all its slices lie at one position");
  stack.axis = Normalize(span);
  IBR_RETURN_IF_ERROR(CheckSpacing(slices, stack.axis, stack.spacing));
  const double cosine = std::clamp(Dot(stack.axis, normal), -1.0, 1.0);
  stack.tiltDegrees = std::acos(cosine) * 180.0 / 3.14159265358979323846;
  // The slice planes must cross the line of positions, not contain it.
  if (stack.tiltDegrees > 60) return Refuse("its slices are tilted more than 60 degrees");
  // A tilt below what the positions' precision resolves is none: keep the normal exactly.
  if (Length(span - Dot(span, normal) * normal) <= Tolerance(stack.spacing)) {
    stack.axis = normal;
    stack.tiltDegrees = 0;
  }
  stack.origin = slices.front().position;
  for (const DicomSlice& s : slices) stack.files.push_back(s.file);
  return stack;
}

}  // namespace vol
