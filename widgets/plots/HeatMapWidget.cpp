#include "widgets/plots/HeatMapWidget.h"

#include <QImage>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {

// viridis, sampled at nine evenly spaced points.
const QColor kViridis[9] = {QColor(68, 1, 84),    QColor(71, 45, 123),  QColor(59, 82, 139),
                            QColor(44, 114, 142), QColor(33, 145, 140), QColor(39, 173, 129),
                            QColor(92, 200, 99),  QColor(170, 220, 50), QColor(253, 231, 37)};

QColor viridis(double t) {
    t = std::clamp(t, 0.0, 1.0) * 8.0;
    const int i = std::min(7, int(t));
    const double f = t - i;
    const QColor& a = kViridis[i];
    const QColor& b = kViridis[i + 1];
    return QColor(int(a.red() + f * (b.red() - a.red()) + 0.5),
                  int(a.green() + f * (b.green() - a.green()) + 0.5),
                  int(a.blue() + f * (b.blue() - a.blue()) + 0.5));
}

// A "nice" tick step (1, 2, 5 times a power of ten) giving about `count` ticks over `range`.
double niceStep(double range, int count) {
    const double raw = range / std::max(1, count);
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double best = p;
    for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
        if (std::abs(std::log(m * p / raw)) < std::abs(std::log(best / raw))) best = m * p;
    return best;
}

constexpr int kLeft = 46, kRight = 74, kBottom = 36;
constexpr int kEdge = 4;  // the header's margin to the widget's edges

// The header above the plot: the title (bold) and the markers' legend. The title takes the
// widget's whole width (it was cut off at the plot's width, under the legend: issue 16 defect
// 13); the legend shares its line when both fit, else it gets a line of its own, and a title
// too long for the width wraps.
struct Header {
    QRectF title, legend;
    double height = 0.0;  // from the widget's top to the plot's top
};

}  // namespace

struct HeatMapWidget::Impl {
    HeatMapData data;
    bool has = false;
    double vMin = 0.0, vMax = 1.0;
    QImage image;
    QVector<QPointF> path;
    QVector<QPointF> markers;
    QString markerLegend;

    QFont smallFont(const QWidget& w) const {
        QFont small = w.font();
        small.setPointSizeF(std::max(7.0, small.pointSizeF() - 1));
        return small;
    }
    QFont titleFont(const QWidget& w) const {
        QFont bold = smallFont(w);
        bold.setBold(true);
        return bold;
    }
    QString legendText() const {
        return markerLegend.isEmpty() || markers.isEmpty()
                   ? QString()
                   : QString::fromUtf8("\u25CB ") + markerLegend;
    }
    Header header(const QWidget& w) const {
        Header h;
        const double width = std::max(10, w.width() - 2 * kEdge);
        const QFontMetricsF tf(titleFont(w)), lf(smallFont(w));
        const QString legend = legendText();
        const double legendW = legend.isEmpty() ? 0.0 : lf.horizontalAdvance(legend);
        const double lineH = std::max(tf.height(), lf.height());
        double titleW = has && !data.title.isEmpty() ? tf.horizontalAdvance(data.title) : 0.0;
        double titleH = lineH;
        if (titleW > width) {  // wrapped over as many lines as it needs
            titleH =
                tf.boundingRect(QRectF(0, 0, width, 1e6), Qt::TextWordWrap, data.title).height();
            titleW = width;
        }
        double y = 4.0;
        const bool oneLine = legend.isEmpty() || titleW + 12.0 + legendW <= width;
        h.title =
            QRectF(kEdge, y, oneLine && !legend.isEmpty() ? width - legendW - 12.0 : width, titleH);
        if (!legend.isEmpty()) {
            if (!oneLine) y += titleH;
            h.legend = QRectF(kEdge + width - legendW, y, legendW, lineH);
        }
        h.height = std::max(22.0, (oneLine ? y + titleH : y + lineH) + 4.0);
        return h;
    }

    double mapped(double v) const {
        if (!(vMax > vMin)) return 0.0;
        return std::clamp((v - vMin) / (vMax - vMin), 0.0, 1.0);
    }
};

HeatMapWidget::HeatMapWidget(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    setMouseTracking(true);
    setObjectName("heatMap");
}

HeatMapWidget::~HeatMapWidget() = default;

bool HeatMapWidget::setData(const HeatMapData& data) {
    if (data.nx < 2 || data.ny < 2 || data.values.size() != data.nx * data.ny ||
        !(data.xMax > data.xMin) || !(data.yMax > data.yMin))
        return false;
    d->data = data;
    d->vMin = HUGE_VAL;
    d->vMax = -HUGE_VAL;
    for (double v : data.values)
        if (std::isfinite(v)) {
            d->vMin = std::min(d->vMin, v);
            d->vMax = std::max(d->vMax, v);
        }
    if (!(d->vMax >= d->vMin)) d->vMin = d->vMax = 0.0;
    // Row 0 of the image is the top: the largest y.
    d->image = QImage(data.nx, data.ny, QImage::Format_RGB32);
    for (int j = 0; j < data.ny; ++j)
        for (int i = 0; i < data.nx; ++i) {
            const double v = data.values[j * data.nx + i];
            const QColor c = std::isfinite(v) ? viridis(d->mapped(v)) : QColor(40, 40, 40);
            d->image.setPixel(i, data.ny - 1 - j, c.rgb());
        }
    d->has = true;
    update();
    return true;
}

void HeatMapWidget::clearData() {
    d->has = false;
    d->image = QImage();
    update();
}

bool HeatMapWidget::hasData() const { return d->has; }

void HeatMapWidget::setPath(const QVector<QPointF>& path) {
    d->path = path;
    update();
}

void HeatMapWidget::appendPathPoint(const QPointF& p) {
    d->path.append(p);
    update();
}

void HeatMapWidget::clearPath() {
    d->path.clear();
    update();
}

int HeatMapWidget::pathLength() const { return d->path.size(); }

void HeatMapWidget::setMarkers(const QVector<QPointF>& markers, const QString& legend) {
    d->markers = markers;
    d->markerLegend = legend;
    update();
}

QColor HeatMapWidget::colourFor(double value) const { return viridis(d->mapped(value)); }

QSize HeatMapWidget::sizeHint() const { return {340, 300}; }
QSize HeatMapWidget::minimumSizeHint() const { return {220, 200}; }

QRectF HeatMapWidget::titleRect() const { return d->header(*this).title; }
QRectF HeatMapWidget::legendRect() const { return d->header(*this).legend; }
QFont HeatMapWidget::titleFont() const { return d->titleFont(*this); }
QString HeatMapWidget::title() const { return d->has ? d->data.title : QString(); }

QRectF HeatMapWidget::plotRect() const {
    const double top = d->header(*this).height;
    const QRectF avail(kLeft, top, std::max(10, width() - kLeft - kRight),
                       std::max(10.0, height() - top - kBottom));
    const HeatMapData& g = d->data;
    if (!d->has) return avail;
    const double aspect = (g.xMax - g.xMin) / (g.yMax - g.yMin);
    double w = avail.width(), h = w / aspect;
    if (h > avail.height()) {
        h = avail.height();
        w = h * aspect;
    }
    return QRectF(avail.left() + (avail.width() - w) / 2, avail.top() + (avail.height() - h) / 2, w, h);
}

QPointF HeatMapWidget::dataToWidget(const QPointF& p) const {
    const QRectF plot = plotRect();
    const HeatMapData& g = d->data;
    return {plot.left() + (p.x() - g.xMin) / (g.xMax - g.xMin) * plot.width(),
            plot.bottom() - (p.y() - g.yMin) / (g.yMax - g.yMin) * plot.height()};
}

void HeatMapWidget::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().window());
    const QRectF plot = plotRect();
    const HeatMapData& g = d->data;
    const QFont small = d->smallFont(*this);
    p.setFont(small);
    const QColor ink = palette().windowText().color();

    if (!d->has) {
        p.setPen(QPen(ink, 1, Qt::DashLine));
        p.drawRect(plot);
        p.drawText(plot, Qt::AlignCenter | Qt::TextWordWrap,
                   "Search space (α, β)\nappears when a scenario is loaded");
        return;
    }
    p.drawImage(plot, d->image);
    p.setPen(QPen(ink, 1));
    p.setBrush(Qt::NoBrush);
    p.drawRect(plot);

    // Title.
    const Header header = d->header(*this);
    p.setFont(d->titleFont(*this));
    p.drawText(header.title, Qt::AlignLeft | Qt::AlignVCenter | Qt::TextWordWrap, g.title);
    p.setFont(small);

    // Axes ticks and labels.
    const QFontMetrics fm(small);
    const double xs = niceStep(g.xMax - g.xMin, std::max(4, int(plot.width() / 50)));
    for (double x = std::ceil(g.xMin / xs) * xs; x <= g.xMax + 1e-9; x += xs) {
        const QPointF w = dataToWidget({x, g.yMin});
        p.drawLine(QPointF(w.x(), plot.bottom()), QPointF(w.x(), plot.bottom() + 4));
        const QString t = QString::number(x, 'g', 4);
        p.drawText(QPointF(w.x() - fm.horizontalAdvance(t) / 2.0, plot.bottom() + 5 + fm.ascent()), t);
    }
    const double ys = niceStep(g.yMax - g.yMin, std::max(4, int(plot.height() / 40)));
    for (double y = std::ceil(g.yMin / ys) * ys; y <= g.yMax + 1e-9; y += ys) {
        const QPointF w = dataToWidget({g.xMin, y});
        p.drawLine(QPointF(plot.left() - 4, w.y()), QPointF(plot.left(), w.y()));
        const QString t = QString::number(y, 'g', 4);
        p.drawText(QPointF(plot.left() - 6 - fm.horizontalAdvance(t), w.y() + fm.ascent() / 2.0 - 1), t);
    }
    p.drawText(QRectF(plot.left(), plot.bottom() + 6 + fm.height(), plot.width(), fm.height()),
               Qt::AlignHCenter, g.xLabel);
    p.save();
    p.translate(plot.left() - kLeft + 10, plot.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-plot.height() / 2, -fm.height() / 2.0, plot.height(), fm.height()),
               Qt::AlignHCenter, g.yLabel);
    p.restore();

    // Colour bar with value labels.
    const QRectF bar(plot.right() + 10, plot.top(), 12, plot.height());
    for (int k = 0; k < int(bar.height()); ++k) {
        const double t = 1.0 - k / std::max(1.0, bar.height() - 1);
        p.setPen(viridis(t));
        p.drawLine(QPointF(bar.left(), bar.top() + k), QPointF(bar.right(), bar.top() + k));
    }
    p.setPen(QPen(ink, 1));
    p.drawRect(bar);
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        const double v = d->vMin + (d->vMax - d->vMin) * t;
        const double yy = bar.bottom() - t * bar.height();
        p.drawLine(QPointF(bar.right(), yy), QPointF(bar.right() + 3, yy));
        p.drawText(QPointF(bar.right() + 5, yy + fm.ascent() / 2.0 - 1), QString::number(v, 'g', 2));
    }

    p.setClipRect(plot);
    // Markers (e.g. the solutions): white rings.
    for (const QPointF& m : d->markers) {
        p.setPen(QPen(Qt::white, 1.5));
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(dataToWidget(m), 7, 7);
    }
    // The search path.
    if (!d->path.isEmpty()) {
        QPainterPath line;
        line.moveTo(dataToWidget(d->path.front()));
        for (int i = 1; i < d->path.size(); ++i) line.lineTo(dataToWidget(d->path[i]));
        p.setPen(QPen(QColor(0, 0, 0, 150), 3.5));
        p.drawPath(line);
        p.setPen(QPen(QColor(255, 255, 255), 1.8));
        p.drawPath(line);
        p.setPen(QPen(Qt::white, 2));
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(dataToWidget(d->path.front()), 5, 5);
        p.setPen(QPen(Qt::black, 1.5));
        p.setBrush(QColor(255, 140, 0));
        p.drawEllipse(dataToWidget(d->path.back()), 5, 5);
    }
    p.setClipping(false);
    if (const QString legend = d->legendText(); !legend.isEmpty()) {
        p.setPen(ink);
        p.drawText(header.legend, Qt::AlignRight | Qt::AlignVCenter, legend);
    }
}

void HeatMapWidget::mouseMoveEvent(QMouseEvent* e) {
    if (!d->has) return;
    const QRectF plot = plotRect();
    if (!plot.contains(e->pos())) {
        QToolTip::hideText();
        return;
    }
    const HeatMapData& g = d->data;
    const double x = g.xMin + (e->pos().x() - plot.left()) / plot.width() * (g.xMax - g.xMin);
    const double y = g.yMin + (plot.bottom() - e->pos().y()) / plot.height() * (g.yMax - g.yMin);
    const int i = std::clamp(int(std::lround((x - g.xMin) / (g.xMax - g.xMin) * (g.nx - 1))), 0, g.nx - 1);
    const int j = std::clamp(int(std::lround((y - g.yMin) / (g.yMax - g.yMin) * (g.ny - 1))), 0, g.ny - 1);
    QToolTip::showText(e->globalPos(), QString("%1 = %2\n%3 = %4\nvalue %5")
                                           .arg(g.xLabel).arg(x, 0, 'f', 1)
                                           .arg(g.yLabel).arg(y, 0, 'f', 1)
                                           .arg(g.values[j * g.nx + i], 0, 'g', 3),
                       this);
}

}  // namespace vrcm
