// Conversions from ibr frames to Qt images for the GUI's panes (no VTK or ITK here).
#pragma once

#include <QImage>

#include "ibr/frame.h"

namespace ui {
// The frame's final image, RGB888, row 0 at the top: a deep copy.
QImage FrameToImage(const ibr::Frame& frame);
}  // namespace ui
