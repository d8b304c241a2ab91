#include "app/planner/logic/CalibrationStore.h"

#include <cmath>
#include <tuple>

#include "app/planner/logic/PlannerText.h"
#include "control/calibration/SpinCalibration.h"
#include "control/core/Text.h"

namespace vrcm {

namespace {

std::string vec(const Vector3d& v, int prec = 2) {
    return "(" + fixed(v.x(), prec) + ", " + fixed(v.y(), prec) + ", " + fixed(v.z(), prec) + ")";
}

std::string truthLine(const std::string& text) {
    return "<br><span style='color:#6040a0'>truth: " + text + "</span>";
}

}  // namespace

ToolCalibration CalibrationStore::tool() const { return makeToolCalibration(*tip, *axis); }

CalibrationFile CalibrationStore::toFile(const std::string& devices) const {
    CalibrationFile f;
    f.tipInSensorMm = tip;
    f.axisInSensor = axis;
    f.stage = stage;
    f.provenance.createdUtc = utcTimestamp();
    // "pivot, spin and stage calibrations (planner)", or with what came from files named.
    std::string here, loaded;
    for (const auto& [have, from, name] : {std::tuple{tip.has_value(), tipFrom, "pivot"},
                                           std::tuple{axis.has_value(), axisFrom, "spin"},
                                           std::tuple{stage.has_value(), stageFrom, "stage"}}) {
        if (!have) continue;
        if (from.empty()) here += (here.empty() ? "" : ", ") + std::string(name);
        else loaded += (loaded.empty() ? "" : "; ") + std::string(name) + " " + from;
    }
    f.provenance.method = (here.empty() ? std::string() : here + " calibrations (planner)") +
                          (here.empty() || loaded.empty() ? "" : "; ") + loaded;
    f.provenance.devices = devices;
    if (tip) f.provenance.pivotRmsErrorMm = pivotRmsMm;
    if (axis) f.provenance.spinErrorDeg = spinErrorDeg;
    if (stage) f.provenance.stageResidualRmsMm = stageResidualMm;
    return f;
}

void CalibrationStore::acceptFile(const CalibrationFile& f, const std::string& fileName) {
    const std::string from = "loaded from " + fileName;
    if (f.tipInSensorMm) {
        tip = f.tipInSensorMm;
        pivotRmsMm = f.provenance.pivotRmsErrorMm;
        tipFrom = from;
    }
    if (f.axisInSensor) {
        axis = f.axisInSensor;
        spinErrorDeg = f.provenance.spinErrorDeg;
        axisFrom = from;
    }
    if (f.stage) {
        stage = f.stage;
        stageResidualMm = f.provenance.stageResidualRmsMm;
        stageFrom = from;
    }
}

std::string refusalHtml(const std::string& reason) {
    return "<span style='color:#c02020'><b>Refused:</b> " + htmlEscaped(reason) + "</span>";
}

namespace {
// The residual check's warning (residuals far above the tracker's jitter), if it gave one.
std::string residualWarningHtml(const ResidualCheck& c) {
    if (!c.warned()) return {};
    return "<br><span style='color:#b06000'><b>Warning:</b> " + htmlEscaped(c.warning) + "</span>";
}
}  // namespace

std::string pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth) {
    const PivotCalibrationResult& f = r.fit;
    if (!f.ok()) return refusalHtml(f.status.message()) + residualWarningHtml(r.residuals);
    std::string s = "tip in sensor <b>" + vec(f.tipInSensorMm) + " mm</b><br>pivot point " + vec(f.pivotPointMm) +
                    " mm<br>RMS error <b>" + fixed(f.rmsErrorMm, 2) + " mm</b> (mean " + fixed(f.meanErrorMm, 2) +
                    ") · " + std::to_string(f.posesUsed) + " poses, " + std::to_string(f.outliers) +
                    " outliers · span " + fixed(f.rotationSpanDeg, 0) + "°";
    if (truth)
        s += truthLine("tip " + vec(truth->trueTool().tipInSensorMm) + " mm, error <b>" +
                       fixed((f.tipInSensorMm - truth->trueTool().tipInSensorMm).norm(), 2) + " mm</b>");
    return s + residualWarningHtml(r.residuals);
}

std::string spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth) {
    const SpinCalibrationResult& f = r.fit;
    if (!f.ok()) return refusalHtml(f.status.message());
    std::string s = "needle axis in sensor <b>" + vec(f.axisInSensor, 4) + "</b><br>error " + fixed(f.errorDeg, 3) +
                    "° · " + std::to_string(f.posesUsed) + " poses · spin range " + fixed(f.spinRangeDeg, 0) + "°";
    if (truth)
        s += truthLine("axis " + vec(truth->trueTool().axisInSensor(), 4) + ", error <b>" +
                       fixed(angleBetweenDeg(f.axisInSensor, truth->trueTool().axisInSensor()), 3) + "°</b>");
    return s + residualWarningHtml(r.residuals);
}

namespace {
std::string stageTruth(const Matrix3d& m, const GroundTruth* truth) {
    if (!truth) return {};
    const Matrix3d t = truth->stageMatrix();
    std::string parts;
    for (int i = 0; i < 3; ++i) {
        if (i > 0) parts += "; ";
        parts += "s" + std::to_string(i + 1) + " " + fixed(angleBetweenDeg(m.col(i), t.col(i)), 2) + "°, scale " +
                 fixed(100.0 * (m.col(i).norm() / t.col(i).norm() - 1.0), 2) + "%";
    }
    return truthLine("axis errors " + parts);
}
}  // namespace

std::string stageReportHtml(const StageProcedureResult& r, const GroundTruth* truth) {
    const StageAxisCalibrationResult& f = r.fit;
    if (!f.ok()) return refusalHtml(f.status.message());
    std::string s;
    for (int i = 0; i < 3; ++i)
        s += "s" + std::to_string(i + 1) + " " + vec(f.axesInTracker[static_cast<std::size_t>(i)], 3) + " · scale <b>" +
             fixed(f.scale[i], 3) + "</b><br>";
    s += "angles between axes " + fixed(f.interAxisAnglesDeg[0], 1) + "° / " + fixed(f.interAxisAnglesDeg[1], 1) +
         "° / " + fixed(f.interAxisAnglesDeg[2], 1) + "°<br>residual RMS <b>" + fixed(f.residualRmsMm, 2) +
         " mm</b> · condition " + fixed(f.conditionNumber, 2) + " · " + std::to_string(f.stations) + " stations";
    // The execution error and a later move's miss the run's margins take (estimate, bound).
    if (f.executionError >= 0.0) {
        s += "<br>execution error <b>" + fixed(100.0 * f.executionError, 2) + "%</b>";
        if (f.executionErrorUpper >= 0.0)
            s += " (at most " + fixed(100.0 * f.executionErrorUpper, 2) + "%)";
        s += " per move · a later move misses by " + fixed(100.0 * f.moveErrorFraction, 2) + "%";
        if (f.moveErrorBound >= 0.0) s += " (at most " + fixed(100.0 * f.moveErrorBound, 2) + "%)";
    }
    return s + stageTruth(f.matrix, truth) + residualWarningHtml(r.residuals);
}

std::string acceptedToolHtml(const CalibrationStore& s) {
    std::string out;
    if (s.tip) out += "tip in sensor " + vec(*s.tip) + " mm";
    if (s.axis) out += (out.empty() ? "" : "<br>") + std::string("axis in sensor ") + vec(*s.axis, 4);
    return out + " <i>(loaded)</i>";
}

std::string acceptedStageHtml(const StageCalibration& st, const GroundTruth* truth) {
    std::string s;
    for (int i = 0; i < 3; ++i)
        s += "s" + std::to_string(i + 1) + " " + vec(st.matrix.col(i).normalized(), 3) + " · scale " +
             fixed(st.matrix.col(i).norm(), 3) + "<br>";
    return s + "<i>(loaded)</i>" + stageTruth(st.matrix, truth);
}

}  // namespace vrcm
