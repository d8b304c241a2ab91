// `vrcm calibrate pivot|spin|stage --scenario NAME|FILE [--seed N] [--json] [--trials N]`:
// runs one calibration in the simulated world (hand-held pivot and spin motions seen through
// the scenario's tracker; the stage pattern driven on the simulated robot) and prints the
// result. --trials N repeats it with seeds N0, N0+1, ... and reports the mean and spread of
// each estimate's error against the simulator's ground truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/studies/Study.h"
#include "devices/files/ScenarioFile.h"

namespace vrcm::cli {

namespace {

using Json = nlohmann::ordered_json;

int bad(const std::string& msg) {
    std::fprintf(stderr, "vrcm calibrate: %s\n", oneLine(msg).c_str());
    return 2;
}

Json vec(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

struct Stats {
    std::vector<double> v;
    void add(double x) { v.push_back(x); }
    Json json() const {
        if (v.empty()) return Json{{"mean", nullptr}, {"sd", nullptr}, {"min", nullptr}, {"max", nullptr}};
        const Statistic st = summarize(v);
        return Json{{"mean", st.mean}, {"sd", st.sd}, {"min", st.min}, {"max", st.max}};
    }
};

// One run of the chosen calibration: the figures, and the first refusal in `status`.
struct RunOutcome {
    Status status;
    PivotCalibrationResult pivot;
    SpinCalibrationResult spin;
    StageProcedureResult stage;
    ResidualCheck pivotCheck, spinCheck;  // the stage's is in `stage`
    ToolCalibration truth;
    Vector3d divot = Vector3d::Zero();
    Matrix3d trueM = Matrix3d::Identity();
};

RunOutcome runOnce(const Scenario& s, const std::string& kind, unsigned long long seed) {
    RunOutcome o;
    SimulatedWorld world(s, seed);
    world.connectAndEnable();
    o.truth = world.trueTool();
    o.trueM = world.stageMatrix();
    const SimulatedCalibrationOptions opt;
    if (kind == "pivot" || kind == "spin") {
        const PivotProcedureResult p = simulatePivotCalibration(world, opt);
        o.pivot = p.fit;
        o.pivotCheck = p.residuals;
        o.divot = world.divotPointMm();
        if (!p.fit.ok()) {
            o.status = Status::failure(p.fit.status.kind(),
                                       "pivot calibration refused: " + p.fit.status.message());
            return o;
        }
        if (kind == "spin") {
            const SpinProcedureResult sp = simulateSpinCalibration(world, p.fit.tipInSensorMm, opt);
            o.spin = sp.fit;
            o.spinCheck = sp.residuals;
            if (!sp.fit.ok())
                o.status = Status::failure(sp.fit.status.kind(),
                                           "spin calibration refused: " + sp.fit.status.message());
        }
    } else {
        o.stage = simulateStageCalibration(world, opt);
        if (!o.stage.fit.ok())
            o.status = Status::failure(o.stage.fit.status.kind(), "stage calibration refused: " +
                                                                      o.stage.fit.status.message());
    }
    return o;
}

// The residual check's figures, present only when it warns (residuals far above the jitter):
// a calibration that sees nothing wrong prints exactly what it printed before the check.
void addWarning(Json& j, const ResidualCheck& c) {
    if (!c.warned()) return;
    j["residual_check"] = Json{{"residual", c.residual}, {"jitter_residual", c.jitterResidual},
                               {"ratio", c.ratio()}, {"warning", c.warning}};
}

Json resultJson(const std::string& kind, const RunOutcome& o) {
    if (kind == "pivot") {
        Json j{{"tip_in_sensor_mm", vec(o.pivot.tipInSensorMm)},
               {"pivot_point_mm", vec(o.pivot.pivotPointMm)},
               {"mean_error_mm", o.pivot.meanErrorMm},
               {"rms_error_mm", o.pivot.rmsErrorMm},
               {"poses_used", o.pivot.posesUsed},
               {"outliers", o.pivot.outliers}};
        addWarning(j, o.pivotCheck);
        return j;
    }
    if (kind == "spin") {
        Json j{{"axis_in_sensor", vec(o.spin.axisInSensor)}, {"error_deg", o.spin.errorDeg}};
        addWarning(j, o.spinCheck);
        return j;
    }
    const StageAxisCalibrationResult& f = o.stage.fit;
    Json m = Json::array(), axes = Json::array();
    for (int r = 0; r < 3; ++r) m.push_back(Json::array({f.matrix(r, 0), f.matrix(r, 1), f.matrix(r, 2)}));
    for (const Vector3d& a : f.axesInTracker) axes.push_back(vec(a));
    Json j{{"matrix", m},
           {"axes_in_tracker", axes},
           {"scale", vec(f.scale)},
           {"inter_axis_angles_deg", vec(f.interAxisAnglesDeg)},
           {"residual_rms_mm", f.residualRmsMm},
           {"condition_number", f.conditionNumber},
           {"moves", f.moves},
           {"across_residual_rms_mm", f.acrossResidualRmsMm},
           {"along_relative_rms", f.alongRelativeRms},
           {"execution_error", f.executionError},
           {"execution_error_upper", f.executionErrorUpper},
           {"move_error_fraction", f.moveErrorFraction},
           {"move_error_bound", f.moveErrorBound}};
    addWarning(j, o.stage.residuals);
    return j;
}

void printCheck(const char* what, const ResidualCheck& c, const char* unit) {
    if (c.jitterResidual <= 0.0 && c.residual <= 0.0) return;
    std::printf("  %s residual check: RMS residual %.3f %s, the jitter alone leaves %.3f %s (ratio %.1f)\n", what,
                c.residual, unit, c.jitterResidual, unit, c.ratio());
    if (c.warned()) std::printf("  WARNING: %s\n", c.warning.c_str());
}

void printText(const std::string& kind, const Scenario& s, unsigned long long seed, const RunOutcome& o) {
    std::printf("%s calibration, scenario %s, seed %llu, tracker %s\n", kind.c_str(), s.name.c_str(), seed,
                s.tracker.preset.c_str());
    if (kind == "pivot" || kind == "spin") {
        const PivotCalibrationResult& p = o.pivot;
        std::printf("  pivot: tip in sensor (%.3f, %.3f, %.3f) mm, pivot point (%.3f, %.3f, %.3f) mm\n",
                    p.tipInSensorMm.x(), p.tipInSensorMm.y(), p.tipInSensorMm.z(), p.pivotPointMm.x(),
                    p.pivotPointMm.y(), p.pivotPointMm.z());
        std::printf("         mean error %.3f mm, RMS error %.3f mm, %d poses used, %d outliers, rotation %.1f deg\n",
                    p.meanErrorMm, p.rmsErrorMm, p.posesUsed, p.outliers, p.rotationSpanDeg);
        printCheck("pivot", o.pivotCheck, "mm");
    }
    if (kind == "spin") {
        const SpinCalibrationResult& sp = o.spin;
        std::printf("  spin:  axis in sensor (%.5f, %.5f, %.5f) (base to tip), error %.3f deg, %d poses, spin %.1f deg\n",
                    sp.axisInSensor.x(), sp.axisInSensor.y(), sp.axisInSensor.z(), sp.errorDeg, sp.posesUsed,
                    sp.spinRangeDeg);
        printCheck("spin", o.spinCheck, "deg");
    }
    if (kind == "stage") {
        const StageAxisCalibrationResult& f = o.stage.fit;
        std::printf("  M (tracker mm per commanded mm; column i = axis i):\n");
        for (int r = 0; r < 3; ++r)
            std::printf("    [%9.5f %9.5f %9.5f]\n", f.matrix(r, 0), f.matrix(r, 1), f.matrix(r, 2));
        for (std::size_t i = 0; i < 3; ++i)
            std::printf("  axis %zu: direction (%.5f, %.5f, %.5f), scale %.5f\n", i + 1, f.axesInTracker[i].x(),
                        f.axesInTracker[i].y(), f.axesInTracker[i].z(), f.scale[static_cast<int>(i)]);
        std::printf("  angles between axes: 1-2 %.3f, 1-3 %.3f, 2-3 %.3f deg\n", f.interAxisAnglesDeg[0],
                    f.interAxisAnglesDeg[1], f.interAxisAnglesDeg[2]);
        std::printf(
            "  residual RMS %.3f mm (across the moves %.3f mm; along them %.2f %% of the move), "
            "condition "
            "number %.4f, %d stations, %d moves fitted, %d stage motions\n",
            f.residualRmsMm, f.acrossResidualRmsMm, 100.0 * f.alongRelativeRms, f.conditionNumber,
            f.stations, f.moves, o.stage.motions);
        if (f.executionError >= 0.0)
            std::printf(
                "  execution error %.2f %% per move; a later move misses by %.2f %% of its "
                "length (1 sigma, worst direction)\n",
                100.0 * f.executionError, 100.0 * f.moveErrorFraction);
        if (f.moveErrorBound >= 0.0)
            std::printf("  bounds (95 %%): execution error %.2f %%, a later move's miss %.2f %%\n",
                        100.0 * f.executionErrorUpper, 100.0 * f.moveErrorBound);
        printCheck("stage", o.stage.residuals, "mm");
    }
}

}  // namespace

int cmdCalibrate(const Args& args) {
    std::string kind, scenarioArg;
    bool json = false;
    std::optional<unsigned long long> seedArg;
    long trialsArg = 0;
    Scenario s;
    try {
        Options o("calibrate", "Usage: vrcm calibrate pivot|spin|stage --scenario NAME|FILE [--seed N] [--json] [--trials N]");
        o.positional(
             "calibration",
             "pivot   tip in a divot, tool pivoted by hand: tip offset (sensor frame), pivot "
             "point\n"
             "spin    tool spun about its shaft: needle axis (sensor frame, base to tip); runs\n"
             "        the pivot calibration first to orient the axis\n"
             "stage   the robot moves the stage out +-40 mm along each axis and back: the matrix "
             "M\n"
             "        (tracker mm per commanded mm) fitted from each move's displacement, axis\n"
             "        directions, scales, inter-axis angles; the execution error per move and a\n"
             "        later move's miss, estimated and bounded (one-sided 95 %)",
             kind, {"pivot", "spin", "stage"})
            .required();
        o.text("--scenario", "S", "built-in scenario name or scenario file", scenarioArg).required();
        o.seed("--seed", "N", "seed (default: the scenario's)", seedArg);
        o.flag("--json", "one JSON object on stdout", json);
        o.integer("--trials", "N",
                  "N seeded runs (seeds N0, N0+1, ...): mean, sd, min and max of each\n"
                  "estimate's error against the ground truth",
                  trialsArg, 1, 100000);
        o.footer("Exit codes: 0 ok, 1 calibration refused, 2 bad input.");
        if (!o.parse(args)) return 0;
        s = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        return bad(e.what());
    }
    const bool haveSeed = seedArg.has_value();
    unsigned long long seed = seedArg.value_or(0);
    const unsigned long long trials = static_cast<unsigned long long>(trialsArg);
    if (!haveSeed) seed = s.seed;

    if (trials == 0) {
        const RunOutcome o = runOnce(s, kind, seed);
        if (!o.status.ok()) {
            // Refused (exit 1): still one JSON object with --json, saying so.
            if (json) {
                std::printf("%s\n", Json{{"calibration", kind},
                                          {"scenario", s.name},
                                          {"seed", seed},
                                          {"status", "refused"},
                                          {"reason", o.status.message()}}
                                         .dump()
                                         .c_str());
            }
            std::fprintf(stderr, "vrcm calibrate: %s\n", o.status.message().c_str());
            return 1;
        }
        if (json)
            std::printf("%s\n", resultJson(kind, o).dump().c_str());
        else
            printText(kind, s, seed, o);
        return 0;
    }

    // Trials: errors against the ground truth.
    Stats tipErr, pivotErr, rmsErr, axisErr, reportedErr, mDirErr, mScaleErr, mErr, resid, cond,
        ratio, execErr, execUpper, moveBound;
    int refused = 0, warned = 0, execCovered = 0, execBounded = 0;
    std::string lastRefusal;
    for (unsigned long long t = 0; t < trials; ++t) {
        const RunOutcome o = runOnce(s, kind, seed + t);
        if (!o.status.ok()) {
            ++refused;
            lastRefusal = o.status.message();
            continue;
        }
        const ResidualCheck& check = kind == "pivot"  ? o.pivotCheck
                                     : kind == "spin" ? o.spinCheck
                                                      : o.stage.residuals;
        if (check.jitterResidual > 0.0) ratio.add(check.ratio());
        if (check.warned()) ++warned;
        if (kind == "pivot") {
            tipErr.add((o.pivot.tipInSensorMm - o.truth.tipInSensorMm).norm());
            pivotErr.add((o.pivot.pivotPointMm - o.divot).norm());
            rmsErr.add(o.pivot.rmsErrorMm);
        } else if (kind == "spin") {
            axisErr.add(angleBetweenDeg(o.spin.axisInSensor, o.truth.axisInSensor()));
            reportedErr.add(o.spin.errorDeg);
        } else {
            const StageAxisCalibrationResult& f = o.stage.fit;
            double dirMax = 0, scaleMax = 0;
            for (int i = 0; i < 3; ++i) {
                dirMax = std::max(dirMax, angleBetweenDeg(f.matrix.col(i), o.trueM.col(i)));
                scaleMax = std::max(scaleMax, std::abs(f.scale[i] / o.trueM.col(i).norm() - 1.0));
            }
            mDirErr.add(dirMax);
            mScaleErr.add(scaleMax);
            mErr.add((f.matrix - o.trueM).norm());
            resid.add(f.residualRmsMm);
            cond.add(f.conditionNumber);
            // The execution error's estimate against the robot's own (the scenario's), and how
            // often its bound covers it.
            if (f.executionError >= 0.0)
                execErr.add(f.executionError - s.robot.stage.executionError);
            if (f.executionErrorUpper >= 0.0) {
                execUpper.add(f.executionErrorUpper);
                ++execBounded;
                if (f.executionErrorUpper >= s.robot.stage.executionError) ++execCovered;
            }
            if (f.moveErrorBound >= 0.0) moveBound.add(f.moveErrorBound);
        }
    }
    Json j{{"calibration", kind}, {"scenario", s.name}, {"tracker", s.tracker.preset}, {"first_seed", seed},
           {"trials", trials}, {"refused", refused}};
    if (kind == "pivot") {
        j["tip_error_mm"] = tipErr.json();
        j["pivot_point_error_mm"] = pivotErr.json();
        j["rms_error_mm"] = rmsErr.json();
    } else if (kind == "spin") {
        j["axis_error_deg"] = axisErr.json();
        j["reported_error_deg"] = reportedErr.json();
    } else {
        j["axis_direction_error_deg"] = mDirErr.json();
        j["scale_relative_error"] = mScaleErr.json();
        j["matrix_error"] = mErr.json();
        j["residual_rms_mm"] = resid.json();
        j["condition_number"] = cond.json();
        j["execution_error_error"] = execErr.json();
        j["execution_error_upper"] = execUpper.json();
        j["move_error_bound"] = moveBound.json();
        j["execution_error_true"] = s.robot.stage.executionError;
        j["execution_error_bounded"] = execBounded;
        j["execution_error_covered"] = execCovered;
    }
    // The residual check over the trials: its ratio (residual / what the jitter leaves) and how
    // many trials warned.
    j["residual_ratio"] = ratio.json();
    j["warnings"] = warned;
    if (json) {
        std::printf("%s\n", j.dump().c_str());
    } else {
        std::printf("%s calibration, scenario %s, tracker %s: %llu trials (seeds %llu..%llu), %d refused\n",
                    kind.c_str(), s.name.c_str(), s.tracker.preset.c_str(), trials, seed, seed + trials - 1, refused);
        std::printf("  %-28s %12s %12s %12s %12s\n", "error vs ground truth", "mean", "sd", "min", "max");
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!it.value().is_object() || it.value()["mean"].is_null()) continue;
            const Json& v = it.value();
            std::printf("  %-28s %12.5g %12.5g %12.5g %12.5g\n", it.key().c_str(), v["mean"].get<double>(),
                        v["sd"].get<double>(), v["min"].get<double>(), v["max"].get<double>());
        }
        if (kind == "stage" && execBounded > 0)
            std::printf(
                "  execution error: the robot's %.4g; its bound covered it in %d of %d trials\n",
                s.robot.stage.executionError, execCovered, execBounded);
        std::printf("  residual check: %d of %llu trials warned\n", warned,
                    trials - static_cast<unsigned long long>(refused));
        if (refused) std::printf("  last refusal: %s\n", lastRefusal.c_str());
    }
    return refused == static_cast<int>(trials) ? 1 : 0;
}

}  // namespace vrcm::cli
