#pragma once
// PNG plots for the study commands, drawn with QPainter on a QImage on Qt's offscreen platform
// (QT_QPA_PLATFORM=offscreen is set when unset, so no X display is needed). Every writer
// draws a title, labelled axes with ticks and, where it applies, a legend or colour bar, and
// writes the file atomically (no partial file on failure: a Failure naming the path).
#include <string>
#include <utility>
#include <vector>

namespace vrcm::cli {

struct LineSeries {
    std::string name;
    std::vector<double> x, y;
    bool dashed = false;  // report plots: a bound, a reference
    bool points = false;  // report plots: markers only (entry, target, start, end)
    // Report plots: a label beside each point (index i: the point's; empty: none), and the
    // points drawn larger where `emphasised` is set (e.g. a default operating point).
    std::vector<std::string> labels = {};
    std::vector<char> emphasised = {};
};

// What writeLinePlotPng draws with the series of the same index: x ranges marked (shaded[i]:
// the cell of the series' point i, e.g. where the needle points the wrong way) by a strip in
// the series' colour along the top of the plot and the line drawn dashed there, named in the
// legend by shadedName; and labelled points on the line.
struct LineDecoration {
    std::vector<char> shaded;
    std::string shadedName;
    struct Mark {
        double x = 0.0, y = 0.0;
        std::string label;
    };
    std::vector<Mark> marks;
};

// Report plots (linePlotPng, heatMapPng): size, a logarithmic y axis (non-positive values are
// left out), equal scales on both axes (a plan view), and whether the y and x axes start at 0.
struct PlotOptions {
    int width = 1100;
    int height = 720;
    bool logY = false;
    bool equalAspect = false;
    bool yFromZero = true;
    bool xFromZero = false;
};

struct HistogramPanel {
    std::string title;
    std::string xLabel;
    std::vector<double> values;
};

// values: row-major, values[iy * xs.size() + ix]; NaN cells are drawn grey. markers: points
// drawn as white crosses (e.g. the heuristic's minima); wrongMarkers as red circles (the
// wrong-way minima).
void writeHeatMapPng(const std::string& path, const std::vector<double>& xs,
                     const std::vector<double>& ys, const std::vector<double>& values,
                     const std::string& title, const std::string& xLabel,
                     const std::string& yLabel, const std::string& colorLabel,
                     const std::vector<std::pair<double, double>>& markers = {},
                     const std::vector<std::pair<double, double>>& wrongMarkers = {});

void writeLinePlotPng(const std::string& path, const std::vector<LineSeries>& series,
                      const std::string& title, const std::string& xLabel,
                      const std::string& yLabel,
                      const std::vector<LineDecoration>& decorations = {});

// The PNG bytes of a line plot, for a page that embeds them (vrcm report). Up to ten series,
// each in its own colour; NaN values break a line.
std::string linePlotPng(const std::vector<LineSeries>& series, const std::string& title,
                        const std::string& xLabel, const std::string& yLabel,
                        const PlotOptions& options = {});

// The PNG bytes of a heat map (as writeHeatMapPng) with lines and markers drawn over it (a
// search path, its start and end).
std::string heatMapPng(const std::vector<double>& xs, const std::vector<double>& ys,
                       const std::vector<double>& values, const std::string& title,
                       const std::string& xLabel, const std::string& yLabel,
                       const std::string& colorLabel, const std::vector<LineSeries>& overlay,
                       const PlotOptions& options = {});

// PNG images (e.g. from linePlotPng) one below the other, as one PNG file.
void writeStackedPng(const std::string& path, const std::vector<std::string>& pngs);

// Axis ticks over [lo, hi]: 1, 2 or 5 times a power of ten apart, about n of them; {lo} alone
// when the range is below the values' own resolution.
std::vector<double> axisTicks(double lo, double hi, int n);

// A grid of histograms (2 columns), one per panel, with the median marked.
void writeHistogramsPng(const std::string& path, const std::vector<HistogramPanel>& panels,
                        const std::string& title);

}  // namespace vrcm::cli
