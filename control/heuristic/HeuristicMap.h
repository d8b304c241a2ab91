#pragma once
// The heuristic over the rotation stage's alpha-beta grid: the article's Figure 6 (and the
// alpha sweeps of its Figure 5) for `vrcm landscape`, and the planner's view of the search
// space. One computation for both, from a plain needle model: a function giving the needle
// (tip and base, TRACKER frame, depth 0) at given rotation-stage angles, built by the caller
// from its kinematics. Noise-free; no device types.
//
// The cross product depends on the needle's orientation only, so it is evaluated on the
// needle as the function gives it. The distance metric d_normal (the target's distance from
// the needle line) depends on where the tip is, so the map says where the Cartesian stage
// keeps it:
//   TipHeld::AtEntry     the tip on the entry at every angle (the Virtual RCM condition the
//                        fine phase keeps by compensating): what the fine phase minimises,
//                        d_normal = |target - entry| sin(theta) on the right side, minima at
//                        the alignment solutions. The planner shows this.
//   TipHeld::StageFixed  the stage stays where it puts the tip on the entry at the start
//                        angles and does not compensate: the off-fulcrum tip leaves the entry
//                        as the angles change, which makes the metric's minima shallow and
//                        displaced (the article's point against it). `vrcm landscape` shows
//                        this, with d, the tip's distance from the entry, beside it.
#include <functional>
#include <vector>

#include "control/heuristic/Heuristic.h"

namespace vrcm {

// The needle at rotation-stage angles (deg): tip and base in the tracker frame.
using NeedleAtAngles = std::function<NeedleMeasurement(double alphaDeg, double betaDeg)>;

enum class TipHeld { AtEntry, StageFixed };

struct HeuristicMapSpec {
    HeuristicKind kind = HeuristicKind::Cross;
    bool raw = false;  // cross: the article's |(base - tip) x (entry - target)| (mm^2), not sin
    TipHeld tip = TipHeld::AtEntry;
    double startAlphaDeg = 0.0;  // StageFixed: the angles at which the tip is on the entry
    double startBetaDeg = 0.0;
};

struct HeuristicMap {
    std::vector<double> alphaDeg;  // the grid's axes
    std::vector<double> betaDeg;
    // At (alpha_i, beta_j), index j * nAlpha() + i: the value (sin theta, mm^2 or d_normal mm),
    // whether the needle points the wrong way there, and d (mm) the tip's distance from the entry.
    std::vector<double> values;
    std::vector<char> wrongWay;
    std::vector<double> tipToEntryMm;
    int nAlpha() const { return static_cast<int>(alphaDeg.size()); }
    int nBeta() const { return static_cast<int>(betaDeg.size()); }
    double at(int i, int j) const { return values[static_cast<std::size_t>(j) * alphaDeg.size() + i]; }
};

// Grid axes: n points from `from` to `to` inclusive, or n points from `from` by `step`.
std::vector<double> axisByCount(double from, double to, int n);
std::vector<double> axisByStep(double from, double step, int n);

// The heuristic on the grid alphaDeg x betaDeg.
HeuristicMap heuristicMap(const NeedleAtAngles& needle, const Plan& plan, const HeuristicMapSpec& spec,
                          const std::vector<double>& alphaDeg, const std::vector<double>& betaDeg);

// The grid's local minima (8-neighbourhood; `periodic`: the axes span 360 deg and the last
// row and column repeat the first) within the lowest `fraction` of the value range, lowest
// first, at most `maxCount`.
struct MapMinimum {
    double alphaDeg = 0.0, betaDeg = 0.0, value = 0.0;
    bool wrongWay = false;
};
std::vector<MapMinimum> localMinima(const HeuristicMap& map, bool periodic, double fraction = 0.25,
                                    std::size_t maxCount = 12);

// An alpha sweep (the article's Figure 5): the local minima along alpha of row `betaIndex`
// (a point no higher than both neighbours and lower than at least one, or the lowest of a
// flat run; `periodic`: the axis spans 360 deg and its last point repeats the first), in
// alpha order, each with its wrong-way flag. A wrong-way minimum is where the needle points
// base toward the target: the search discards it, so it is no "minimum" of the alignment.
std::vector<MapMinimum> sweepMinima(const HeuristicMap& map, int betaIndex, bool periodic);
// The lowest right-way minimum of a sweep's minima; NaN value when every one is wrong-way.
MapMinimum lowestRightWay(const std::vector<MapMinimum>& minima);

}  // namespace vrcm
