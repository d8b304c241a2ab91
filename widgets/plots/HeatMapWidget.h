#pragma once
// The alpha-beta heat map: a heuristic sampled over a grid of the rotation stage's two
// angles, with the search path drawn on it as it goes (start ring, path, current point) and
// optional markers (e.g. the solutions). Values arrive through setters; the widget only
// draws. Colours follow a perceptually uniform map (viridis), linear in the value, with a
// labelled colour bar; one degree is as long across as up.
#include <QFont>
#include <QPointF>
#include <QRectF>
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>

namespace vrcm {

struct HeatMapData {
    double xMin = -90, xMax = 90;  // first angle (columns), e.g. alpha in degrees
    double yMin = -90, yMax = 90;  // second angle (rows), e.g. beta in degrees
    int nx = 0, ny = 0;
    QVector<double> values;        // row-major: values[j * nx + i] at (x_i, y_j); NaN = no value
    QString xLabel = QStringLiteral("α (°)");
    QString yLabel = QStringLiteral("β (°)");
    QString title;
};

class HeatMapWidget : public QWidget {
    Q_OBJECT
public:
    explicit HeatMapWidget(QWidget* parent = nullptr);
    ~HeatMapWidget() override;

    // Replaces the grid; false (and nothing changes) when the sizes do not match.
    bool setData(const HeatMapData& data);
    void clearData();
    bool hasData() const;
    void setPath(const QVector<QPointF>& path);
    void appendPathPoint(const QPointF& p);
    void clearPath();
    int pathLength() const;
    void setMarkers(const QVector<QPointF>& markers, const QString& legend);
    // Widget position of a data point (x, y), for tests and overlays.
    QPointF dataToWidget(const QPointF& p) const;
    // Colour the map gives a value (for tests).
    QColor colourFor(double value) const;
    // The header above the plot, in widget coordinates: where the title is drawn (in
    // titleFont(), word-wrapped only when the widget is too narrow for one line) and the
    // markers' legend (empty without markers). They never overlap, and both lie inside the
    // widget.
    QRectF titleRect() const;
    QRectF legendRect() const;
    QFont titleFont() const;
    QString title() const;  // "" without data

    QSize sizeHint() const override;
    QSize minimumSizeHint() const override;

protected:
    QRectF plotRect() const;
    void paintEvent(QPaintEvent*) override;
    void mouseMoveEvent(QMouseEvent* e) override;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
