#include "control/core/Motion.h"

namespace vrcm {

const char* toString(MotionOutcome o) {
    switch (o) {
        case MotionOutcome::Completed: return "completed";
        case MotionOutcome::RefusedLimit: return "limit";
        case MotionOutcome::RefusedNotEnabled: return "not-enabled";
        case MotionOutcome::RefusedFault: return "fault";
        case MotionOutcome::Stopped: return "stopped";
    }
    return "?";
}

}  // namespace vrcm
