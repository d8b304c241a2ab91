#pragma once
// The calibration file (JSON): the station's accepted calibrations, as the planner saves and
// loads them and `vrcm run --calibration FILE` reads them (docs/calibration-format.md):
//
//   {"tool": {"tip_in_sensor_mm": [x, y, z], "axis_in_sensor": [x, y, z]},
//    "stage": {"matrix": [[m11, m12, m13], [m21, m22, m23], [m31, m32, m33]]},
//    "provenance": {"created_utc": "2026-12-15T05:50:00Z", "method": "...", "devices": "...",
//                   "pivot_rms_error_mm": 0.41, "spin_error_deg": 0.05,
//                   "stage_residual_rms_mm": 0.32}}
//
// tip_in_sensor_mm: the needle tip in the sensor frame (pivot calibration); axis_in_sensor:
// the unit needle axis base -> tip in the sensor frame (spin calibration; normalised on
// reading); matrix: row-major, tracker mm per commanded mm (column i = stage axis i times its
// scale; stage calibration). Every part is optional: a file may hold the tool only, the stage
// only, or both; the provenance (when, how, on what devices and how well the calibrations
// were made, after PLUS's calibration files) is optional too, and so is each of its fields,
// so the files the planner wrote before it existed read as they always did. Unknown keys,
// wrong types, non-finite numbers, a zero axis and a singular matrix are refused with one
// message naming the file and the field.
#include <optional>
#include <string>

#include "control/calibration/Calibration.h"
#include "control/core/Error.h"
#include "devices/session/CalibrationProcedures.h"

namespace vrcm {

struct CalibrationProvenance {
    std::string createdUtc;  // ISO 8601, e.g. "2026-12-15T05:50:00Z"; empty when unknown
    std::string method;      // how, e.g. "pivot, spin and stage calibrations (planner)"
    std::string devices;     // on what, e.g. "simulated (default, tracker fob-2004)"
    std::optional<double> pivotRmsErrorMm;
    std::optional<double> spinErrorDeg;
    std::optional<double> stageResidualRmsMm;
    bool empty() const {
        return createdUtc.empty() && method.empty() && devices.empty() && !pivotRmsErrorMm &&
               !spinErrorDeg && !stageResidualRmsMm;
    }
};

struct CalibrationFile {
    std::optional<Vector3d> tipInSensorMm;
    std::optional<Vector3d> axisInSensor;  // unit
    std::optional<StageCalibration> stage;
    CalibrationProvenance provenance;

    bool complete() const { return tipInSensorMm && axisInSensor && stage; }
    // The tool (base = tip - nominal length * axis, as from a calibration) and the stage that
    // a run needs; BadInput naming what the file lacks.
    Result<CalibrationSet> calibrationSet(double nominalNeedleLengthMm = kNominalNeedleLengthMm) const;
    // The file that holds a set's tool (tip, axis) and stage; no provenance.
    static CalibrationFile of(const CalibrationSet& c) {
        CalibrationFile f;
        f.tipInSensorMm = c.tool.tipInSensorMm;
        f.axisInSensor = c.tool.axisInSensor();
        f.stage = c.stage;
        return f;
    }
};

// `origin` (a file name) prefixes every message: "cal.json: stage.matrix: singular (axes
// coplanar)". BadInput for content, Io when the file cannot be read or written.
Result<CalibrationFile> parseCalibrationFile(const std::string& jsonText,
                                             const std::string& origin = "calibration");
Result<CalibrationFile> loadCalibrationFile(const std::string& path);
std::string calibrationFileToJson(const CalibrationFile& file);
Status saveCalibrationFile(const std::string& path, const CalibrationFile& file);

// The present UTC time as createdUtc expects it.
std::string utcTimestamp();

}  // namespace vrcm
