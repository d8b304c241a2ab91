#pragma once
// The lifecycle every device follows (after ros2_control's hardware_interface and IGSTK's
// explicit state tables):
//   Disconnected --connect--> Connected --enable--> Enabled
//   Enabled --disable--> Connected --disconnect--> Disconnected
//   any --fault--> Fault --reset--> Disconnected
// Connected: readable, every motion command refused. Enabled: commands accepted.
// A request that is invalid in the current state is answered with a refusal and ignored.
// The table is applied once, by the devices' lifecycle base (devices/DeviceLifecycle.h);
// requests are answered with control/core's Status.
#include <optional>
#include <string>

#include "control/core/Error.h"

namespace vrcm {

enum class DeviceState { Disconnected, Connected, Enabled, Fault };
enum class DeviceRequest { Connect, Enable, Disable, Disconnect, Fault, Reset };

const char* toString(DeviceState s);
const char* toString(DeviceRequest r);

// The (state, request) -> state table. Returns nullopt when the request is invalid there.
std::optional<DeviceState> nextState(DeviceState s, DeviceRequest r);

// The one wording of a request the table refuses (Refused: it may be retried once the state
// allows it): "robot: 'enable' is not valid while disconnected".
Status refusedRequest(const char* device, DeviceRequest r, DeviceState s);

}  // namespace vrcm
