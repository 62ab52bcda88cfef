#include "ui/tf_editor.h"

#include <QColorDialog>
#include <QLabel>
#include <QLinearGradient>
#include <QMouseEvent>
#include <QPainter>
#include <QVBoxLayout>
#include <QtCharts/QAreaSeries>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QScatterSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <cmath>

namespace ui {

using namespace QtCharts;

TransferFunctionEditor::TransferFunctionEditor(QWidget* parent) : QWidget(parent) {
  chart_ = new QChart;
  chart_->legend()->hide();
  chart_->setMargins(QMargins(4, 4, 4, 4));
  histogramLine_ = new QLineSeries;
  histogram_ = new QAreaSeries(histogramLine_);
  histogram_->setColor(QColor(180, 180, 180));
  histogram_->setBorderColor(QColor(150, 150, 150));
  curve_ = new QLineSeries;
  curve_->setColor(QColor(30, 90, 200));
  points_ = new QScatterSeries;
  points_->setMarkerSize(9);
  points_->setColor(QColor(30, 90, 200));
  xAxis_ = new QValueAxis;
  yAxis_ = new QValueAxis;
  yAxis_->setRange(0, 1);
  yAxis_->setTitleText("opacity");
  chart_->addAxis(xAxis_, Qt::AlignBottom);
  chart_->addAxis(yAxis_, Qt::AlignLeft);
  for (QAbstractSeries* s : std::initializer_list<QAbstractSeries*>{histogram_, curve_, points_}) {
    chart_->addSeries(s);
    s->attachAxis(xAxis_);
    s->attachAxis(yAxis_);
  }
  view_ = new QChartView(chart_);
  view_->setRenderHint(QPainter::Antialiasing);
  view_->setMinimumHeight(160);
  view_->viewport()->installEventFilter(this);
  view_->setToolTip(
      "Opacity: drag a point, double-click to add one, right-click to remove it. Colour: "
      "double-click the strip below.");
  strip_ = new QLabel;
  strip_->setFixedHeight(18);
  strip_->installEventFilter(this);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(view_);
  layout->addWidget(strip_);
}

double TransferFunctionEditor::ToData(double x) const {
  return tf_.relative ? lo_ + x * (hi_ - lo_) : x;
}
double TransferFunctionEditor::FromData(double v) const {
  return tf_.relative ? (hi_ > lo_ ? (v - lo_) / (hi_ - lo_) : 0) : v;
}

void TransferFunctionEditor::setHistogram(const std::vector<uint64_t>& counts, double lo,
                                          double hi) {
  lo_ = lo;
  hi_ = hi > lo ? hi : lo + 1;
  QList<QPointF> line;
  double top = 0;
  for (uint64_t c : counts) top = std::max(top, std::log10(1.0 + c));
  for (size_t i = 0; i < counts.size(); ++i) {
    const double x = lo_ + (hi_ - lo_) * (i + 0.5) / counts.size();
    line.append({x, top > 0 ? std::log10(1.0 + counts[i]) / top : 0});
  }
  histogramLine_->replace(line);
  redraw();
}

void TransferFunctionEditor::setTransferFunction(const vol::TransferFunction& tf) {
  tf_ = tf;
  redraw();
}

void TransferFunctionEditor::redraw() {
  QList<QPointF> pts;
  for (const vol::OpacityPoint& p : tf_.opacity) pts.append({ToData(p.x), p.a});
  curve_->replace(pts);
  points_->replace(pts);
  xAxis_->setRange(lo_, hi_);
  redrawStrip();
}

void TransferFunctionEditor::redrawStrip() {
  const int w = std::max(strip_->width(), 64);
  QPixmap pixmap(w, strip_->height());
  QPainter painter(&pixmap);
  for (int px = 0; px < w; ++px) {
    double rgb[3];
    vol::EvalColor(tf_.color, FromData(lo_ + (hi_ - lo_) * (px + 0.5) / w), rgb);
    painter.setPen(QColor::fromRgbF(rgb[0], rgb[1], rgb[2]));
    painter.drawLine(px, 0, px, pixmap.height());
  }
  painter.end();
  strip_->setPixmap(pixmap);
}

void TransferFunctionEditor::placePoint(int i, double x, double a) {
  double fx = FromData(x);
  if (i > 0) fx = std::max(fx, tf_.opacity[i - 1].x);
  if (i + 1 < pointCount()) fx = std::min(fx, tf_.opacity[i + 1].x);
  tf_.opacity[i] = {fx, std::clamp(a, 0.0, 1.0)};
  tf_.name = "edited";
  redraw();
}

void TransferFunctionEditor::movePoint(int i, double x, double a) {
  if (i < 0 || i >= pointCount()) return;
  placePoint(i, x, a);
  emit changed();
}

int TransferFunctionEditor::addPoint(double x, double a) {
  const vol::OpacityPoint p{FromData(x), std::clamp(a, 0.0, 1.0)};
  auto it = std::upper_bound(tf_.opacity.begin(), tf_.opacity.end(), p,
                             [](const auto& u, const auto& v) { return u.x < v.x; });
  const int i = static_cast<int>(it - tf_.opacity.begin());
  tf_.opacity.insert(it, p);
  tf_.name = "edited";
  redraw();
  emit changed();
  return i;
}

bool TransferFunctionEditor::removePoint(int i) {
  if (i < 0 || i >= pointCount() || pointCount() <= 2) return false;
  tf_.opacity.erase(tf_.opacity.begin() + i);
  tf_.name = "edited";
  redraw();
  emit changed();
  return true;
}

void TransferFunctionEditor::setStopColor(int i, double r, double g, double b) {
  if (i < 0 || i >= static_cast<int>(tf_.color.size())) return;
  tf_.color[i] = {tf_.color[i].x, std::clamp(r, 0.0, 1.0), std::clamp(g, 0.0, 1.0),
                  std::clamp(b, 0.0, 1.0)};
  tf_.name = "edited";
  redrawStrip();
  emit changed();
}

void TransferFunctionEditor::setWindowLevel(const vol::TransferFunction& start, double scale,
                                            double shift) {
  tf_ = start;
  const size_t n = tf_.opacity.size();
  const size_t first = n > 2 ? 1 : 0, last = n > 2 ? n - 2 : n - 1;
  double centre = 0;
  for (size_t i = first; i <= last; ++i) centre += tf_.opacity[i].x;
  centre /= static_cast<double>(last - first + 1);
  const double move = FromData(lo_ + shift) - FromData(lo_);  // in the function's units
  auto map = [&](double x) { return centre + (x - centre) * scale + move; };
  for (size_t i = first; i <= last; ++i) tf_.opacity[i].x = map(tf_.opacity[i].x);
  // Keep the order: the ends stay outside the moved points.
  if (n > 2) {
    tf_.opacity.front().x = std::min(tf_.opacity.front().x, tf_.opacity[1].x);
    tf_.opacity.back().x = std::max(tf_.opacity.back().x, tf_.opacity[n - 2].x);
  }
  for (vol::ColorPoint& c : tf_.color) c.x = map(c.x);
  tf_.name = "edited";
  redraw();
  emit changed();
}

QPointF TransferFunctionEditor::pointPosition(int i) const {
  return chart_->mapToPosition({ToData(tf_.opacity[i].x), tf_.opacity[i].a}, points_);
}

int TransferFunctionEditor::pointAt(QPointF pos) const {
  int best = -1;
  double bestDistance = 8;  // pixels
  for (int i = 0; i < pointCount(); ++i) {
    const QPointF p = pointPosition(i);
    const double d = std::hypot(p.x() - pos.x(), p.y() - pos.y());
    if (d < bestDistance) bestDistance = d, best = i;
  }
  return best;
}

bool TransferFunctionEditor::eventFilter(QObject* watched, QEvent* event) {
  const auto type = event->type();
  if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove &&
      type != QEvent::MouseButtonRelease && type != QEvent::MouseButtonDblClick)
    return QWidget::eventFilter(watched, event);
  auto* mouse = static_cast<QMouseEvent*>(event);
  if (watched == strip_ && type == QEvent::MouseButtonDblClick && !tf_.color.empty()) {
    const double v = FromData(lo_ + (hi_ - lo_) * mouse->pos().x() / std::max(1, strip_->width()));
    auto nearest = std::min_element(tf_.color.begin(), tf_.color.end(), [&](auto& a, auto& b) {
      return std::abs(a.x - v) < std::abs(b.x - v);
    });
    QColor c = QColorDialog::getColor(QColor::fromRgbF(nearest->r, nearest->g, nearest->b), this);
    if (c.isValid())
      setStopColor(static_cast<int>(nearest - tf_.color.begin()), c.redF(), c.greenF(), c.blueF());
    return true;
  }
  if (watched != view_->viewport()) return QWidget::eventFilter(watched, event);
  const QPointF value = chart_->mapToValue(mouse->pos(), points_);
  if (type == QEvent::MouseButtonDblClick) {
    if (pointAt(mouse->pos()) < 0) addPoint(value.x(), value.y());
  } else if (type == QEvent::MouseButtonPress && mouse->button() == Qt::RightButton) {
    removePoint(pointAt(mouse->pos()));
  } else if (type == QEvent::MouseButtonPress && mouse->button() == Qt::LeftButton) {
    dragging_ = pointAt(mouse->pos());
  } else if (type == QEvent::MouseMove && dragging_ >= 0) {
    placePoint(dragging_, value.x(), value.y());  // shown; applied on release
  } else if (type == QEvent::MouseButtonRelease && dragging_ >= 0) {
    dragging_ = -1;
    emit changed();
  }
  return true;
}

}  // namespace ui
