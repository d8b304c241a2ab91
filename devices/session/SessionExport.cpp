#include "devices/session/SessionExport.h"

#include <cmath>
#include <vector>

#include "control/core/Text.h"
#include "devices/files/Csv.h"
#include "devices/files/ResultsTable.h"

namespace vrcm {

namespace {

std::string g(double v) { return std::isfinite(v) ? format("%.10g", v) : std::string(); }

std::string row(const std::vector<std::string>& f) {
    std::string out;
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    return out + "\n";
}

}  // namespace

Pose needleTipToSensor(const ToolCalibration& tool) {
    const Vector3d z = tool.axisInSensor();
    Vector3d x = Vector3d::UnitX() - Vector3d::UnitX().dot(z) * z;
    if (x.norm() < 1e-6) x = Vector3d::UnitY() - Vector3d::UnitY().dot(z) * z;
    x.normalize();
    const Vector3d y = z.cross(x);
    Matrix3d R;
    R.col(0) = x;
    R.col(1) = y;
    R.col(2) = z;
    return makePose(R, tool.tipInSensorMm);
}

SequenceFile sessionSequence(const SessionLog& log) {
    SequenceFile file;
    const bool calibrated = log.calibration && log.calibration->ok;
    Pose tipToSensor = Pose::Identity();
    if (calibrated) {
        tipToSensor = needleTipToSensor(log.calibration->tool);
        file.fields.emplace_back("NeedleTipToNeedleTransform", matrixText(tipToSensor));
        file.fields.emplace_back("NeedleTipToNeedleTransformStatus", "OK");
    }
    if (!log.scenarioName.empty()) file.fields.emplace_back("VrcmScenario", log.scenarioName);
    if (!log.createdUtc.empty()) file.fields.emplace_back("VrcmSessionCreated", log.createdUtc);
    // Completed insertions, in time order: the depth the controller commanded by time t.
    std::vector<std::pair<double, double>> insertions;
    for (const LoggedMotion& m : log.motions)
        if (m.motion.command.kind == RequestKind::Insert && m.motion.result.ok())
            insertions.emplace_back(m.motion.result.completedAtS, m.motion.command.dDepthMm);
    std::size_t next = 0;
    double depth = 0.0;
    for (const LoggedSample& s : log.samples) {
        while (next < insertions.size() && insertions[next].first <= s.sample.acquiredAtS) depth += insertions[next++].second;
        SequenceFrame f;
        f.timestampS = s.sample.acquiredAtS;
        const bool ok = s.sample.status == ToolStatus::Ok;
        const Pose sensor = ok ? s.sample.sensorToTracker : Pose::Identity();
        const std::string status = toString(s.sample.status);
        f.transforms.push_back({"NeedleToTracker", sensor, status});
        if (calibrated) {
            Pose tip = ok ? Pose(sensor * tipToSensor) : Pose::Identity();
            if (ok) tip.translation() += depth * tip.linear().col(2);
            f.transforms.push_back({"NeedleTipToTracker", tip, status});
        }
        file.frames.push_back(std::move(f));
    }
    return file;
}

std::string sessionStepsCsv(const SessionLog& log) {
    std::string out = row({"step", "t_s", "phase", "action", "rotation_steps", "translation_steps", "insertion_steps",
                           "readings", "samples", "heuristic", "heuristic_value", "alpha_commanded_deg",
                           "beta_commanded_deg", "depth_commanded_mm", "measured_tip_x_mm", "measured_tip_y_mm",
                           "measured_tip_z_mm", "measured_tip_to_entry_mm", "true_angle_error_deg",
                           "true_tip_to_entry_mm", "true_tip_x_mm", "true_tip_y_mm", "true_tip_z_mm", "true_alpha_deg",
                           "true_beta_deg", "true_depth_mm", "compute_time_ms", "status", "message"});
    const Vector3d entry = log.plan ? log.plan->entryMm : Vector3d::Zero();
    for (const LoggedStep& ls : log.steps) {
        const StepEvent& e = ls.step;
        const auto m = [&](double v) { return e.haveMeasurement ? g(v) : std::string(); };
        const auto t = [&](double v) { return e.haveTruth ? g(v) : std::string(); };
        const auto j = [&](double v) { return ls.haveJoints ? g(v) : std::string(); };
        out += row({std::to_string(e.index), g(e.simTimeS), csvField(e.phase), csvField(e.action),
                    std::to_string(e.steps.rotation), std::to_string(e.steps.translation),
                    std::to_string(e.steps.insertion), std::to_string(e.steps.readings), std::to_string(e.steps.samples),
                    toString(e.heuristic), g(e.heuristicValue), g(e.alphaCommandedDeg), g(e.betaCommandedDeg),
                    g(e.depthCommandedMm), m(e.measuredTipMm.x()), m(e.measuredTipMm.y()), m(e.measuredTipMm.z()),
                    log.plan ? m((e.measuredTipMm - entry).norm()) : std::string(), t(e.trueAngleErrorDeg),
                    t(e.trueTipToEntryMm), t(e.trueTipMm.x()), t(e.trueTipMm.y()), t(e.trueTipMm.z()),
                    j(ls.trueJoints.alphaDeg), j(ls.trueJoints.betaDeg), j(ls.trueJoints.depthMm), g(e.computeTimeMs),
                    toString(e.status), csvField(e.message)});
    }
    return out;
}

Result<std::string> sessionResultCsv(const SessionLog& log) {
    if (!log.result) return Error{ErrorKind::BadInput, log.path + ": the log holds no result (the run was cut short)"};
    ResultsTableRow row;
    row.time = log.createdUtc;
    row.calibration = log.calibration ? log.calibration->source : std::string();
    if (log.scenario) row.seed = log.scenario->seed;
    row.plan = log.plan;
    row.sessionLog = log.path;
    return resultsTableHeader() + resultsTableLine(*log.result, row);
}

}  // namespace vrcm
