#include "app/planner/logic/CalibrationStore.h"

#include <nlohmann/json.hpp>

#include <cmath>

#include "app/planner/logic/TextFiles.h"
#include "control/calibration/SpinCalibration.h"
#include "control/core/Text.h"

namespace vrcm {

namespace {

using nlohmann::json;

std::string vec(const Vector3d& v, int prec = 2) {
    return "(" + fixed(v.x(), prec) + ", " + fixed(v.y(), prec) + ", " + fixed(v.z(), prec) + ")";
}

std::string truthLine(const std::string& text) {
    return "<br><span style='color:#6040a0'>truth: " + text + "</span>";
}

json jsonVec(const Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

bool readVec(const json& v, Vector3d& out) {
    if (!v.is_array() || v.size() != 3) return false;
    for (std::size_t i = 0; i < 3; ++i) {
        if (!v[i].is_number()) return false;
        out[static_cast<int>(i)] = v[i].get<double>();
        if (!std::isfinite(out[static_cast<int>(i)])) return false;
    }
    return true;
}

}  // namespace

ToolCalibration CalibrationStore::tool() const { return makeToolCalibration(*tip, *axis); }

std::string CalibrationStore::toJson() const {
    json root = json::object();
    if (tip || axis) {
        json t = json::object();
        if (tip) t["tip_in_sensor_mm"] = jsonVec(*tip);
        if (axis) t["axis_in_sensor"] = jsonVec(*axis);
        root["tool"] = t;
    }
    if (stage) {
        json rows = json::array();
        for (int r = 0; r < 3; ++r) rows.push_back(jsonVec(stage->matrix.row(r).transpose()));
        root["stage"] = {{"matrix", rows}};
    }
    return root.dump(4) + "\n";
}

Status CalibrationStore::loadJson(const std::string& text) {
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& e) {
        return Status::badInput(std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) return Status::badInput("the file must hold one JSON object");
    for (const auto& [k, v] : root.items())
        if (k != "tool" && k != "stage") return Status::badInput(k + ": unknown key (expected tool, stage)");
    std::optional<Vector3d> newTip, newAxis;
    std::optional<StageCalibration> newStage;
    if (root.contains("tool")) {
        const json& t = root["tool"];
        if (!t.is_object()) return Status::badInput("tool: expected an object");
        for (const auto& [k, v] : t.items())
            if (k != "tip_in_sensor_mm" && k != "axis_in_sensor") return Status::badInput("tool." + k + ": unknown key");
        if (t.contains("tip_in_sensor_mm")) {
            Vector3d v;
            if (!readVec(t["tip_in_sensor_mm"], v)) return Status::badInput("tool.tip_in_sensor_mm: expected three finite numbers");
            newTip = v;
        }
        if (t.contains("axis_in_sensor")) {
            Vector3d v;
            if (!readVec(t["axis_in_sensor"], v)) return Status::badInput("tool.axis_in_sensor: expected three finite numbers");
            if (v.norm() < 1e-9) return Status::badInput("tool.axis_in_sensor: zero vector");
            newAxis = v.normalized();
        }
    }
    if (root.contains("stage")) {
        const json& s = root["stage"];
        if (!s.is_object()) return Status::badInput("stage: expected an object");
        for (const auto& [k, v] : s.items())
            if (k != "matrix") return Status::badInput("stage." + k + ": unknown key");
        const json rows = s.value("matrix", json());
        if (!rows.is_array() || rows.size() != 3) return Status::badInput("stage.matrix: expected three rows");
        StageCalibration st;
        for (int r = 0; r < 3; ++r) {
            Vector3d row;
            if (!readVec(rows[static_cast<std::size_t>(r)], row))
                return Status::badInput(format("stage.matrix[%d]: expected three finite numbers", r));
            st.matrix.row(r) = row.transpose();
        }
        if (std::abs(st.matrix.determinant()) < 1e-9) return Status::badInput("stage.matrix: singular (axes coplanar)");
        newStage = st;
    }
    if (!newTip && !newAxis && !newStage) return Status::badInput("the file holds no calibration");
    if (newTip) tip = newTip;
    if (newAxis) axis = newAxis;
    if (newStage) stage = newStage;
    return {};
}

std::string refusalHtml(const std::string& reason) {
    return "<span style='color:#c02020'><b>Refused:</b> " + htmlEscaped(reason) + "</span>";
}

std::string pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth) {
    const PivotCalibrationResult& f = r.fit;
    if (!f.ok) return refusalHtml(f.reason);
    std::string s = "tip in sensor <b>" + vec(f.tipInSensorMm) + " mm</b><br>pivot point " + vec(f.pivotPointMm) +
                    " mm<br>RMS error <b>" + fixed(f.rmsErrorMm, 2) + " mm</b> (mean " + fixed(f.meanErrorMm, 2) +
                    ") · " + std::to_string(f.posesUsed) + " poses, " + std::to_string(f.outliers) +
                    " outliers · span " + fixed(f.rotationSpanDeg, 0) + "°";
    if (truth)
        s += truthLine("tip " + vec(truth->trueTool().tipInSensorMm) + " mm, error <b>" +
                       fixed((f.tipInSensorMm - truth->trueTool().tipInSensorMm).norm(), 2) + " mm</b>");
    return s;
}

std::string spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth) {
    const SpinCalibrationResult& f = r.fit;
    if (!f.ok) return refusalHtml(f.reason);
    std::string s = "needle axis in sensor <b>" + vec(f.axisInSensor, 4) + "</b><br>error " + fixed(f.errorDeg, 3) +
                    "° · " + std::to_string(f.posesUsed) + " poses · spin range " + fixed(f.spinRangeDeg, 0) + "°";
    if (truth)
        s += truthLine("axis " + vec(truth->trueTool().axisInSensor(), 4) + ", error <b>" +
                       fixed(angleBetweenDeg(f.axisInSensor, truth->trueTool().axisInSensor()), 3) + "°</b>");
    return s;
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
    if (!f.ok) return refusalHtml(f.reason);
    std::string s;
    for (int i = 0; i < 3; ++i)
        s += "s" + std::to_string(i + 1) + " " + vec(f.axesInTracker[static_cast<std::size_t>(i)], 3) + " · scale <b>" +
             fixed(f.scale[i], 3) + "</b><br>";
    s += "angles between axes " + fixed(f.interAxisAnglesDeg[0], 1) + "° / " + fixed(f.interAxisAnglesDeg[1], 1) +
         "° / " + fixed(f.interAxisAnglesDeg[2], 1) + "°<br>residual RMS <b>" + fixed(f.residualRmsMm, 2) +
         " mm</b> · condition " + fixed(f.conditionNumber, 2) + " · " + std::to_string(f.stations) + " stations";
    return s + stageTruth(f.matrix, truth);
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
