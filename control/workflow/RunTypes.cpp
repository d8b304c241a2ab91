#include "control/workflow/RunTypes.h"

#include "control/search/StrategyRegistry.h"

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

const char* toString(const StrategyName& s) { return s.str().c_str(); }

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
std::vector<StrategyName> allStrategies() {
    std::vector<StrategyName> v;
    for (const StrategyInfo& s : registeredStrategies()) v.emplace_back(s.name);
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
std::optional<StrategyName> strategyFromString(const std::string& s) {
    if (!findStrategy(s)) return std::nullopt;
    return StrategyName(s);
}
std::optional<HeuristicKind> heuristicFromString(const std::string& s) {
    return fromString(s, allHeuristics());
}

const char* toString(ReadPurpose p) {
    switch (p) {
        case ReadPurpose::Search:
            return "coarse";
        case ReadPurpose::Entry:
            return "fine";
        case ReadPurpose::Final:
            return "final";
        case ReadPurpose::Check:
            return "post_insertion";
    }
    return "?";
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
        case RunStatus::TrackerFrozen: return "tracker-frozen";
        case RunStatus::TrackerJump: return "tracker-jump";
        case RunStatus::MotionMismatch: return "motion-mismatch";
        case RunStatus::TrackerInvalid: return "tracker-invalid";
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

// Before the strategies' parameters.
const std::vector<Entry>& sensingEntries() {
    static const std::vector<Entry> all = {
        VRCM_INT("sensing.samples", sensing.samples, "Samples per reading", "", 1, 2000,
                 "tracker samples averaged per reading in free-space search phases"),
        VRCM_INT("sensing.fineSamples", sensing.fineSamples, "Samples per fine reading", "", 1,
                 5000, "samples averaged per reading while the tip is at the entry (at most)"),
        VRCM_INT("sensing.finalSamples", sensing.finalSamples, "Samples per final reading", "", 1,
                 10000, "samples averaged in the final verification readings (at most)"),
        VRCM_INT("sensing.minSamples", sensing.minSamples, "Minimum samples", "", 1, 100,
                 "a reading may end early after this many samples"),
        VRCM_DOUBLE(
            "sensing.fineStdErrDeg", sensing.fineStdErrDeg, "Search orientation standard error",
            "deg", 1e-9, 10,
            "search and fine readings end once their orientation standard error is below this"),
        VRCM_DOUBLE(
            "sensing.fineStdErrMm", sensing.fineStdErrMm, "Search position standard error", "mm",
            1e-9, 10,
            "search and fine readings end once their position standard error is below this"),
        VRCM_DOUBLE("sensing.targetStdErrDeg", sensing.targetStdErrDeg,
                    "Final orientation standard error", "deg", 1e-9, 10,
                    "final readings end once their orientation standard error is below this"),
        VRCM_DOUBLE("sensing.targetStdErrMm", sensing.targetStdErrMm,
                    "Final position standard error", "mm", 1e-9, 10,
                    "final readings end once their position standard error is below this"),
        VRCM_DOUBLE("sensing.timeoutS", sensing.timeoutS, "Tracker timeout", "s", 1e-3, 60,
                    "no OK sample for this long ends the run as tracker-lost"),
        VRCM_DOUBLE(
            "sensing.jitterCorrelationS", sensing.jitterCorrelationS, "Jitter correlation time",
            "s", -1, 60,
            "AR(1) correlation time of the jitter the standard errors allow for (0: independent "
            "samples; negative: the tracker model's where known)"),
        VRCM_INT("sensing.estimateCorrelation", sensing.estimateCorrelation, "Estimate correlation",
                 "", 0, 1,
                 "1: also estimate the jitter's lag-1 correlation from each reading's samples"),
        VRCM_DOUBLE("sensing.floorFraction", sensing.floorFraction,
                    "Fraction of the calibration floor", "", 0, 10,
                    "a reading at the entry stops once its standard errors are this fraction of "
                    "the calibration "
                    "floor (0: absolute targets only; larger: faster, less accurate)"),
        VRCM_DOUBLE("sensing.floorFractionMm", sensing.floorFractionMm,
                    "Tip's fraction of the floor", "", -1, 10,
                    "the tip's final readings stop at this fraction of the tip's calibration "
                    "floor (negative: sensing.floorFraction; 0: the absolute target only)"),
        VRCM_DOUBLE("sensing.floorMm", sensing.floorMm, "Tip calibration floor", "mm", -1, 100,
                    "the tip's uncertainty through the calibrations and the tracker's field "
                    "(negative: from "
                    "the run's calibrations; 0: none)"),
        VRCM_DOUBLE(
            "sensing.floorDeg", sensing.floorDeg, "Axis calibration floor", "deg", -1, 90,
            "the needle axis's uncertainty through the calibrations and the tracker's field "
            "(negative: from the run's calibrations; 0: none)"),
        VRCM_DOUBLE("sensing.moveErrorFraction", sensing.moveErrorFraction,
                    "Translation error fraction", "", -1, 1,
                    "a stage translation's 1-sigma error relative to its length: a reading after "
                    "a translation starts from the one before, carried through the move "
                    "(negative: from the stage calibration)"),
        VRCM_INT("sensing.carryRotations", sensing.carryRotations,
                 "Carry the tip through rotations", "", 0, 1,
                 "1: a reading after a rotation at the entry starts from the tip before it, with "
                 "the most the rotation can move the tip as its uncertainty; the axis is read "
                 "afresh"),
        VRCM_DOUBLE("sensing.approachFraction", sensing.approachFraction, "Approach tip fraction",
                    "", 1, 10,
                    "the approach after a coarse alignment (Hybrid) reads the tip to this times "
                    "sensing.fineStdErrMm: the final entry check reads the tip that decides the "
                    "entry"),
        VRCM_DOUBLE("sensing.finalFraction", sensing.finalFraction, "Final tip fraction", "", 1, 10,
                    "after the coarse alignment (Hybrid) the fine alignment and the final entry "
                    "check read the tip to this times sensing.fineStdErrMm"),
    };
    return all;
}

// After them.
const std::vector<Entry>& workflowEntries() {
    static const std::vector<Entry> all = {
        VRCM_DOUBLE("excursionBoundMm", excursionBoundMm, "Excursion bound", "mm", 0.05, 50,
                    "bound on the tip's excursion from the entry before compensation"),
        VRCM_DOUBLE("maxLeverMm", maxLeverMm, "Maximum tip lever", "mm", 1, 2000,
                    "prior bound on the tip's distance from a rotation axis (first steps)"),
        VRCM_DOUBLE("excursionSafetyFactor", excursionSafetyFactor, "Excursion safety factor", "",
                    1, 10, "margin on the estimated tip lever"),
        VRCM_INT("sweptCompensation", sweptCompensation, "Swept compensation", "", 0, 1,
                 "1: the rotation sweeps the tip across the entry (half the predicted "
                 "displacement before it); 0: the tip is compensated onto the entry"),
        VRCM_DOUBLE("toolTipUncertaintyMm", toolTipUncertaintyMm, "Tool tip uncertainty", "mm", -1,
                    50,
                    "standard error of the calibrated tip in the excursion margin (-1: from the "
                    "calibration)"),
        VRCM_DOUBLE("trackerStaticErrorMm", trackerStaticErrorMm, "Tracker static error", "mm", -1,
                    50,
                    "static tracker error at the tip, 3-D RMS, in the excursion margin (-1: from "
                    "the tracker model)"),
        VRCM_DOUBLE("trackerStaticLengthMm", trackerStaticLengthMm, "Tracker static error length",
                    "mm", -1, 100000,
                    "distance over which the static error changes (0: unknown, -1: from the "
                    "tracker model)"),
        VRCM_DOUBLE("moveErrorBound", moveErrorBound, "Translation error bound", "", -1, 1,
                    "a stage translation's relative error, bounded: the margin of the move to a "
                    "sweep's start (-1: from the stage calibration)"),
        VRCM_DOUBLE("maxStepDeg", maxStepDeg, "Maximum rotation step", "deg", 0.01, 90,
                    "cap on each joint's motion in one rotation command"),
        VRCM_DOUBLE("coarseToleranceDeg", coarseToleranceDeg, "Coarse tolerance", "deg", 1e-6, 20,
                    "Hybrid: the coarse phase ends at this tolerance"),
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
    for (const auto* list : {&sensingEntries(), &workflowEntries()})
        for (const Entry& e : *list)
            if (e.info.key == key) return &e;
    return nullptr;
}

// A registered strategy's parameter: the strategy is the key's prefix.
const ParameterInfo* findStrategyParameter(const std::string& key) {
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos) return nullptr;
    const StrategyInfo* s = findStrategy(key.substr(0, dot));
    if (!s) return nullptr;
    for (const ParameterInfo& i : s->parameters)
        if (i.key == key) return &i;
    return nullptr;
}

double strategyValue(const RunParameters& p, const ParameterInfo& i) {
    const auto it = p.strategyParameters.find(i.key);
    return it == p.strategyParameters.end() ? i.defaultValue : it->second;
}

std::string rangeMessage(const ParameterInfo& i, double v) {
    std::ostringstream os;
    os << i.key << ": " << v << " is outside [" << i.minValue << ", " << i.maxValue << "]";
    return os.str();
}

Status checkValue(const ParameterInfo& i, double v) {
    if (!std::isfinite(v) || v < i.minValue || v > i.maxValue)
        return Status::badInput(rangeMessage(i, v));
    return Status::success();
}

}  // namespace

std::vector<ParameterInfo> runParameterInfo() {
    std::vector<ParameterInfo> v;
    for (const Entry& e : sensingEntries()) v.push_back(e.info);
    for (const StrategyInfo& s : registeredStrategies())
        v.insert(v.end(), s.parameters.begin(), s.parameters.end());
    for (const Entry& e : workflowEntries()) v.push_back(e.info);
    return v;
}

std::optional<double> getParameter(const RunParameters& p, const std::string& key) {
    if (const Entry* e = findEntry(key)) return e->get(p);
    if (const ParameterInfo* i = findStrategyParameter(key)) return strategyValue(p, *i);
    return std::nullopt;
}

Status setParameter(RunParameters& p, const std::string& key, double value) {
    const Entry* e = findEntry(key);
    const ParameterInfo* i = e ? &e->info : findStrategyParameter(key);
    if (!i) return Status::badInput(key + ": unknown parameter");
    if (const Status s = checkValue(*i, value); !s) return s;
    if (i->integer && std::abs(value - std::round(value)) > 1e-9)
        return Status::badInput(i->key + ": must be an integer");
    if (e)
        e->set(p, value);
    else
        p.strategyParameters[key] = i->integer ? static_cast<double>(std::lround(value)) : value;
    return Status::success();
}

Status validate(const RunParameters& p) {
    const std::vector<StrategyInfo> strategies = registeredStrategies();
    if (!findStrategy(p.strategy.str()))
        return Status::badInput("strategy: '" + p.strategy.str() + "' is not " +
                                strategyNameList("or"));
    for (const Entry& e : sensingEntries())
        if (const Status s = checkValue(e.info, e.get(p)); !s) return s;
    for (const StrategyInfo& s : strategies)
        for (const ParameterInfo& i : s.parameters)
            if (const Status st = checkValue(i, strategyValue(p, i)); !st) return st;
    for (const Entry& e : workflowEntries())
        if (const Status s = checkValue(e.info, e.get(p)); !s) return s;
    for (const auto& kv : p.strategyParameters)
        if (!findStrategyParameter(kv.first))
            return Status::badInput(kv.first + ": unknown parameter");
    for (const StrategyInfo& s : strategies)
        if (s.check)
            if (const Status st = s.check(p); !st) return Status::badInput(st.message());
    if (p.workflow == WorkflowKind::AlignMove && p.heuristic == HeuristicKind::Distance)
        return Status::badInput(
            "heuristic: the distance metric needs the tip at the entry; align-move aligns "
            "away from the patient (use cross, or the virtual-rcm / hybrid workflow)");
    return Status::success();
}

}  // namespace vrcm
