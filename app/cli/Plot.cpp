#include "app/cli/Plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <QBuffer>
#include <QByteArray>
#include <QFont>
#include <QFontMetricsF>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <QString>

#include "control/core/Error.h"
#include "devices/files/AtomicFile.h"

namespace vrcm::cli {

namespace {

// Qt's informational warnings (e.g. about XDG_RUNTIME_DIR) are not the user's business on a
// command line that only draws into images; real failures surface as failed saves.
void quietMessages(QtMsgType type, const QMessageLogContext&, const QString& msg) {
    if (type == QtCriticalMsg || type == QtFatalMsg) std::fprintf(stderr, "%s\n", msg.toLocal8Bit().constData());
}

void ensureGui() {
    if (QCoreApplication::instance()) return;
    qInstallMessageHandler(quietMessages);
    if (!std::getenv("QT_QPA_PLATFORM")) setenv("QT_QPA_PLATFORM", "offscreen", 1);
    static int argc = 1;
    static char name[] = "vrcm";
    static char* argv[] = {name, nullptr};
    static QGuiApplication* app = new QGuiApplication(argc, argv);
    (void)app;
}

QString q(const std::string& s) { return QString::fromStdString(s); }

void save(const QImage& img, const std::string& path) {
    QByteArray png;
    QBuffer buffer(&png);
    buffer.open(QIODevice::WriteOnly);
    if (!img.save(&buffer, "PNG")) throw Failure(ErrorKind::Io, "cannot write PNG '" + path + "'");
    writeFileAtomically(path, std::string(png.constData(), static_cast<std::size_t>(png.size()))).orThrow();
}

// 1, 2 or 5 times a power of ten, about range / n.
double niceStep(double range, int n) {
    if (!(range > 0.0)) return 1.0;
    const double raw = range / n;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    const double m = raw / p;
    return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

QString tickText(double v, double step) {
    const int dec = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    return QString::number(v, 'f', std::min(dec, 6));
}

QColor colormap(double t) {  // viridis-like
    static const int c[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    if (!std::isfinite(t)) return QColor(160, 160, 160);
    t = std::clamp(t, 0.0, 1.0) * 4.0;
    const int i = std::min(3, static_cast<int>(std::floor(t)));
    const double f = t - i;
    return QColor(static_cast<int>(c[i][0] + f * (c[i + 1][0] - c[i][0])),
                  static_cast<int>(c[i][1] + f * (c[i + 1][1] - c[i][1])),
                  static_cast<int>(c[i][2] + f * (c[i + 1][2] - c[i][2])));
}

struct Axes {
    QRectF r;
    double x0, x1, y0, y1;
    double px(double x) const { return r.left() + (x - x0) / (x1 - x0) * r.width(); }
    double py(double y) const { return r.bottom() - (y - y0) / (y1 - y0) * r.height(); }
};

void drawAxes(QPainter& p, const Axes& a, const std::string& xLabel, const std::string& yLabel,
              bool grid) {
    QFont f = p.font();
    f.setPointSizeF(10);
    p.setFont(f);
    const std::vector<double> xt = axisTicks(a.x0, a.x1, 8), yt = axisTicks(a.y0, a.y1, 6);
    const double xs = niceStep(a.x1 - a.x0, 8), ys = niceStep(a.y1 - a.y0, 6);
    for (double v : xt) {
        const double x = a.px(v);
        if (grid) {
            p.setPen(QPen(QColor(225, 225, 225), 1));
            p.drawLine(QPointF(x, a.r.top()), QPointF(x, a.r.bottom()));
        }
        p.setPen(QPen(Qt::black, 1));
        p.drawLine(QPointF(x, a.r.bottom()), QPointF(x, a.r.bottom() + 5));
        p.drawText(QRectF(x - 40, a.r.bottom() + 6, 80, 18), Qt::AlignHCenter | Qt::AlignTop, tickText(v, xs));
    }
    for (double v : yt) {
        const double y = a.py(v);
        if (grid) {
            p.setPen(QPen(QColor(225, 225, 225), 1));
            p.drawLine(QPointF(a.r.left(), y), QPointF(a.r.right(), y));
        }
        p.setPen(QPen(Qt::black, 1));
        p.drawLine(QPointF(a.r.left() - 5, y), QPointF(a.r.left(), y));
        p.drawText(QRectF(a.r.left() - 78, y - 9, 70, 18), Qt::AlignRight | Qt::AlignVCenter, tickText(v, ys));
    }
    p.setPen(QPen(Qt::black, 1.2));
    p.setBrush(Qt::NoBrush);
    p.drawRect(a.r);
    f.setPointSizeF(11);
    p.setFont(f);
    p.drawText(QRectF(a.r.left(), a.r.bottom() + 28, a.r.width(), 22), Qt::AlignHCenter, q(xLabel));
    p.save();
    p.translate(a.r.left() - 62, a.r.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-a.r.height() / 2, -22, a.r.height(), 22), Qt::AlignHCenter | Qt::AlignBottom, q(yLabel));
    p.restore();
}

void drawTitle(QPainter& p, const QRectF& area, const std::string& title) {
    QFont f = p.font();
    f.setPointSizeF(13);
    f.setBold(true);
    p.setFont(f);
    p.setPen(Qt::black);
    p.drawText(area, Qt::AlignHCenter | Qt::AlignVCenter, q(title));
    f.setBold(false);
    p.setFont(f);
}

QImage canvas(int w, int h) {
    QImage img(w, h, QImage::Format_ARGB32);
    img.fill(Qt::white);
    return img;
}

std::string pngBytes(const QImage& img) {
    QByteArray png;
    QBuffer buffer(&png);
    buffer.open(QIODevice::WriteOnly);
    if (!img.save(&buffer, "PNG")) throw Failure(ErrorKind::Io, "cannot encode a PNG image");
    return std::string(png.constData(), static_cast<std::size_t>(png.size()));
}

const QColor kSeriesColors[] = {QColor(31, 119, 180),  QColor(255, 127, 14),  QColor(44, 160, 44),
                                QColor(214, 39, 40),   QColor(148, 103, 189), QColor(140, 86, 75),
                                QColor(227, 119, 194), QColor(60, 60, 60),    QColor(188, 189, 34),
                                QColor(23, 190, 207)};
constexpr std::size_t kSeriesColorCount = sizeof kSeriesColors / sizeof kSeriesColors[0];

// Axes of the report plots: as drawAxes, with decades on a logarithmic y axis (a.y0, a.y1 are
// then log10 values).
void drawReportAxes(QPainter& p, const Axes& a, const std::string& xLabel, const std::string& yLabel, bool logY) {
    if (!logY) {
        drawAxes(p, a, xLabel, yLabel, true);
        return;
    }
    QFont f = p.font();
    f.setPointSizeF(10);
    p.setFont(f);
    const int k0 = static_cast<int>(std::ceil(a.y0 - 1e-9)), k1 = static_cast<int>(std::floor(a.y1 + 1e-9));
    const int every = std::max(1, (k1 - k0 + 1) / 8);
    for (int k = k0; k <= k1; ++k) {
        const double y = a.py(k);
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(a.r.left(), y), QPointF(a.r.right(), y));
        if ((k - k0) % every) continue;
        p.setPen(QPen(Qt::black, 1));
        p.drawLine(QPointF(a.r.left() - 5, y), QPointF(a.r.left(), y));
        const QString t = k == 0 ? QString("1") : k == 1 ? QString("10") : QString("1e%1").arg(k);
        p.drawText(QRectF(a.r.left() - 78, y - 9, 70, 18), Qt::AlignRight | Qt::AlignVCenter, t);
    }
    // The x axis, its ticks and both labels as drawAxes draws them, without its y ticks.
    const std::vector<double> xt = axisTicks(a.x0, a.x1, 8);
    const double xs = niceStep(a.x1 - a.x0, 8);
    for (double v : xt) {
        const double x = a.px(v);
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(x, a.r.top()), QPointF(x, a.r.bottom()));
        p.setPen(QPen(Qt::black, 1));
        p.drawLine(QPointF(x, a.r.bottom()), QPointF(x, a.r.bottom() + 5));
        p.drawText(QRectF(x - 40, a.r.bottom() + 6, 80, 18), Qt::AlignHCenter | Qt::AlignTop, tickText(v, xs));
    }
    p.setPen(QPen(Qt::black, 1.2));
    p.setBrush(Qt::NoBrush);
    p.drawRect(a.r);
    f.setPointSizeF(11);
    p.setFont(f);
    p.drawText(QRectF(a.r.left(), a.r.bottom() + 28, a.r.width(), 22), Qt::AlignHCenter, q(xLabel));
    p.save();
    p.translate(a.r.left() - 62, a.r.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-a.r.height() / 2, -22, a.r.height(), 22), Qt::AlignHCenter | Qt::AlignBottom, q(yLabel));
    p.restore();
}

// Lines, dashes and markers of report series inside the axes; `halo` outlines them (on a heat map).
void drawSeries(QPainter& p, const Axes& a, const std::vector<LineSeries>& series, bool logY, bool halo) {
    const auto yOf = [logY](double y) { return logY ? (y > 0.0 ? std::log10(y) : NAN) : y; };
    struct Label {
        QPointF at;
        std::string text;
        QColor color;
    };
    std::vector<Label> labels;
    p.setClipRect(a.r.adjusted(-8, -8, 8, 8));
    for (size_t k = 0; k < series.size(); ++k) {
        const LineSeries& s = series[k];
        const QColor c = kSeriesColors[k % kSeriesColorCount];
        if (s.points) {
            for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
                const double y = yOf(s.y[i]);
                if (!std::isfinite(y) || !std::isfinite(s.x[i])) continue;
                const QPointF pt(a.px(s.x[i]), a.py(y));
                p.setPen(QPen(halo ? Qt::white : Qt::black, 1.5));
                p.setBrush(c);
                p.drawEllipse(pt, 6.5, 6.5);
            }
            continue;
        }
        QPainterPath path;
        bool pen = false;
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            const double y = yOf(s.y[i]);
            if (!std::isfinite(y) || !std::isfinite(s.x[i])) {
                pen = false;
                continue;
            }
            const QPointF pt(a.px(s.x[i]), a.py(y));
            if (pen) path.lineTo(pt); else path.moveTo(pt);
            pen = true;
        }
        p.setBrush(Qt::NoBrush);
        if (halo) {
            p.setPen(QPen(Qt::white, 4.5));
            p.drawPath(path);
        }
        p.setPen(QPen(c, 2.2, s.dashed ? Qt::DashLine : Qt::SolidLine));
        p.drawPath(path);
        if (s.x.size() <= 80 && !s.dashed) {  // short series: show the samples too
            p.setBrush(c);
            p.setPen(Qt::NoPen);
            for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
                const double y = yOf(s.y[i]);
                if (std::isfinite(y) && std::isfinite(s.x[i])) p.drawEllipse(QPointF(a.px(s.x[i]), a.py(y)), 2.6, 2.6);
            }
        }
        // Emphasised points: a larger dot ringed in black. Points of one series that fall within
        // a few pixels of each other share one label, theirs joined.
        std::vector<std::pair<QPointF, std::string>> tags;
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            const double y = yOf(s.y[i]);
            if (!std::isfinite(y) || !std::isfinite(s.x[i])) continue;
            const QPointF pt(a.px(s.x[i]), a.py(y));
            if (i < s.emphasised.size() && s.emphasised[i]) {
                p.setPen(QPen(Qt::black, 1.5));
                p.setBrush(c);
                p.drawEllipse(pt, 6.0, 6.0);
            }
            if (i >= s.labels.size() || s.labels[i].empty()) continue;
            auto near = std::find_if(tags.begin(), tags.end(), [&pt](const auto& t) {
                return std::hypot(t.first.x() - pt.x(), t.first.y() - pt.y()) < 10.0;
            });
            if (near != tags.end())
                near->second += ", " + s.labels[i];
            else
                tags.emplace_back(pt, s.labels[i]);
        }
        for (auto& [pt, text] : tags) labels.push_back({pt, std::move(text), c.darker(130)});
    }
    // The labels last, over every line: each at the first of above-right, below-right,
    // above-left and below-left of its point that stays inside the plot and clear of the labels
    // placed before it (the first, if none is).
    p.setClipping(false);
    const QFont before = p.font();
    QFont lf = before;
    lf.setPointSizeF(8.5);
    p.setFont(lf);
    const QFontMetricsF fm(lf);
    std::vector<QRectF> placed;
    for (const Label& l : labels) {
        const double w = fm.horizontalAdvance(q(l.text)) + 4, h = 16;
        const QRectF options[] = {QRectF(l.at.x() + 5, l.at.y() - 20, w, h),
                                  QRectF(l.at.x() + 5, l.at.y() + 4, w, h),
                                  QRectF(l.at.x() - 5 - w, l.at.y() - 20, w, h),
                                  QRectF(l.at.x() - 5 - w, l.at.y() + 4, w, h)};
        const QRectF* best = nullptr;
        for (const QRectF& r : options) {
            if (!a.r.contains(r)) continue;
            if (std::none_of(placed.begin(), placed.end(),
                             [&r](const QRectF& o) { return o.intersects(r); })) {
                best = &r;
                break;
            }
            if (!best) best = &r;
        }
        if (!best) best = &options[l.at.x() + 5 + w > a.r.right() ? 2 : 0];
        placed.push_back(*best);
        p.setPen(l.color);
        p.drawText(*best, Qt::AlignLeft | Qt::AlignVCenter, q(l.text));
    }
    p.setFont(before);
    p.setClipping(false);
}

void drawLegend(QPainter& p, const Axes& a, const std::vector<LineSeries>& series) {
    if (series.empty()) return;
    QFont f = p.font();
    f.setPointSizeF(10);
    p.setFont(f);
    const QFontMetricsF fm(f);
    double textW = 60;
    for (const LineSeries& s : series) textW = std::max(textW, fm.horizontalAdvance(q(s.name)));
    const double lw = textW + 62, lh = 22.0 * series.size() + 10;
    const QRectF box(a.r.right() - lw - 10, a.r.top() + 10, lw, lh);
    p.setPen(QPen(QColor(120, 120, 120), 1));
    p.setBrush(QColor(255, 255, 255, 235));
    p.drawRect(box);
    for (size_t k = 0; k < series.size(); ++k) {
        const double y = box.top() + 16 + 22.0 * k;
        const QColor c = kSeriesColors[k % kSeriesColorCount];
        if (series[k].points) {
            p.setPen(QPen(Qt::black, 1.5));
            p.setBrush(c);
            p.drawEllipse(QPointF(box.left() + 25, y), 6, 6);
        } else {
            p.setPen(QPen(c, 3, series[k].dashed ? Qt::DashLine : Qt::SolidLine));
            p.drawLine(QPointF(box.left() + 10, y), QPointF(box.left() + 40, y));
        }
        p.setPen(Qt::black);
        p.drawText(QRectF(box.left() + 48, y - 10, lw - 55, 20), Qt::AlignLeft | Qt::AlignVCenter, q(series[k].name));
    }
}

// A vertical colour bar for the colormap over [lo, hi], with its ticks and, rotated beside it,
// its label.
void drawColorBar(QPainter& p, const QRectF& bar, double lo, double hi, const std::string& colorLabel) {
    for (int i = 0; i < 256; ++i) {
        const double t = i / 255.0;
        p.fillRect(QRectF(bar.left(), bar.bottom() - (i + 1) * bar.height() / 256.0, bar.width(), bar.height() / 256.0 + 1),
                   colormap(t));
    }
    p.setPen(QPen(Qt::black, 1));
    p.setBrush(Qt::NoBrush);
    p.drawRect(bar);
    QFont f = p.font();
    f.setPointSizeF(10);
    p.setFont(f);
    const double cs = niceStep(hi - lo, 6);
    for (double v : axisTicks(lo, hi, 6)) {
        const double y = bar.bottom() - (v - lo) / (hi - lo) * bar.height();
        p.drawLine(QPointF(bar.right(), y), QPointF(bar.right() + 5, y));
        p.drawText(QRectF(bar.right() + 7, y - 9, 70, 18), Qt::AlignLeft | Qt::AlignVCenter, tickText(v, cs));
    }
    p.save();
    p.translate(bar.right() + 88, bar.center().y());
    p.rotate(90);
    f.setPointSizeF(11);
    p.setFont(f);
    p.drawText(QRectF(-bar.height() / 2, -2, bar.height(), 22), Qt::AlignHCenter | Qt::AlignTop, q(colorLabel));
    p.restore();
}

}  // namespace

std::vector<double> axisTicks(double lo, double hi, int n) {
    std::vector<double> t;
    const double s = niceStep(hi - lo, n);
    // Counted in whole steps: a range below the values' own resolution (every run with the
    // same error to the last digit) would never advance v += s.
    const double first = std::ceil(lo / s - 1e-9), last = std::floor(hi / s + 1e-9);
    if (!std::isfinite(first) || !std::isfinite(last) || last - first > 10.0 * n + 10.0 ||
        lo + s == lo)
        return {lo};
    const int count = static_cast<int>(last - first);
    for (int i = 0; i <= count; ++i) {
        const double v = (first + i) * s;
        t.push_back(std::abs(v) < 1e-12 * s ? 0.0 : v);
    }
    return t;
}

std::string linePlotPng(const std::vector<LineSeries>& series, const std::string& title, const std::string& xLabel,
                        const std::string& yLabel, const PlotOptions& o) {
    ensureGui();
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
    for (const LineSeries& s : series)
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            double y = s.y[i];
            if (o.logY) y = y > 0.0 ? std::log10(y) : NAN;
            if (!std::isfinite(y) || !std::isfinite(s.x[i])) continue;
            x0 = std::min(x0, s.x[i]);
            x1 = std::max(x1, s.x[i]);
            y0 = std::min(y0, y);
            y1 = std::max(y1, y);
        }
    if (!(x1 >= x0)) x0 = 0.0, x1 = 1.0;
    if (o.xFromZero) x0 = std::min(x0, 0.0);
    if (!(y1 >= y0)) y0 = 0.0, y1 = 1.0;
    if (o.logY) {
        y0 = std::floor(y0);
        y1 = std::ceil(y1);
        if (y1 <= y0) y1 = y0 + 1.0;
    } else {
        if (o.yFromZero) y0 = std::min(y0, 0.0);
        const double pad = 0.06 * std::max(y1 - y0, 1e-9);
        if (!o.yFromZero || y0 < 0.0) y0 -= pad;
        y1 += pad;
    }
    if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
    if (!o.logY && o.equalAspect) {
        const double px = (x1 - x0) / (o.width - 140), py = (y1 - y0) / (o.height - 150);
        if (px > py) {
            const double c = 0.5 * (y0 + y1), h = px * (o.height - 150) / 2;
            y0 = c - h, y1 = c + h;
        } else {
            const double c = 0.5 * (x0 + x1), h = py * (o.width - 140) / 2;
            x0 = c - h, x1 = c + h;
        }
        const double mx = 0.04 * (x1 - x0), my = 0.04 * (y1 - y0);
        x0 -= mx, x1 += mx, y0 -= my, y1 += my;
    }
    QImage img = canvas(o.width, o.height);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawTitle(p, QRectF(0, 8, o.width, 40), title);
    const Axes a{QRectF(100, 60, o.width - 140, o.height - 150), x0, x1, y0, y1};
    drawReportAxes(p, a, xLabel, yLabel, o.logY);
    drawSeries(p, a, series, o.logY, false);
    drawLegend(p, a, series);
    p.end();
    return pngBytes(img);
}

std::string heatMapPng(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& values,
                       const std::string& title, const std::string& xLabel, const std::string& yLabel,
                       const std::string& colorLabel, const std::vector<LineSeries>& overlay, const PlotOptions& o) {
    ensureGui();
    const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
    if (nx < 2 || ny < 2 || values.size() != static_cast<size_t>(nx) * ny)
        throw Failure(ErrorKind::BadInput, "heat map needs at least a 2 x 2 grid");
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double v : values)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi > lo)) hi = lo + 1.0;
    const int w = o.width, h = o.height;
    QImage img = canvas(w, h);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawTitle(p, QRectF(0, 8, w, 40), title);
    const double dx = (xs.back() - xs.front()) / (nx - 1), dy = (ys.back() - ys.front()) / (ny - 1);
    const Axes a{QRectF(100, 60, w - 280, h - 160), xs.front() - dx / 2, xs.back() + dx / 2, ys.front() - dy / 2,
                 ys.back() + dy / 2};
    QImage cells(nx, ny, QImage::Format_RGB32);
    for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix)
            cells.setPixelColor(ix, ny - 1 - iy, colormap((values[static_cast<size_t>(iy) * nx + ix] - lo) / (hi - lo)));
    p.setRenderHint(QPainter::SmoothPixmapTransform, true);
    p.drawImage(a.r, cells);
    drawAxes(p, a, xLabel, yLabel, false);
    drawSeries(p, a, overlay, false, true);
    drawLegend(p, a, overlay);
    const QRectF bar(a.r.right() + 40, a.r.top(), 26, a.r.height());
    drawColorBar(p, bar, lo, hi, colorLabel);
    p.end();
    return pngBytes(img);
}

void writeHeatMapPng(const std::string& path, const std::vector<double>& xs,
                     const std::vector<double>& ys, const std::vector<double>& values,
                     const std::string& title, const std::string& xLabel,
                     const std::string& yLabel, const std::string& colorLabel,
                     const std::vector<std::pair<double, double>>& markers,
                     const std::vector<std::pair<double, double>>& wrongMarkers) {
    ensureGui();
    const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
    if (nx < 2 || ny < 2 || values.size() != static_cast<size_t>(nx) * ny)
        throw Failure(ErrorKind::BadInput, path + ": heat map needs at least a 2 x 2 grid");
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double v : values)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi > lo)) hi = lo + 1.0;
    QImage img = canvas(1100, 820);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawTitle(p, QRectF(0, 8, 1100, 40), title);
    const double dx = (xs.back() - xs.front()) / (nx - 1), dy = (ys.back() - ys.front()) / (ny - 1);
    Axes a{QRectF(100, 60, 820, 660), xs.front() - dx / 2, xs.back() + dx / 2, ys.front() - dy / 2, ys.back() + dy / 2};
    QImage cells(nx, ny, QImage::Format_RGB32);
    for (int iy = 0; iy < ny; ++iy)
        for (int ix = 0; ix < nx; ++ix)
            cells.setPixelColor(ix, ny - 1 - iy, colormap((values[static_cast<size_t>(iy) * nx + ix] - lo) / (hi - lo)));
    p.setRenderHint(QPainter::SmoothPixmapTransform, false);
    p.drawImage(a.r, cells);
    drawAxes(p, a, xLabel, yLabel, false);
    for (const auto& m : markers) {
        const QPointF c(a.px(m.first), a.py(m.second));
        for (int pass = 0; pass < 2; ++pass) {
            p.setPen(QPen(pass == 0 ? Qt::black : Qt::white, pass == 0 ? 4.0 : 2.0));
            p.drawLine(c + QPointF(-7, -7), c + QPointF(7, 7));
            p.drawLine(c + QPointF(-7, 7), c + QPointF(7, -7));
        }
    }
    for (const auto& m : wrongMarkers) {
        const QPointF c(a.px(m.first), a.py(m.second));
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(Qt::black, 4.0));
        p.drawEllipse(c, 7.0, 7.0);
        p.setPen(QPen(QColor(255, 80, 80), 2.0));
        p.drawEllipse(c, 7.0, 7.0);
    }
    if (!markers.empty() || !wrongMarkers.empty()) {
        QFont lf = p.font();
        lf.setPointSizeF(10);
        p.setFont(lf);
        p.setPen(Qt::black);
        p.drawText(QRectF(a.r.left(), a.r.bottom() + 52, a.r.width(), 20), Qt::AlignHCenter,
                   wrongMarkers.empty() ? "x: local minima"
                                        : "x: minima (needle toward the target)    o: wrong-way minima (discarded)");
    }
    // Colour bar with its own ticks and label.
    const QRectF bar(960, 60, 26, 660);
    drawColorBar(p, bar, lo, hi, colorLabel);
    p.end();
    save(img, path);
}

void writeLinePlotPng(const std::string& path, const std::vector<LineSeries>& series,
                      const std::string& title, const std::string& xLabel,
                      const std::string& yLabel, const std::vector<LineDecoration>& decorations) {
    static const LineDecoration none;
    auto deco = [&](size_t k) -> const LineDecoration& {
        return k < decorations.size() ? decorations[k] : none;
    };
    ensureGui();
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = 0.0, y1 = -HUGE_VAL;
    for (const LineSeries& s : series)
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!std::isfinite(s.y[i])) continue;
            x0 = std::min(x0, s.x[i]);
            x1 = std::max(x1, s.x[i]);
            y0 = std::min(y0, s.y[i]);
            y1 = std::max(y1, s.y[i]);
        }
    if (!(x1 > x0)) x1 = x0 + 1.0;
    if (!(y1 > y0)) y1 = y0 + 1.0;
    y1 += 0.05 * (y1 - y0);
    QImage img = canvas(1100, 720);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawTitle(p, QRectF(0, 8, 1100, 40), title);
    Axes a{QRectF(100, 60, 960, 570), x0, x1, y0, y1};
    drawAxes(p, a, xLabel, yLabel, true);
    static const QColor colors[] = {QColor(31, 119, 180), QColor(255, 127, 14), QColor(44, 160, 44), QColor(214, 39, 40)};
    p.setClipRect(a.r);
    // Shaded x ranges: each run of shaded points marked by a strip of the series' colour along
    // the top of the plot (the k-th series' strip below the (k-1)-th), over the cells of its
    // points (half-way to the neighbours); the line itself is drawn thin and dashed there, so
    // the curve says where it is not to be read as a solution without covering the others.
    bool anyShade = false;
    const double strip = 9.0;
    for (size_t k = 0; k < series.size(); ++k) {
        const LineSeries& s = series[k];
        const LineDecoration& d = deco(k);
        const size_t n = std::min(s.x.size(), d.shaded.size());
        for (size_t i = 0; i < n;) {
            if (!d.shaded[i]) {
                ++i;
                continue;
            }
            size_t j = i;
            while (j + 1 < n && d.shaded[j + 1]) ++j;
            const double lo = i > 0 ? 0.5 * (s.x[i - 1] + s.x[i]) : s.x[i];
            const double hi = j + 1 < s.x.size() ? 0.5 * (s.x[j] + s.x[j + 1]) : s.x[j];
            QColor c = colors[k % 4];
            c.setAlpha(150);
            p.fillRect(QRectF(QPointF(a.px(lo), a.r.top() + 2 + (strip + 2) * k),
                              QPointF(a.px(hi), a.r.top() + 2 + (strip + 2) * k + strip)),
                       c);
            anyShade = true;
            i = j + 1;
        }
    }
    for (size_t k = 0; k < series.size(); ++k) {
        const LineSeries& s = series[k];
        const std::vector<char>& shaded = deco(k).shaded;
        // Two paths: the plain part and the shaded part, each broken where the other begins
        // (they share the joining segment's end points, so the curve stays continuous).
        QPainterPath plain, marked;
        int last = -1;  // 0 plain, 1 marked, -1 pen up
        QPointF prev;
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!std::isfinite(s.y[i])) {
                last = -1;
                continue;
            }
            const QPointF pt(a.px(s.x[i]), a.py(s.y[i]));
            const int now = i < shaded.size() && shaded[i] ? 1 : 0;
            QPainterPath& path = now ? marked : plain;
            if (last == now) {
                path.lineTo(pt);
            } else {
                path.moveTo(last == -1 ? pt : prev);
                if (last != -1) path.lineTo(pt);
            }
            last = now;
            prev = pt;
        }
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(colors[k % 4], 2.2));
        p.drawPath(plain);
        QPen dashed(colors[k % 4], 1.6, Qt::DashLine);
        p.setPen(dashed);
        p.drawPath(marked);
    }
    // Labelled points: a filled dot on the line and its label above it.
    {
        QFont mf = p.font();
        mf.setPointSizeF(9.5);
        p.setFont(mf);
        for (size_t k = 0; k < series.size(); ++k)
            for (const LineDecoration::Mark& m : deco(k).marks) {
                if (!std::isfinite(m.x) || !std::isfinite(m.y)) continue;
                const QPointF c(a.px(m.x), a.py(m.y));
                p.setPen(QPen(Qt::black, 1.2));
                p.setBrush(colors[k % 4]);
                p.drawEllipse(c, 5.5, 5.5);
                p.setPen(Qt::black);
                const QRectF tr(c.x() - 110, c.y() - 30, 220, 20);
                p.fillRect(tr.adjusted(62, 3, -62, -3), QColor(255, 255, 255, 170));
                p.drawText(tr, Qt::AlignHCenter | Qt::AlignVCenter, q(m.label));
            }
    }
    p.setClipping(false);
    // Legend, top right inside the plot.
    QFont f = p.font();
    f.setPointSizeF(10);
    p.setFont(f);
    std::vector<size_t> shadeRows;
    for (size_t k = 0; anyShade && k < series.size(); ++k)
        if (!deco(k).shadedName.empty()) shadeRows.push_back(k);
    const double lw = shadeRows.empty() ? 300 : 340,
                 lh = 22.0 * (series.size() + shadeRows.size()) + 10;
    const double below =
        anyShade ? (strip + 2) * static_cast<double>(series.size()) : 0.0;  // the strips
    const QRectF box(a.r.right() - lw - 10, a.r.top() + 10 + below, lw, lh);
    p.setPen(QPen(QColor(120, 120, 120), 1));
    p.setBrush(QColor(255, 255, 255, 230));
    p.drawRect(box);
    for (size_t k = 0; k < series.size(); ++k) {
        const double y = box.top() + 16 + 22.0 * k;
        p.setPen(QPen(colors[k % 4], 3));
        p.drawLine(QPointF(box.left() + 10, y), QPointF(box.left() + 40, y));
        p.setPen(Qt::black);
        p.drawText(QRectF(box.left() + 48, y - 10, lw - 55, 20), Qt::AlignLeft | Qt::AlignVCenter, q(series[k].name));
    }
    for (size_t r = 0; r < shadeRows.size(); ++r) {
        const size_t k = shadeRows[r];
        const double y = box.top() + 16 + 22.0 * (series.size() + r);
        QColor c = colors[k % 4];
        c.setAlpha(150);
        p.fillRect(QRectF(box.left() + 10, y - 8, 30, 5), c);
        p.setPen(QPen(colors[k % 4], 1.6, Qt::DashLine));
        p.drawLine(QPointF(box.left() + 10, y + 3), QPointF(box.left() + 40, y + 3));
        p.setPen(Qt::black);
        p.drawText(QRectF(box.left() + 48, y - 10, lw - 55, 20), Qt::AlignLeft | Qt::AlignVCenter,
                   q(deco(k).shadedName));
    }
    p.end();
    save(img, path);
}

void writeStackedPng(const std::string& path, const std::vector<std::string>& pngs) {
    ensureGui();
    std::vector<QImage> images;
    int w = 0, h = 0;
    for (const std::string& b : pngs) {
        QImage img;
        if (!img.loadFromData(reinterpret_cast<const uchar*>(b.data()), static_cast<int>(b.size()),
                              "PNG"))
            throw Failure(ErrorKind::Io, "cannot decode a PNG image");
        w = std::max(w, img.width());
        h += img.height();
        images.push_back(img);
    }
    QImage out = canvas(std::max(w, 1), std::max(h, 1));
    QPainter p(&out);
    int y = 0;
    for (const QImage& img : images) {
        p.drawImage(0, y, img);
        y += img.height();
    }
    p.end();
    save(out, path);
}

void writeHistogramsPng(const std::string& path, const std::vector<HistogramPanel>& panels,
                        const std::string& title) {
    ensureGui();
    const int cols = 2, rows = static_cast<int>((panels.size() + 1) / 2);
    const int pw = 620, ph = 360;
    QImage img = canvas(cols * pw, rows * ph + 50);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawTitle(p, QRectF(0, 6, cols * pw, 40), title);
    for (size_t k = 0; k < panels.size(); ++k) {
        const HistogramPanel& h = panels[k];
        const double ox = (k % cols) * pw, oy = 50 + (k / cols) * ph;
        std::vector<double> v;
        for (double x : h.values)
            if (std::isfinite(x)) v.push_back(x);
        std::sort(v.begin(), v.end());
        QFont f = p.font();
        f.setPointSizeF(11);
        f.setBold(true);
        p.setFont(f);
        p.setPen(Qt::black);
        p.drawText(QRectF(ox, oy, pw, 24), Qt::AlignHCenter, q(h.title));
        f.setBold(false);
        p.setFont(f);
        if (v.empty()) {
            p.drawText(QRectF(ox, oy + 100, pw, 30), Qt::AlignHCenter, "no data");
            continue;
        }
        int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(v.size()))), 5, 40);
        double lo = v.front(), hi = v.back();
        bool integers = true;
        for (double x : v) integers = integers && std::abs(x - std::round(x)) < 1e-9;
        if (integers && hi - lo <= 60) {  // counts: one bar per value
            lo -= 0.5;
            hi += 0.5;
            bins = static_cast<int>(std::lround(hi - lo));
        } else if (!(hi - lo > 1e-9 * std::max(std::abs(lo), std::abs(hi)))) {
            // One value (to the last few digits: a noise-free tracker's runs)
            lo -= 0.5;
            hi += 0.5;
        }
        std::vector<int> count(static_cast<size_t>(bins), 0);
        for (double x : v) count[static_cast<size_t>(std::min(bins - 1, static_cast<int>((x - lo) / (hi - lo) * bins)))]++;
        const int cmax = *std::max_element(count.begin(), count.end());
        Axes a{QRectF(ox + 85, oy + 30, pw - 115, ph - 110), lo, hi, 0.0, cmax * 1.1};
        for (int b = 0; b < bins; ++b) {
            const double xa = lo + (hi - lo) * b / bins, xb = lo + (hi - lo) * (b + 1) / bins;
            const QRectF bar(QPointF(a.px(xa), a.py(count[static_cast<size_t>(b)])), QPointF(a.px(xb), a.py(0)));
            p.fillRect(bar, QColor(31, 119, 180));
            p.setPen(QPen(Qt::white, 1));
            p.drawRect(bar);
        }
        const double med = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        p.setPen(QPen(QColor(214, 39, 40), 2, Qt::DashLine));
        p.drawLine(QPointF(a.px(med), a.r.top()), QPointF(a.px(med), a.r.bottom()));
        p.setPen(QColor(214, 39, 40));
        p.drawText(QRectF(a.r.left(), a.r.top() + 2, a.r.width() - 6, 18), Qt::AlignRight,
                   QString("median %1").arg(med, 0, 'g', 4));
        drawAxes(p, a, h.xLabel, "runs", false);
    }
    p.end();
    save(img, path);
}

}  // namespace vrcm::cli
