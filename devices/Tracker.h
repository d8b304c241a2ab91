#pragma once
// A tracker: timestamped 6-DOF poses of one tool (the sensor on the tool holder) in the
// tracker frame, each with a status as PLUS reports it. A sample that is not OK carries no
// pose worth using; a stale pose is never reported as new.
#include <optional>
#include <string>

#include "control/geometry/Geometry.h"
#include "devices/DeviceState.h"

namespace vrcm {

enum class ToolStatus { Ok, Missing, OutOfView, OutOfVolume, Invalid };
const char* toString(ToolStatus s);

struct TrackerSample {
    double acquiredAtS = 0.0;  // acquisition time on the device clock (latency already removed)
    ToolStatus status = ToolStatus::Missing;
    Pose sensorToTracker = Pose::Identity();  // meaningful only when status == Ok
};

class Tracker {
public:
    virtual ~Tracker() = default;
    virtual DeviceState state() const = 0;
    // A lifecycle request (devices/DeviceState.h): ok, or why not (devices/DeviceLifecycle.h).
    virtual Status request(DeviceRequest r) = 0;
    virtual std::string toolName() const = 0;
    // Waits for the next new sample (OK or not) for at most timeoutS on the device clock.
    // Returns nullopt when none arrived in time or the tracker is not connected.
    virtual std::optional<TrackerSample> nextSample(double timeoutS) = 0;
};

}  // namespace vrcm
