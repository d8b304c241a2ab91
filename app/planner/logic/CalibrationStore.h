#pragma once
// The station's calibrations: the results awaiting review and the accepted ones (the needle
// tip from the pivot calibration, the needle axis from the spin calibration, the stage
// matrix from the stage calibration), each with how well it was made (the fit's error, for
// the file's provenance), and their reports as the Calibration panel shows them (rich text,
// with the error against the ground truth when the devices offer one). The calibration file
// itself is devices/files/CalibrationFile.h. Plain C++.
#include <optional>
#include <string>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "devices/GroundTruth.h"
#include "devices/files/CalibrationFile.h"
#include "devices/session/CalibrationProcedures.h"

namespace vrcm {

struct CalibrationStore {
    std::optional<Vector3d> tip, axis;             // accepted
    std::optional<StageCalibration> stage;         // accepted
    std::optional<Vector3d> pendingTip, pendingAxis;
    std::optional<StageCalibration> pendingStage;
    // How well the accepted (and pending) parts were made: pivot RMS (mm), spin error (deg),
    // stage residual RMS (mm); absent when unknown (e.g. loaded from an older file).
    std::optional<double> pivotRmsMm, spinErrorDeg, stageResidualMm;
    std::optional<double> pendingPivotRmsMm, pendingSpinErrorDeg, pendingStageResidualMm;
    // Where each accepted part came from: "" calibrated here, else "loaded from FILE".
    std::string tipFrom, axisFrom, stageFrom;

    // The tip to orient a spin calibration with: the accepted one, else the one under review.
    std::optional<Vector3d> tipForSpin() const { return tip ? tip : pendingTip; }
    bool toolReady() const { return tip && axis; }
    bool anyAccepted() const { return tip || axis || stage; }
    ToolCalibration tool() const;  // requires toolReady()
    void clear() { *this = CalibrationStore{}; }

    // The accepted parts as a calibration file, with their provenance (now, how they were
    // made, on `devices`: the device set's description, how well).
    CalibrationFile toFile(const std::string& devices) const;
    // Replaces the accepted parts the file holds (with their quality when it has it).
    void acceptFile(const CalibrationFile& file, const std::string& fileName);
};

std::string pivotReportHtml(const PivotProcedureResult& r, const GroundTruth* truth);
std::string spinReportHtml(const SpinProcedureResult& r, const GroundTruth* truth);
std::string stageReportHtml(const StageProcedureResult& r, const GroundTruth* truth);
std::string acceptedToolHtml(const CalibrationStore& s);
std::string acceptedStageHtml(const StageCalibration& s, const GroundTruth* truth);
// A refusal as the panel shows it (red).
std::string refusalHtml(const std::string& reason);

}  // namespace vrcm
