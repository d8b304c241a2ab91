#include "widgets/plots/PlotsWidget.h"

#include <QHBoxLayout>
#include <QTimer>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QValueAxis>

#include <algorithm>
#include <array>
#include <cmath>

using namespace QtCharts;

namespace vrcm {

namespace {

constexpr int kFrameMs = 33;

struct PlotState {
    QChartView* view = nullptr;
    QChart* chart = nullptr;
    QLineSeries* series = nullptr;
    QValueAxis* x = nullptr;
    QAbstractAxis* y = nullptr;
    bool logY = false;
    double floor = 0.0;  // smallest value drawn on a log axis
    QVector<QPointF> points;
    int shown = 0;  // points already handed to the series
};

}  // namespace

struct PlotsWidget::Impl {
    std::array<PlotState, 3> plots;
    QTimer timer;
    int redraws = 0;

    void build(PlotState& p, const QString& title, const QColor& color, bool logY, double floor,
               QWidget* parent) {
        p.chart = new QChart;
        p.chart->setTitle(title);
        QFont tf = p.chart->titleFont();
        tf.setPointSizeF(9.5);
        tf.setBold(true);
        p.chart->setTitleFont(tf);
        p.chart->legend()->hide();
        p.chart->setMargins(QMargins(4, 2, 8, 2));
        p.chart->setBackgroundRoundness(0);
        p.series = new QLineSeries;
        QPen pen(color);
        pen.setWidthF(2.0);
        p.series->setPen(pen);
        p.series->setPointsVisible(true);
        p.chart->addSeries(p.series);
        QFont lf;
        lf.setPointSizeF(8);
        p.x = new QValueAxis;
        p.x->setTitleText("step");
        p.x->setLabelFormat("%d");
        p.x->setRange(0, 10);
        p.x->setLabelsFont(lf);
        QFont af = lf;
        p.x->setTitleFont(af);
        p.chart->addAxis(p.x, Qt::AlignBottom);
        p.series->attachAxis(p.x);
        p.logY = logY;
        p.floor = floor;
        if (logY) {
            auto* y = new QLogValueAxis;
            y->setBase(10);
            y->setLabelFormat("%g");
            y->setRange(floor * 10, 1.0);
            y->setMinorTickCount(-1);
            p.y = y;
        } else {
            auto* y = new QValueAxis;
            y->setLabelFormat("%g");
            y->setRange(0, 1);
            p.y = y;
        }
        p.y->setLabelsFont(lf);
        p.chart->addAxis(p.y, Qt::AlignLeft);
        p.series->attachAxis(p.y);
        p.view = new QChartView(p.chart, parent);
        p.view->setRenderHint(QPainter::Antialiasing);
        // Narrow enough that the three plots and the log fit beside the module panel on a
        // 1280-pixel-wide screen (issue 16 defect 12).
        p.view->setMinimumSize(170, 150);
    }

    void redraw(PlotState& p) {
        if (p.shown == p.points.size()) return;
        p.series->replace(p.points);
        p.shown = p.points.size();
        double maxX = 10, lo = HUGE_VAL, hi = -HUGE_VAL;
        for (const QPointF& q : p.points) {
            maxX = std::max(maxX, q.x());
            lo = std::min(lo, q.y());
            hi = std::max(hi, q.y());
        }
        p.x->setRange(0, std::ceil(maxX * 1.05));
        p.x->applyNiceNumbers();
        if (p.logY) {
            // Whole decades around the data, at least one decade tall.
            double l = std::pow(10.0, std::floor(std::log10(lo)));
            double h = std::pow(10.0, std::ceil(std::log10(hi)));
            if (h <= l) h = l * 10;
            static_cast<QLogValueAxis*>(p.y)->setRange(l, h);
        } else {
            const double top = hi > 0 ? hi * 1.1 : 1.0;
            auto* y = static_cast<QValueAxis*>(p.y);
            y->setRange(std::min(0.0, lo), top);
            y->applyNiceNumbers();
        }
    }
};

PlotsWidget::PlotsWidget(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(4);
    d->build(d->plots[Heuristic], "Heuristic", QColor(0x1f, 0x77, 0xb4), true, 1e-6, this);
    d->build(d->plots[AngleError], "Angle error (°)", QColor(0xd6, 0x27, 0x28), true, 1e-3, this);
    d->build(d->plots[TipToEntry], "Tip to entry (mm)", QColor(0x2c, 0xa0, 0x2c), false, 0.0, this);
    d->plots[Heuristic].view->setObjectName("plotHeuristic");
    d->plots[AngleError].view->setObjectName("plotAngleError");
    d->plots[TipToEntry].view->setObjectName("plotTipToEntry");
    for (PlotState& p : d->plots) layout->addWidget(p.view, 1);

    d->timer.setSingleShot(true);
    d->timer.setInterval(kFrameMs);
    connect(&d->timer, &QTimer::timeout, this, &PlotsWidget::flush);
}

PlotsWidget::~PlotsWidget() = default;

void PlotsWidget::setTitle(Plot plot, const QString& title) { d->plots[plot].chart->setTitle(title); }

void PlotsWidget::clear() {
    for (PlotState& p : d->plots) {
        p.points.clear();
        p.shown = 0;
        p.series->clear();
        p.x->setRange(0, 10);
    }
}

void PlotsWidget::addSample(int step, double heuristic, double angleErrorDeg, double tipToEntryMm) {
    const double values[3] = {heuristic, angleErrorDeg, tipToEntryMm};
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(values[i])) continue;
        PlotState& p = d->plots[i];
        const double v = p.logY ? std::max(values[i], p.floor) : values[i];
        p.points.append(QPointF(step, v));
    }
    if (!d->timer.isActive()) d->timer.start();
}

void PlotsWidget::flush() {
    d->timer.stop();
    bool any = false;
    for (PlotState& p : d->plots) {
        any = any || p.shown != p.points.size();
        d->redraw(p);
    }
    if (any) ++d->redraws;
}

int PlotsWidget::pointCount(Plot plot) const { return d->plots[plot].series->count(); }

int PlotsWidget::redrawCount() const { return d->redraws; }

QChartView* PlotsWidget::chartView(Plot plot) const { return d->plots[plot].view; }

}  // namespace vrcm
