#pragma once
// One injected fault as a scenario's `faults` list and the fault catalogue describe it
// (issue 11; docs/scenario-format.md, "faults"; what each kind does: FaultInjection.h).
#include <optional>
#include <string>
#include <vector>

namespace vrcm {

struct FaultSpec {
    enum class Kind {
        DropoutBurst,
        LatencySpike,
        FrozenStream,
        PoseJump,
        NanPose,
        ClockOffset,
        Outliers,
        StuckJoint,
        LostSteps,
        PartialMotion,
        SlowReply,
        MissingReply,
        Disconnect,
        Estop
    };
    Kind kind = Kind::FrozenStream;
    int atMotion = 3;       // the fault begins after this many of the run's motions
    int count = 0;          // samples (dropout, latency spike, pose-jump delay, outlier period)
    double sizeMm = 0.0;    // pose-jump and outlier offset
    double sizeS = 0.0;     // clock offset, latency, reply delay
    double fraction = 0.0;  // lost steps
};
// "dropout-burst", "latency-spike", "frozen-stream", ...
const char* toString(FaultSpec::Kind k);
// The kind of a name toString gives; nullopt for any other text.
std::optional<FaultSpec::Kind> faultKindFromString(const std::string& name);
// Every kind, in catalogue order.
std::vector<FaultSpec::Kind> allFaultKinds();
// A fault of this kind with the catalogue's sizes (atMotion 2): what a scenario's fault
// entry starts from before its own fields apply.
FaultSpec defaultFault(FaultSpec::Kind k);
// Whether the fault is the tracker's (the others are the robot's or the operator's).
bool isTrackerFault(FaultSpec::Kind k);

}  // namespace vrcm
