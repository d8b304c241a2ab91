#pragma once
// The lifecycle every device follows (after ros2_control's hardware_interface and IGSTK's
// explicit state tables):
//   Disconnected --connect--> Connected --enable--> Enabled
//   Enabled --disable--> Connected --disconnect--> Disconnected
//   any --fault--> Fault --reset--> Disconnected
// Connected: readable, every motion command refused. Enabled: commands accepted.
// A request that is invalid in the current state is answered with a refusal and ignored.
#include <optional>
#include <string>

namespace vrcm {

enum class DeviceState { Disconnected, Connected, Enabled, Fault };
enum class DeviceRequest { Connect, Enable, Disable, Disconnect, Fault, Reset };

const char* toString(DeviceState s);
const char* toString(DeviceRequest r);

// The (state, request) -> state table. Returns nullopt when the request is invalid there.
std::optional<DeviceState> nextState(DeviceState s, DeviceRequest r);

// The answer to a lifecycle request: ok, or the reason it was refused.
struct DeviceAnswer {
    bool ok = true;
    std::string reason;  // empty when ok
    static DeviceAnswer accepted() { return {}; }
    static DeviceAnswer refused(std::string why) { return {false, std::move(why)}; }
};

}  // namespace vrcm
