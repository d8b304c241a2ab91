#pragma once
// A tracker: timestamped 6-DOF poses of one tool (the sensor on the tool holder) in the
// tracker frame, each with a status as PLUS reports it. A sample that is not OK carries no
// pose worth using; a stale pose is never reported as new.
#include <limits>
#include <optional>
#include <string>

#include "control/geometry/Geometry.h"
#include "devices/DeviceState.h"

namespace vrcm {

enum class ToolStatus { Ok, Missing, OutOfView, OutOfVolume, Invalid };
const char* toString(ToolStatus s);

struct TrackerSample {
    double acquiredAtS = 0.0;  // acquisition time on the device clock (latency already removed)
    // Arrival on this machine's monotonic clock (devices/Clock.h, monotonicNowS) as the link
    // received it; NaN when the device does not stamp arrivals (the in-process simulator,
    // whose Clock is the time base).
    double receivedAtS = std::numeric_limits<double>::quiet_NaN();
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
    // The last problem the link to the tracker met (a refused message, a lost connection, a
    // failed reconnection); ok when none, or when the tracker cannot tell. A run that ends
    // tracker-lost says it, so that the cause reaches the user (issue 12, defect 4).
    virtual Status lastProblem() const { return Status::success(); }
};

}  // namespace vrcm
