#pragma once
// The Data section's transform hierarchy, in the manner of 3D Slicer's transform tree: the
// tracker's frame at the root (the scene's world, mm) and under it each transform the station
// knows, named for what it maps (architecture.md, Naming) and nested under the frame it maps
// into:
//   Tracker
//     NeedleToTracker      the live sensor pose, the tracker's last reading (OK only)
//       NeedleTipToNeedle  the tool tip calibration (pivot): the tip in the sensor frame
//     StageToTracker       the stage calibration: tracker mm per commanded stage mm
//     ImageToTracker       the registration from 3D Slicer (only once one has arrived)
// A calibration is listed once accepted (or loaded). Plain C++: the controller gathers the
// inputs, the panel shows the result.
#include <optional>
#include <string>
#include <vector>

#include "app/planner/logic/CalibrationStore.h"
#include "devices/Tracker.h"
#include "devices/slicer/SlicerInbound.h"

namespace vrcm {

struct TransformNode {
    std::string name;                       // "NeedleToTracker"
    std::string parent;                     // the parent's name; "" for the root
    std::string description;                // what it maps, where it comes from (one sentence)
    std::optional<Eigen::Matrix4d> matrix;  // child to parent, mm; none while unknown
    std::string status;                     // e.g. "live: OK, device time 1.23 s"
};

struct TransformInputs {
    bool trackerConnected = false;
    std::optional<TrackerSample> sensor;  // the tracker's last reading
    const CalibrationStore* calibration = nullptr;
    bool idealCalibration = false;  // runs use the simulator's true calibration
    std::optional<SlicerRegistrationItem> registration;
};

std::vector<TransformNode> transformTree(const TransformInputs& in);

// Four rows of four numbers, `decimals` after the point, columns aligned (as the panel shows
// and Copy puts on the clipboard; Slicer's transform matrices paste from it).
std::string matrixText(const Eigen::Matrix4d& m, int decimals = 3);

}  // namespace vrcm
