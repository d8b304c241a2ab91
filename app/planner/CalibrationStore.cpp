#include "app/planner/CalibrationStore.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <cmath>

#include "control/calibration/SpinCalibration.h"

namespace vrcm {

namespace {

QString vec(const Vector3d& v, int prec = 2) {
    return QString("(%1, %2, %3)").arg(v.x(), 0, 'f', prec).arg(v.y(), 0, 'f', prec).arg(v.z(), 0, 'f', prec);
}

QString refused(const std::string& reason) {
    return QString("<span style='color:#c02020'><b>Refused:</b> %1</span>").arg(QString::fromStdString(reason).toHtmlEscaped());
}

QString truthLine(const QString& text) { return QString("<br><span style='color:#6040a0'>truth: %1</span>").arg(text); }

QJsonArray jsonVec(const Vector3d& v) { return QJsonArray{v.x(), v.y(), v.z()}; }

bool readVec(const QJsonValue& v, Vector3d& out) {
    const QJsonArray a = v.toArray();
    if (!v.isArray() || a.size() != 3) return false;
    for (int i = 0; i < 3; ++i) {
        if (!a[i].isDouble()) return false;
        out[i] = a[i].toDouble();
        if (!std::isfinite(out[i])) return false;
    }
    return true;
}

}  // namespace

ToolCalibration CalibrationStore::tool() const { return makeToolCalibration(*tip, *axis); }

QByteArray CalibrationStore::toJson() const {
    QJsonObject root;
    if (tip || axis) {
        QJsonObject t;
        if (tip) t["tip_in_sensor_mm"] = jsonVec(*tip);
        if (axis) t["axis_in_sensor"] = jsonVec(*axis);
        root["tool"] = t;
    }
    if (stage) {
        QJsonArray rows;
        for (int r = 0; r < 3; ++r) rows.append(jsonVec(stage->matrix.row(r).transpose()));
        root["stage"] = QJsonObject{{"matrix", rows}};
    }
    return QJsonDocument(root).toJson(QJsonDocument::Indented);
}

QString CalibrationStore::loadJson(const QByteArray& bytes) {
    QJsonParseError err;
    const QJsonDocument doc = QJsonDocument::fromJson(bytes, &err);
    if (doc.isNull()) return QString("not valid JSON: %1").arg(err.errorString());
    if (!doc.isObject()) return "the file must hold one JSON object";
    const QJsonObject root = doc.object();
    for (const QString& k : root.keys())
        if (k != "tool" && k != "stage") return QString("%1: unknown key (expected tool, stage)").arg(k);
    std::optional<Vector3d> newTip, newAxis;
    std::optional<StageCalibration> newStage;
    if (root.contains("tool")) {
        const QJsonObject t = root["tool"].toObject();
        for (const QString& k : t.keys())
            if (k != "tip_in_sensor_mm" && k != "axis_in_sensor") return QString("tool.%1: unknown key").arg(k);
        if (t.contains("tip_in_sensor_mm")) {
            Vector3d v;
            if (!readVec(t["tip_in_sensor_mm"], v)) return "tool.tip_in_sensor_mm: expected three finite numbers";
            newTip = v;
        }
        if (t.contains("axis_in_sensor")) {
            Vector3d v;
            if (!readVec(t["axis_in_sensor"], v)) return "tool.axis_in_sensor: expected three finite numbers";
            if (v.norm() < 1e-9) return "tool.axis_in_sensor: zero vector";
            newAxis = v.normalized();
        }
    }
    if (root.contains("stage")) {
        const QJsonObject s = root["stage"].toObject();
        for (const QString& k : s.keys())
            if (k != "matrix") return QString("stage.%1: unknown key").arg(k);
        const QJsonArray rows = s["matrix"].toArray();
        if (rows.size() != 3) return "stage.matrix: expected three rows";
        StageCalibration st;
        for (int r = 0; r < 3; ++r) {
            Vector3d row;
            if (!readVec(rows[r], row)) return QString("stage.matrix[%1]: expected three finite numbers").arg(r);
            st.matrix.row(r) = row.transpose();
        }
        if (std::abs(st.matrix.determinant()) < 1e-9) return "stage.matrix: singular (axes coplanar)";
        newStage = st;
    }
    if (!newTip && !newAxis && !newStage) return "the file holds no calibration";
    if (newTip) tip = newTip;
    if (newAxis) axis = newAxis;
    if (newStage) stage = newStage;
    return {};
}

QString pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth) {
    const PivotCalibrationResult& f = r.fit;
    if (!f.ok) return refused(f.reason);
    QString s = QString("tip in sensor <b>%1 mm</b><br>pivot point %2 mm<br>RMS error <b>%3 mm</b> (mean %4) · "
                        "%5 poses, %6 outliers · span %7°")
                    .arg(vec(f.tipInSensorMm), vec(f.pivotPointMm))
                    .arg(f.rmsErrorMm, 0, 'f', 2)
                    .arg(f.meanErrorMm, 0, 'f', 2)
                    .arg(f.posesUsed)
                    .arg(f.outliers)
                    .arg(f.rotationSpanDeg, 0, 'f', 0);
    if (truth)
        s += truthLine(QString("tip %1 mm, error <b>%2 mm</b>")
                           .arg(vec(truth->trueTool().tipInSensorMm))
                           .arg((f.tipInSensorMm - truth->trueTool().tipInSensorMm).norm(), 0, 'f', 2));
    return s;
}

QString spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth) {
    const SpinCalibrationResult& f = r.fit;
    if (!f.ok) return refused(f.reason);
    QString s = QString("needle axis in sensor <b>%1</b><br>error %2° · %3 poses · spin range %4°")
                    .arg(vec(f.axisInSensor, 4))
                    .arg(f.errorDeg, 0, 'f', 3)
                    .arg(f.posesUsed)
                    .arg(f.spinRangeDeg, 0, 'f', 0);
    if (truth)
        s += truthLine(QString("axis %1, error <b>%2°</b>")
                           .arg(vec(truth->trueTool().axisInSensor(), 4))
                           .arg(angleBetweenDeg(f.axisInSensor, truth->trueTool().axisInSensor()), 0, 'f', 3));
    return s;
}

namespace {
QString stageTruth(const Matrix3d& m, const GroundTruth* truth) {
    if (!truth) return {};
    const Matrix3d t = truth->stageMatrix();
    QStringList parts;
    for (int i = 0; i < 3; ++i)
        parts << QString("s%1 %2°, scale %3%")
                     .arg(i + 1)
                     .arg(angleBetweenDeg(m.col(i), t.col(i)), 0, 'f', 2)
                     .arg(100.0 * (m.col(i).norm() / t.col(i).norm() - 1.0), 0, 'f', 2);
    return truthLine("axis errors " + parts.join("; "));
}
}  // namespace

QString stageReportHtml(const StageProcedureResult& r, const GroundTruth* truth) {
    const StageAxisCalibrationResult& f = r.fit;
    if (!f.ok) return refused(f.reason);
    QString s;
    for (int i = 0; i < 3; ++i)
        s += QString("s%1 %2 · scale <b>%3</b><br>").arg(i + 1).arg(vec(f.axesInTracker[static_cast<size_t>(i)], 3)).arg(f.scale[i], 0, 'f', 3);
    s += QString("angles between axes %1° / %2° / %3°<br>residual RMS <b>%4 mm</b> · condition %5 · %6 stations")
             .arg(f.interAxisAnglesDeg[0], 0, 'f', 1)
             .arg(f.interAxisAnglesDeg[1], 0, 'f', 1)
             .arg(f.interAxisAnglesDeg[2], 0, 'f', 1)
             .arg(f.residualRmsMm, 0, 'f', 2)
             .arg(f.conditionNumber, 0, 'f', 2)
             .arg(f.stations);
    return s + stageTruth(f.matrix, truth);
}

QString acceptedToolHtml(const CalibrationStore& s) {
    QString out;
    if (s.tip) out += QString("tip in sensor %1 mm").arg(vec(*s.tip));
    if (s.axis) out += QString("%1axis in sensor %2").arg(out.isEmpty() ? "" : "<br>", vec(*s.axis, 4));
    return out + " <i>(loaded)</i>";
}

QString acceptedStageHtml(const StageCalibration& st, const GroundTruth* truth) {
    QString s;
    for (int i = 0; i < 3; ++i)
        s += QString("s%1 %2 · scale %3<br>").arg(i + 1).arg(vec(st.matrix.col(i).normalized(), 3)).arg(st.matrix.col(i).norm(), 0, 'f', 3);
    return s + "<i>(loaded)</i>" + stageTruth(st.matrix, truth);
}

}  // namespace vrcm
