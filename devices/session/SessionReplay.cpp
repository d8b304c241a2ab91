#include "devices/session/SessionReplay.h"

#include <cmath>
#include <stdexcept>

#include "control/core/Text.h"
#include "devices/DeviceFactory.h"
#include "devices/session/RunSession.h"
#include "devices/session/Station.h"

namespace vrcm {

namespace {

bool close(double a, double b, double tol) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::abs(a - b) <= tol * (1.0 + std::max(std::abs(a), std::abs(b)));
}

}  // namespace

std::string describeRequest(const WorkflowRequest& q) {
    switch (q.kind) {
        case RequestKind::ReadTracker:
            return "read " + std::to_string(q.samples) + " samples (min " + std::to_string(q.minSamples) +
                   ", target SE " + shortest(q.targetStdErrMm) + " mm / " + shortest(q.targetStdErrDeg) +
                   " deg, timeout " + shortest(q.timeoutS) + " s)";
        case RequestKind::MoveStage:
            return "translate dq (" + shortest(q.dqMm.x()) + ", " + shortest(q.dqMm.y()) + ", " + shortest(q.dqMm.z()) +
                   ") mm";
        case RequestKind::Rotate:
            return "rotate d_alpha " + shortest(q.dAlphaDeg) + " deg, d_beta " + shortest(q.dBetaDeg) + " deg";
        case RequestKind::Insert: return "insert " + shortest(q.dDepthMm) + " mm";
        case RequestKind::Finished:
            return std::string("finish ") + toString(q.status) + (q.converged ? " (converged)" : " (not converged)");
    }
    return "?";
}

bool sameDecision(const WorkflowRequest& a, const WorkflowRequest& b, double tol, std::string* what) {
    const auto differ = [what](const char* field) {
        if (what) *what = field;
        return false;
    };
    if (a.kind != b.kind) return differ("kind");
    switch (a.kind) {
        case RequestKind::ReadTracker:
            if (a.samples != b.samples) return differ("samples");
            if (a.minSamples != b.minSamples) return differ("min_samples");
            if (!close(a.targetStdErrDeg, b.targetStdErrDeg, tol)) return differ("target_std_err_deg");
            if (!close(a.targetStdErrMm, b.targetStdErrMm, tol)) return differ("target_std_err_mm");
            if (!close(a.timeoutS, b.timeoutS, tol)) return differ("timeout_s");
            break;
        case RequestKind::MoveStage:
            for (int i = 0; i < 3; ++i)
                if (!close(a.dqMm(i), b.dqMm(i), tol)) return differ("dq_mm");
            break;
        case RequestKind::Rotate:
            if (!close(a.dAlphaDeg, b.dAlphaDeg, tol)) return differ("d_alpha_deg");
            if (!close(a.dBetaDeg, b.dBetaDeg, tol)) return differ("d_beta_deg");
            break;
        case RequestKind::Insert:
            if (!close(a.dDepthMm, b.dDepthMm, tol)) return differ("d_depth_mm");
            break;
        case RequestKind::Finished:
            if (a.status != b.status) return differ("status");
            if (a.converged != b.converged) return differ("converged");
            break;
    }
    return true;
}

Result<ReplayReport> replayDecisions(const SessionLog& log, double tolerance) {
    ReplayReport rep;
    rep.decisions = static_cast<int>(log.decisions.size());
    rep.truncated = log.truncated;
    for (const std::string& k : log.unknownParameters)
        rep.notes.push_back("recorded parameter " + k + " is not today's: the default is used");
    if (log.decisions.empty()) {
        if (log.calibration && !log.calibration->ok) rep.notes.push_back("the run never started: " + log.calibration->reason);
        return rep;
    }
    if (!log.plan) return Error{ErrorKind::BadInput, log.path + ": no plan before the first decision"};
    if (!log.params) return Error{ErrorKind::BadInput, log.path + ": no parameters before the first decision"};
    if (!log.calibration || !log.calibration->ok)
        return Error{ErrorKind::BadInput, log.path + ": no calibrations before the first decision"};
    std::unique_ptr<Workflow> w;
    try {
        w = makeWorkflow(*log.plan, knowledgeFrom(log.calibration->tool, log.calibration->stage), *log.params);
    } catch (const Failure& e) {
        return Error{ErrorKind::BadInput,
                     log.path + ": today's controller refuses the recorded parameters: " +
                         e.error().message};
    }
    std::optional<WorkflowOutcome> pending;
    for (const SessionLog::Entry& entry : log.order) {
        switch (entry.kind) {
            case SessionLog::Kind::Reading:
                pending = WorkflowOutcome::of(log.readings[static_cast<std::size_t>(entry.index)].reading);
                break;
            case SessionLog::Kind::Motion: {
                const MotionResult& m = log.motions[static_cast<std::size_t>(entry.index)].motion.result;
                pending = WorkflowOutcome::of(m.outcome, m.reason, m.started);
                break;
            }
            case SessionLog::Kind::Decision: {
                const LoggedDecision& d = log.decisions[static_cast<std::size_t>(entry.index)];
                WorkflowRequest q;
                if (d.number == 0) {
                    q = w->step(WorkflowOutcome::start());
                } else {
                    if (!pending)
                        return Error{ErrorKind::BadInput, log.path + ":" + std::to_string(d.event + 1) + ": decision " +
                                                              std::to_string(d.number) + " follows no reading or motion"};
                    q = w->step(*pending);
                }
                pending.reset();
                std::string field;
                if (!sameDecision(d.request, q, tolerance, &field)) {
                    ReplayDivergence div;
                    div.event = d.event;
                    div.decision = d.number;
                    div.phase = d.phase;
                    div.actualPhase = w->progress().phase;
                    div.expected = d.request;
                    div.actual = q;
                    div.field = field;
                    rep.divergence = div;
                    return rep;
                }
                ++rep.checked;
                break;
            }
            default: break;
        }
    }
    return rep;
}

namespace {

Error whatIfBad(const SessionLog& log, const std::string& why) { return Error{ErrorKind::BadInput, log.path + ": " + why}; }

}  // namespace

Result<WhatIfReport> whatIf(const SessionLog& log, const std::vector<std::pair<std::string, std::string>>& changes) {
    if (!log.scenario) return whatIfBad(log, "not a simulated run (no scenario recorded): nothing to re-run");
    if (!log.params || !log.plan) return whatIfBad(log, "no plan or parameters recorded: nothing to re-run");
    if (!log.calibration) return whatIfBad(log, "no calibration recorded: nothing to re-run");
    if (!log.result) return whatIfBad(log, "the recorded run has no result (the log ends early): nothing to compare");
    WhatIfReport rep;
    rep.recorded = *log.result;
    // As asked for: a re-run resolves what comes from the devices and calibrations again (a
    // what-if calibration has its own).
    rep.recordedParams = log.requestedParams ? *log.requestedParams : *log.params;
    rep.changes = changes;
    rep.seed = log.devices && log.devices->simulator ? log.devices->simulator->seed : log.scenario->seed;
    std::string calibration = log.calibration->source;
    if (calibration != "simulate" && calibration != "ideal") calibration = "recorded";

    RunParameters p = rep.recordedParams;
    unsigned long long seed = rep.seed;
    for (const auto& [key, value] : changes) {
        if (key == "workflow") {
            const auto k = workflowFromString(value);
            if (!k) return whatIfBad(log, "what-if workflow='" + value + "': not align-move, virtual-rcm or hybrid");
            p.workflow = *k;
        } else if (key == "strategy") {
            const auto k = strategyFromString(value);
            if (!k) return whatIfBad(log, "what-if strategy='" + value + "': unknown strategy");
            p.strategy = *k;
        } else if (key == "heuristic") {
            const auto k = heuristicFromString(value);
            if (!k) return whatIfBad(log, "what-if heuristic='" + value + "': not cross or distance");
            p.heuristic = *k;
        } else if (key == "insert") {
            if (value != "true" && value != "false") return whatIfBad(log, "what-if insert='" + value + "': not true or false");
            p.insert = value == "true";
        } else if (key == "seed") {
            double v = 0;
            if (!parseNumber(value, v) || v < 0 || v != std::floor(v) || v > 1.8e19)
                return whatIfBad(log, "what-if seed='" + value + "': not a non-negative integer");
            seed = static_cast<unsigned long long>(v);
        } else if (key == "calibration") {
            if (value != "simulate" && value != "ideal" && value != "recorded")
                return whatIfBad(log, "what-if calibration='" + value + "': not simulate, ideal or recorded");
        } else {
            double v = 0;
            if (!getParameter(p, key)) return whatIfBad(log, "what-if '" + key + "': unknown key (workflow, strategy, heuristic, insert, seed, calibration or a --param key)");
            if (!parseNumber(value, v)) return whatIfBad(log, "what-if " + key + "='" + value + "': not a number");
            if (const Status s = setParameter(p, key, v); !s)
                return whatIfBad(log, "what-if: " + s.message());
        }
    }
    if (const Status s = validate(p); !s) return whatIfBad(log, "what-if: " + s.message());
    rep.whatIfParams = p;

    const auto source = [&](const std::string& name) {
        if (name == "simulate") return CalibrationSource::simulate();
        if (name == "ideal") return CalibrationSource::ideal();
        CalibrationSet set;
        set.tool = log.calibration->tool;
        set.stage = log.calibration->stage;
        return CalibrationSource::givenSet(set);
    };
    std::string whatIfCalibration = calibration;
    for (const auto& [key, value] : changes)
        if (key == "calibration") whatIfCalibration = value;
    if (!log.calibration->ok && (calibration == "recorded" || whatIfCalibration == "recorded"))
        return whatIfBad(log, "the recorded calibration was refused: choose calibration=simulate or ideal");
    rep.calibration = calibration == whatIfCalibration ? calibration : calibration + " / " + whatIfCalibration;

    const auto runOnce = [&](const RunParameters& params, unsigned long long s, const std::string& cal) -> Result<RunResult> {
        DeviceContext ctx;
        ctx.scenario = *log.scenario;
        ctx.seed = s;
        Result<std::unique_ptr<DeviceSet>> devices = makeDevices("sim", "sim", ctx);
        if (!devices) return devices.error();
        StationSetup setup = StationSetup::forScenario(*log.scenario, params);
        setup.plan = *log.plan;
        setup.scenarioName = log.result->scenario.empty() ? log.scenario->name : log.result->scenario;
        setup.calibration = source(cal);
        setup.seed = s;
        setup.requireTruth = true;
        Result<StationRun> run = runStation(**devices, setup);
        (*devices)->disconnect();
        if (!run) return run.error();
        return run->result;
    };
    Result<RunResult> again = runOnce(rep.recordedParams, rep.seed, calibration);
    if (!again) return again.error();
    rep.rerun = *again;
    Result<RunResult> changed = runOnce(p, seed, whatIfCalibration);
    if (!changed) return changed.error();
    rep.whatIf = *changed;
    if (log.start && log.start->haveTruth && rep.rerun.haveTruth &&
        std::abs(log.start->initialAngleErrorDeg - rep.rerun.initialAngleErrorDeg) > 1e-6)
        rep.notes.push_back("the recorded run did not start at the scenario's start (initial angle error " +
                            fixed(log.start->initialAngleErrorDeg, 3) + " deg, re-run " +
                            fixed(rep.rerun.initialAngleErrorDeg, 3) + " deg): both re-runs start there");
    if (rep.rerun.status != rep.recorded.status || rep.rerun.steps.rotation != rep.recorded.steps.rotation ||
        !close(rep.rerun.finalAngleErrorDeg, rep.recorded.finalAngleErrorDeg, 1e-9))
        rep.notes.push_back("the re-run with the recorded settings differs from the recorded run: today's controller "
                            "or simulator is not the recording's (vrcm replay shows where)");
    return rep;
}

}  // namespace vrcm
