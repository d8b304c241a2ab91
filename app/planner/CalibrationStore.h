#pragma once
// The station's calibrations: the results awaiting review and the accepted ones (the needle
// tip from the pivot calibration, the needle axis from the spin calibration, the stage
// matrix from the stage calibration), their reports as the Calibration panel shows them
// (with the error against the simulator's truth when there is one), and the calibration
// file (JSON):
//   {"tool": {"tip_in_sensor_mm": [x,y,z], "axis_in_sensor": [x,y,z]},
//    "stage": {"matrix": [[..],[..],[..]]}}   (row-major, tracker mm per commanded mm)
// Either part may be missing; what is present counts as accepted when loaded.
#include <QByteArray>
#include <QString>
#include <optional>

#include "control/calibration/Calibration.h"
#include "devices/session/CalibrationProcedures.h"
#include "devices/GroundTruth.h"

namespace vrcm {

struct CalibrationStore {
    std::optional<Vector3d> tip, axis;             // accepted
    std::optional<StageCalibration> stage;         // accepted
    std::optional<Vector3d> pendingTip, pendingAxis;
    std::optional<StageCalibration> pendingStage;

    // The tip to orient a spin calibration with: the accepted one, else the one under review.
    std::optional<Vector3d> tipForSpin() const { return tip ? tip : pendingTip; }
    bool toolReady() const { return tip && axis; }
    ToolCalibration tool() const;  // requires toolReady()
    void clear() { *this = CalibrationStore{}; }

    QByteArray toJson() const;
    // Replaces the accepted parts found in the file; "" or an error naming the field.
    QString loadJson(const QByteArray& bytes);
};

QString pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth);
QString spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth);
QString stageReportHtml(const StageProcedureResult& r, const GroundTruth* truth);
QString acceptedToolHtml(const CalibrationStore& s);
QString acceptedStageHtml(const StageCalibration& s, const GroundTruth* truth);

}  // namespace vrcm
