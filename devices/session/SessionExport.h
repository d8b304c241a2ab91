#pragma once
// A session log (devices/session/SessionLog.h) in the forms the tools users already have:
//   sessionSequence   the tracker stream as a PLUS sequence metafile (devices/files/SequenceFile.h)
//                     for 3D Slicer's Sequences module and PLUS's tools: one frame per tracker
//                     sample the session drew, in order, with
//                       NeedleToTracker      the tracked sensor pose as the tracker reported it
//                                            (identity when the sample is not OK), its status
//                                            (OK, MISSING, OUT_OF_VIEW, ...) and timestamp;
//                       NeedleTipToTracker   the needle as the controller knows it: the frame at
//                                            the calibrated tip, z along the calibrated axis (base
//                                            to tip), advanced by the insertion depth commanded
//                                            and completed by the sample's time (only with
//                                            calibrations; same status);
//                     and the constant NeedleTipToNeedleTransform (the tool calibration) in the
//                     header. Device time in seconds; mm.
//   sessionStepsCsv   the per-step trace: one row per session step (StepEvent), the measured and,
//                     in simulation, the true state.
//   sessionResultCsv  the result table row, with the planner's results columns.
#include <string>

#include "devices/files/SequenceFile.h"
#include "devices/session/SessionLog.h"

namespace vrcm {

// The tool calibration as a frame: origin at the tip, z along the axis (base to tip), x the
// unit vector perpendicular to z nearest the sensor's x (its y when z is along x).
Pose needleTipToSensor(const ToolCalibration& tool);

SequenceFile sessionSequence(const SessionLog& log);
std::string sessionStepsCsv(const SessionLog& log);
// BadInput when the log holds no result (a run cut short).
Result<std::string> sessionResultCsv(const SessionLog& log);

}  // namespace vrcm
