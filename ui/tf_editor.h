// The transfer-function editor (issue 16): the volume's histogram (log counts) under the opacity
// curve, whose control points are dragged (left button), added (double-click) and removed
// (right-click), and the colour map as a strip whose stops change colour on a double-click.
// Positions are shown in data units (a relative function's fractions mapped onto the volume's
// range). Qt Charts draws it; each finished edit emits changed().
#pragma once

#include <QWidget>
#include <vector>

#include "volume/transfer_function.h"

class QLabel;
namespace QtCharts {
class QChart;
class QChartView;
class QLineSeries;
class QScatterSeries;
class QAreaSeries;
class QValueAxis;
}  // namespace QtCharts

namespace ui {

class TransferFunctionEditor : public QWidget {
  Q_OBJECT

 public:
  explicit TransferFunctionEditor(QWidget* parent = nullptr);
  // Counts per equal bin over the volume's [lo, hi].
  void setHistogram(const std::vector<uint64_t>& counts, double lo, double hi);
  void setTransferFunction(const vol::TransferFunction& tf);
  const vol::TransferFunction& transferFunction() const { return tf_; }

  // The edits the mouse makes, in data units (tests call them). Each emits changed().
  int pointCount() const { return static_cast<int>(tf_.opacity.size()); }
  // Moves point i to (x, a): x kept between its neighbours, a within [0, 1].
  void movePoint(int i, double x, double a);
  int addPoint(double x, double a);  // returns its index
  bool removePoint(int i);           // at least two points stay
  void setStopColor(int i, double r, double g, double b);
  // Window/level (the view's Ctrl+drag): from `start`, the inner opacity points (all but the
  // first and last) and every colour stop scale by `scale` about their centre and move by
  // `shift` data units.
  void setWindowLevel(const vol::TransferFunction& start, double scale, double shift);
  // The point the mouse at `pos` (chart view coordinates) would grab, or -1; where point i is.
  int pointAt(QPointF pos) const;
  QPointF pointPosition(int i) const;
  QtCharts::QChartView* chartView() const { return view_; }

 signals:
  void changed();

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  // Moves point i to (x, a) kept between its neighbours and within [0, 1]; no changed().
  void placePoint(int i, double x, double a);
  double ToData(double x) const;  // the function's position -> data value
  double FromData(double v) const;
  void redraw();
  void redrawStrip();
  vol::TransferFunction tf_;
  double lo_ = 0, hi_ = 1;
  int dragging_ = -1;
  QtCharts::QChart* chart_;
  QtCharts::QChartView* view_;
  QtCharts::QLineSeries* curve_;
  QtCharts::QScatterSeries* points_;
  QtCharts::QLineSeries* histogramLine_;
  QtCharts::QAreaSeries* histogram_;
  QtCharts::QValueAxis* xAxis_;
  QtCharts::QValueAxis* yAxis_;
  QLabel* strip_;
};

}  // namespace ui
