#pragma once
// The vrcm robot protocol over OpenIGTLink (docs/robot-protocol.md), in the manner of the
// BRP protocol of the MRI prostate robots: the controller sends STRING "CMD_<id>" commands,
// the robot acknowledges each with STRING "ACK_<id>" (the command text echoed), then answers
// with STATUS "RES_<id>" (completed, or refused/stopped with a reason) and reports its
// lifecycle state with STATUS "STATE". Shared by the client (IgtlRobotClient) and the server
// (IgtlRobotServer) so both sides parse and print the same text.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "devices/DeviceState.h"
#include "devices/Robot.h"

namespace vrcm {

struct IgtlStatus;

namespace robotproto {

constexpr const char* kProtocol = "vrcm-robot/1";
constexpr int kDefaultPort = 18946;

// SIM_* verbs are the simulator extension (vrcm-sim-server only; a real robot answers them
// with "refused"): SIM_RESET [seed], SIM_TRUTH, SIM_CALIBRATE simulate|ideal.
// AUTH <proof> answers a HELLO that asked for the shared secret (devices/igtl/SharedSecret.h).
enum class Verb {
    Hello, Enable, Disable, MoveStage, Rotate, Insert, Stop, Status,
    SimReset, SimTruth, SimCalibrate, Auth
};
const char* verbName(Verb v);

struct Command {
    Verb verb = Verb::Status;
    std::vector<double> args;  // MOVE_STAGE: dq1 dq2 dq3 (mm); ROTATE: dalpha dbeta (deg);
                               // INSERT: depth (mm)
    std::string text;          // HELLO: the client's name; SIM_CALIBRATE: simulate|ideal;
                               // SIM_RESET: the seed (decimal) or empty; AUTH: the proof
};
std::string formatCommand(const Command& c);
// Parses a command text: BadInput for an unknown verb, a wrong number of arguments, or a
// malformed / non-finite number.
Result<Command> parseCommand(const std::string& text);

// Device names: "CMD_12", "ACK_12", "RES_12"; "STATE" for state reports.
std::string deviceFor(const char* prefix, std::uint32_t id);
std::optional<std::uint32_t> idFrom(const std::string& device, const char* prefix);
constexpr const char* kStateDevice = "STATE";

// The outcome of one command, as RES_<id> carries it.
enum class Outcome { Completed, Limit, NotEnabled, Fault, Stopped, BadCommand, Busy, Refused };
const char* outcomeName(Outcome o);
std::optional<Outcome> outcomeFromName(const std::string& s);
int statusCodeFor(Outcome o);  // the OpenIGTLink STATUS code sent with it
MotionOutcome motionOutcomeFor(Outcome o);
Outcome outcomeFor(MotionOutcome o);
// A failed request on the wire and back (control/core/Error.h), so that the controller tells a
// refusal it may retry from a fault as the robot does. Sent: Refused and BadInput travel as
// `refused`, every other kind (Fault, Network, Protocol, Io) as `fault`. Read: `fault` is Fault,
// `bad-command` is Protocol (the two sides do not speak the same protocol), every other outcome
// but `completed` (`refused`, `busy`, `limit`, `not-enabled`, `stopped`) is Refused.
Outcome outcomeFor(ErrorKind k);
ErrorKind errorKindFor(Outcome o);  // o != Completed

struct Reply {
    Outcome outcome = Outcome::Completed;
    std::optional<double> deviceTimeS;  // when the command ended on the robot's clock
    std::string reason;                 // human-readable; empty when completed
};
IgtlStatus encodeReply(const Reply& r);
// Throws a Protocol Failure when the STATUS is not a well-formed reply.
Reply decodeReply(const IgtlStatus& s);

struct StateReport {
    DeviceState state = DeviceState::Disconnected;
    std::string reason;
};
IgtlStatus encodeState(const StateReport& s);
StateReport decodeState(const IgtlStatus& s);  // throws a Protocol Failure
std::optional<DeviceState> stateFromName(const std::string& s);

}  // namespace robotproto
}  // namespace vrcm
