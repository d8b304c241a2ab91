#pragma once
// Live convergence plots (QtCharts): the heuristic, the angle error and the tip-to-entry
// distance against the step number. Samples arrive at any rate through addSample(); the
// charts redraw at most at the display rate (about 30 per second), so a fast run costs no
// more than a slow one. The heuristic and the angle error use logarithmic axes (values at or
// below the axis floor are drawn on the floor); the distance a linear one.
#include <QWidget>
#include <memory>

QT_BEGIN_NAMESPACE
namespace QtCharts {
class QChartView;
}
QT_END_NAMESPACE

namespace vrcm {

class PlotsWidget : public QWidget {
    Q_OBJECT
public:
    enum Plot { Heuristic = 0, AngleError = 1, TipToEntry = 2 };

    explicit PlotsWidget(QWidget* parent = nullptr);
    ~PlotsWidget() override;

    // Chart titles, e.g. "Heuristic: cross product (sin θ)" or "Angle error (true, °)".
    void setTitle(Plot plot, const QString& title);
    void clear();
    // One step's values; a NaN leaves that plot without a point for this step.
    void addSample(int step, double heuristic, double angleErrorDeg, double tipToEntryMm);
    // Applies pending samples now (normally done by the display-rate timer).
    void flush();
    int pointCount(Plot plot) const;
    // Number of redraws so far (for tests of the coalescing).
    int redrawCount() const;
    QtCharts::QChartView* chartView(Plot plot) const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
