// A DICOM series' slices stacked into one grid, checked first. ITK's series reader takes the
// slice axis from the first slice's normal and the spacing from the first and last positions,
// so a missing slice, uneven spacing, two slices at one position or mixed orientations would give
// a silently wrong volume, and a gantry tilt (slice planes tilted against the table's motion) a
// wrongly sheared one (issue 14). StackSlices sorts the slices along their normal, refuses the
// first four in one line each, and gives the grid of the rest: a tilted series keeps its real
// slice positions as a sheared grid (the third axis along the table's motion).
#pragma once

#include <string>
#include <vector>

#include "ibr/status.h"
#include "ibr/vec.h"

namespace vol {

struct DicomSlice {
  std::string file;
  bool hasGeometry = false;  // Image Position and Image Orientation (Patient) both read
  ibr::Vec3 position;        // Image Position (Patient), mm, LPS
  ibr::Vec3 row, column;     // Image Orientation (Patient): directions of a row and a column
};

struct SliceStack {
  std::vector<std::string> files;  // sorted along the slice normal
  ibr::Vec3 origin;                // the first slice's position
  ibr::Vec3 axis;                  // unit direction from one slice to the next
  double spacing = 0;              // mm between slices along `axis`
  double tiltDegrees = 0;          // angle between `axis` and the slice normal
};

// Two or more slices. Fails kUnsupported with one line naming what is wrong.
ibr::StatusOr<SliceStack> StackSlices(std::vector<DicomSlice> slices);

}  // namespace vol
