#include "control/workflow/RunTypes.h"

#include <cmath>
#include <functional>
#include <sstream>

namespace vrcm {

const char* toString(WorkflowKind k) {
    switch (k) {
        case WorkflowKind::AlignMove: return "align-move";
        case WorkflowKind::VirtualRcm: return "virtual-rcm";
        case WorkflowKind::Hybrid: return "hybrid";
    }
    return "?";
}

const char* toString(StrategyKind k) {
    switch (k) {
        case StrategyKind::Fixed: return "fixed";
        case StrategyKind::Adaptive: return "adaptive";
        case StrategyKind::Jacobian: return "jacobian";
    }
    return "?";
}

const char* toString(HeuristicKind k) {
    switch (k) {
        case HeuristicKind::Cross: return "cross";
        case HeuristicKind::Distance: return "distance";
    }
    return "?";
}

const std::vector<WorkflowKind>& allWorkflows() {
    static const std::vector<WorkflowKind> v{WorkflowKind::AlignMove, WorkflowKind::VirtualRcm,
                                             WorkflowKind::Hybrid};
    return v;
}
const std::vector<StrategyKind>& allStrategies() {
    static const std::vector<StrategyKind> v{StrategyKind::Fixed, StrategyKind::Adaptive,
                                             StrategyKind::Jacobian};
    return v;
}
const std::vector<HeuristicKind>& allHeuristics() {
    static const std::vector<HeuristicKind> v{HeuristicKind::Cross, HeuristicKind::Distance};
    return v;
}

namespace {
template <class E>
std::optional<E> fromString(const std::string& s, const std::vector<E>& all) {
    for (E e : all)
        if (s == toString(e)) return e;
    return std::nullopt;
}
}  // namespace

std::optional<WorkflowKind> workflowFromString(const std::string& s) {
    return fromString(s, allWorkflows());
}
std::optional<StrategyKind> strategyFromString(const std::string& s) {
    return fromString(s, allStrategies());
}
std::optional<HeuristicKind> heuristicFromString(const std::string& s) {
    return fromString(s, allHeuristics());
}

const char* toString(RunStatus s) {
    switch (s) {
        case RunStatus::Running: return "running";
        case RunStatus::Ok: return "ok";
        case RunStatus::NotConverged: return "not-converged";
        case RunStatus::TrackerLost: return "tracker-lost";
        case RunStatus::Limit: return "limit";
        case RunStatus::NotEnabled: return "not-enabled";
        case RunStatus::Fault: return "fault";
        case RunStatus::Stopped: return "stopped";
        case RunStatus::Estop: return "estop";
        case RunStatus::BadInput: return "bad-input";
        case RunStatus::CalibrationFailed: return "calibration-failed";
    }
    return "?";
}

// ---- parameter table ----------------------------------------------------------------------

namespace {

struct Entry {
    ParameterInfo info;
    std::function<double(const RunParameters&)> get;
    std::function<void(RunParameters&, double)> set;
};

#define VRCM_DOUBLE(KEY, MEMBER, LABEL, UNIT, LO, HI, HELP)                              \
    Entry {                                                                              \
        ParameterInfo{KEY, LABEL, UNIT, LO, HI, RunParameters{}.MEMBER, false, HELP},    \
            [](const RunParameters& p) { return static_cast<double>(p.MEMBER); },        \
            [](RunParameters& p, double v) { p.MEMBER = v; }                             \
    }
#define VRCM_INT(KEY, MEMBER, LABEL, UNIT, LO, HI, HELP)                                        \
    Entry {                                                                                     \
        ParameterInfo{KEY, LABEL, UNIT, LO, HI, static_cast<double>(RunParameters{}.MEMBER),   \
                      true, HELP},                                                              \
            [](const RunParameters& p) { return static_cast<double>(p.MEMBER); },               \
            [](RunParameters& p, double v) { p.MEMBER = static_cast<int>(std::lround(v)); }     \
    }

const std::vector<Entry>& entries() {
    static const std::vector<Entry> all = {
        VRCM_INT("sensing.samples", sensing.samples, "Samples per reading", "", 1, 2000,
                 "tracker samples averaged per reading in free-space search phases"),
        VRCM_INT("sensing.fineSamples", sensing.fineSamples, "Samples per fine reading", "", 1,
                 5000, "samples averaged per reading while the tip is at the entry (at most)"),
        VRCM_INT("sensing.finalSamples", sensing.finalSamples, "Samples per final reading", "",
                 1, 10000, "samples averaged in the final verification readings (at most)"),
        VRCM_INT("sensing.minSamples", sensing.minSamples, "Minimum samples", "", 1, 100,
                 "a reading may end early after this many samples"),
        VRCM_DOUBLE("sensing.fineStdErrDeg", sensing.fineStdErrDeg,
                    "Search orientation standard error", "deg", 1e-9, 10,
                    "search and fine readings end once their orientation standard error is below this"),
        VRCM_DOUBLE("sensing.fineStdErrMm", sensing.fineStdErrMm, "Search position standard error",
                    "mm", 1e-9, 10,
                    "search and fine readings end once their position standard error is below this"),
        VRCM_DOUBLE("sensing.targetStdErrDeg", sensing.targetStdErrDeg,
                    "Final orientation standard error", "deg", 1e-9, 10,
                    "final readings end once their orientation standard error is below this"),
        VRCM_DOUBLE("sensing.targetStdErrMm", sensing.targetStdErrMm,
                    "Final position standard error", "mm", 1e-9, 10,
                    "final readings end once their position standard error is below this"),
        VRCM_DOUBLE("sensing.timeoutS", sensing.timeoutS, "Tracker timeout", "s", 1e-3, 60,
                    "no OK sample for this long ends the run as tracker-lost"),
        VRCM_DOUBLE("fixed.incrementDeg", fixed.incrementDeg, "Fixed increment", "deg", 0.01, 20,
                    "the fixed strategy's joint increment"),
        VRCM_INT("fixed.halvings", fixed.halvings, "Fixed halvings", "", 0, 30,
                 "halve the increment this many times after convergence"),
        VRCM_DOUBLE("adaptive.initialDeg", adaptive.initialDeg, "Adaptive first increment cap",
                    "deg", 0.01, 90, "cap on the very first increment of each joint"),
        VRCM_DOUBLE("adaptive.growFactor", adaptive.growFactor, "Adaptive growth", "", 1, 10,
                    "increment multiplier after an improving move"),
        VRCM_DOUBLE("adaptive.shrinkFactor", adaptive.shrinkFactor, "Adaptive shrink", "", 0.05,
                    0.99, "increment multiplier after a worsening move"),
        VRCM_DOUBLE("adaptive.maxDeg", adaptive.maxDeg, "Adaptive maximum increment", "deg",
                    0.01, 90, "cap on one increment"),
        VRCM_DOUBLE("adaptive.minDeg", adaptive.minDeg, "Adaptive minimum increment", "deg",
                    1e-9, 10, "smallest increment; the search ends below this misalignment"),
        VRCM_DOUBLE("adaptive.gainNear", adaptive.gainNear, "Adaptive gain near the goal", "",
                    0.01, 2, "increment per degree of misalignment close to the solution"),
        VRCM_DOUBLE("adaptive.gainFar", adaptive.gainFar, "Adaptive gain far from the goal", "",
                    0.01, 2, "increment per degree of misalignment far from the solution"),
        VRCM_DOUBLE("adaptive.gainSlope", adaptive.gainSlope, "Adaptive gain slope", "1/deg", 0,
                    10, "slope of the gain at zero misalignment (vpAdaptiveGain)"),
        VRCM_DOUBLE("jacobian.probeDeg", jacobian.probeDeg, "Probe size", "deg", 0.01, 30,
                    "size of each probing motion that estimates the Jacobian"),
        VRCM_DOUBLE("jacobian.trustRadiusDeg", jacobian.trustRadiusDeg, "Trust radius", "deg",
                    0.01, 90, "initial and maximal length of one Gauss-Newton step"),
        VRCM_DOUBLE("jacobian.damping", jacobian.damping, "Damping", "", 0, 1,
                    "Levenberg damping relative to trace(J^T J)/2"),
        VRCM_DOUBLE("jacobian.toleranceDeg", jacobian.toleranceDeg, "Tolerance", "deg", 1e-9, 10,
                    "converged when the next step is shorter than this"),
        VRCM_DOUBLE("jacobian.noiseFactor", jacobian.noiseFactor, "Noise factor", "", 0, 10,
                    "... or shorter than this many standard errors of the reading"),
        VRCM_DOUBLE("excursionBoundMm", excursionBoundMm, "Excursion bound", "mm", 0.05, 50,
                    "bound on the tip's excursion from the entry before compensation"),
        VRCM_DOUBLE("maxLeverMm", maxLeverMm, "Maximum tip lever", "mm", 1, 2000,
                    "prior bound on the tip's distance from a rotation axis (first steps)"),
        VRCM_DOUBLE("excursionSafetyFactor", excursionSafetyFactor, "Excursion safety factor",
                    "", 1, 10, "margin on the estimated tip lever"),
        VRCM_DOUBLE("maxStepDeg", maxStepDeg, "Maximum rotation step", "deg", 0.01, 90,
                    "cap on one rotation command in free space"),
        VRCM_DOUBLE("coarseToleranceDeg", coarseToleranceDeg, "Coarse tolerance", "deg", 1e-6,
                    20, "Hybrid: the coarse phase ends at this tolerance"),
        VRCM_DOUBLE("entryToleranceMm", entryToleranceMm, "Entry tolerance", "mm", 1e-6, 10,
                    "the tip is at the entry within this distance"),
        VRCM_INT("maxEntryMoves", maxEntryMoves, "Maximum entry moves", "", 1, 20,
                 "Cartesian moves allowed to reach the entry"),
        VRCM_DOUBLE("depthToleranceMm", depthToleranceMm, "Depth tolerance", "mm", 0, 20,
                    "the depth check corrects only a larger error"),
        VRCM_INT("maxRotationSteps", maxRotationSteps, "Maximum rotation steps", "", 1, 100000,
                 "alignment gives up after this many rotations"),
        VRCM_DOUBLE("acceptAngleDeg", acceptAngleDeg, "Acceptable misalignment", "deg", 0.001, 180,
                    "insert only if the final reading shows at most this misalignment"),
    };
    return all;
}
#undef VRCM_DOUBLE
#undef VRCM_INT

const Entry* findEntry(const std::string& key) {
    for (const Entry& e : entries())
        if (e.info.key == key) return &e;
    return nullptr;
}

std::string rangeMessage(const ParameterInfo& i, double v) {
    std::ostringstream os;
    os << i.key << ": " << v << " is outside [" << i.minValue << ", " << i.maxValue << "]";
    return os.str();
}

}  // namespace

const std::vector<ParameterInfo>& runParameterInfo() {
    static const std::vector<ParameterInfo> infos = [] {
        std::vector<ParameterInfo> v;
        for (const Entry& e : entries()) v.push_back(e.info);
        return v;
    }();
    return infos;
}

std::optional<double> getParameter(const RunParameters& p, const std::string& key) {
    const Entry* e = findEntry(key);
    if (!e) return std::nullopt;
    return e->get(p);
}

std::string setParameter(RunParameters& p, const std::string& key, double value) {
    const Entry* e = findEntry(key);
    if (!e) return key + ": unknown parameter";
    if (!std::isfinite(value) || value < e->info.minValue || value > e->info.maxValue)
        return rangeMessage(e->info, value);
    if (e->info.integer && std::abs(value - std::round(value)) > 1e-9)
        return e->info.key + ": must be an integer";
    e->set(p, value);
    return {};
}

std::string validate(const RunParameters& p) {
    for (const Entry& e : entries()) {
        const double v = e.get(p);
        if (!std::isfinite(v) || v < e.info.minValue || v > e.info.maxValue)
            return rangeMessage(e.info, v);
    }
    if (p.adaptive.gainFar > p.adaptive.gainNear)
        return "adaptive.gainFar: must not exceed adaptive.gainNear (the gain decreases with the error)";
    if (p.workflow == WorkflowKind::AlignMove && p.heuristic == HeuristicKind::Distance)
        return "heuristic: the distance metric needs the tip at the entry; align-move aligns "
               "away from the patient (use cross, or the virtual-rcm / hybrid workflow)";
    return {};
}

}  // namespace vrcm
