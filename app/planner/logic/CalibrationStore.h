#pragma once
// The station's calibrations: the results awaiting review and the accepted ones (the needle
// tip from the pivot calibration, the needle axis from the spin calibration, the stage
// matrix from the stage calibration), their reports as the Calibration panel shows them
// (rich text, with the error against the simulator's truth when there is one), and the
// calibration file (JSON):
//   {"tool": {"tip_in_sensor_mm": [x,y,z], "axis_in_sensor": [x,y,z]},
//    "stage": {"matrix": [[..],[..],[..]]}}   (row-major, tracker mm per commanded mm)
// Either part may be missing; what is present counts as accepted when loaded. Plain C++.
#include <optional>
#include <string>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "devices/GroundTruth.h"
#include "devices/session/CalibrationProcedures.h"

namespace vrcm {

struct CalibrationStore {
    std::optional<Vector3d> tip, axis;             // accepted
    std::optional<StageCalibration> stage;         // accepted
    std::optional<Vector3d> pendingTip, pendingAxis;
    std::optional<StageCalibration> pendingStage;

    // The tip to orient a spin calibration with: the accepted one, else the one under review.
    std::optional<Vector3d> tipForSpin() const { return tip ? tip : pendingTip; }
    bool toolReady() const { return tip && axis; }
    bool anyAccepted() const { return tip || axis || stage; }
    ToolCalibration tool() const;  // requires toolReady()
    void clear() { *this = CalibrationStore{}; }

    std::string toJson() const;
    // Replaces the accepted parts found in the text; a BadInput error naming the field, and
    // nothing changed, when the text is not a calibration.
    Status loadJson(const std::string& text);
};

std::string pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth);
std::string spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth);
std::string stageReportHtml(const StageProcedureResult& r, const GroundTruth* truth);
std::string acceptedToolHtml(const CalibrationStore& s);
std::string acceptedStageHtml(const StageCalibration& s, const GroundTruth* truth);
// A refusal as the panel shows it (red).
std::string refusalHtml(const std::string& reason);

}  // namespace vrcm
