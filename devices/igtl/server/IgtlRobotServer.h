#pragma once
// Serves any Robot (the simulator in vrcm-sim-server) over the vrcm robot protocol
// (docs/robot-protocol.md), to one controller at a time; a second controller is told the
// robot is busy and disconnected. Safety: a command is executed only after its message passed
// every check (CRC, sizes, device name, syntax); anything malformed ends the session; when a
// session ends for any reason the robot is stopped and disabled, so a lost controller never
// leaves it moving or enabled.
// Handshake: a connection must send HELLO (and, when the server has a shared secret, AUTH with
// the proof for the nonce HELLO answered; devices/igtl/SharedSecret.h) within
// handshakeTimeoutS, or it is closed: a silent connection never holds the one-controller
// lock. Until then every other command is refused. The server binds loopback by default and
// refuses to start on any other address without a secret.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/igtl/server/IgtlPacer.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlSocket.h"
#include "devices/Robot.h"

namespace vrcm {

struct IgtlRobotServerConfig {
    std::string host = "127.0.0.1";
    int port = robotproto::kDefaultPort;  // 0: any free port (see port())
    std::string robotName = "vrcm-sim";   // announced in the HELLO answer
    double messageTimeoutS = 2.0;
    std::uint64_t maxBodyBytes = 1u << 20;
    double handshakeTimeoutS = 5.0;       // HELLO (and AUTH) must be done within this
    std::string secret;                   // shared secret; required unless bound to loopback
    double clockOffsetS = 0.0;  // added to every device time sent (a robot on its own clock)
};

class IgtlRobotServer {
public:
    // `robot` must outlive the server. `worldMutex` (may be null) serialises calls into the
    // robot with other users of the same world; `pacer` (may be null) holds each result until
    // its device time is due in wall-clock time.
    IgtlRobotServer(Robot& robot, IgtlRobotServerConfig cfg, std::mutex* worldMutex = nullptr,
                    DevicePacer* pacer = nullptr);
    ~IgtlRobotServer();
    IgtlRobotServer(const IgtlRobotServer&) = delete;
    IgtlRobotServer& operator=(const IgtlRobotServer&) = delete;

    void start();  // binds and serves in the background; throws a Network Failure
    void stop();
    int port() const { return port_; }
    std::uint64_t motionsExecuted() const { return motions_.load(); }
    std::uint64_t sessions() const { return sessions_.load(); }
    // A controller is being served (a newcomer is refused "busy" meanwhile).
    bool controllerConnected() const { return busy_.load(); }
    // One line per event (connections, protocol errors); called from server threads.
    std::function<void(const std::string&)> log;
    // The simulator extension (SIM_RESET, SIM_TRUTH, SIM_CALIBRATE): set by a server whose
    // robot is simulated, called with the world mutex held. Unset: those verbs are refused.
    std::function<robotproto::Reply(const robotproto::Command&)> simulator;
    // Extra words for the HELLO answer (after the protocol and robot name).
    std::function<std::string()> helloDetails;

private:
    struct Session;
    void acceptLoop();
    void serve(TcpConnection conn);
    void emit(const std::string& line);

    Robot& robot_;
    IgtlRobotServerConfig cfg_;
    std::mutex* worldMutex_;
    DevicePacer* pacer_;
    TcpListener listener_;
    int port_ = 0;
    std::thread acceptThread_;
    std::thread sessionThread_;
    std::atomic<bool> stop_{false};
    std::atomic<bool> busy_{false};
    // The session's connection while it reads commands, and whether it has stopped reading:
    // a controller that hung up is not "another controller" (the next one waits for its
    // session to halt the robot and end, instead of being refused).
    bool sessionGone() const;
    mutable std::mutex sessionMu_;
    const TcpConnection* sessionConn_ = nullptr;
    bool sessionEnding_ = false;
    std::atomic<std::uint64_t> motions_{0};
    std::atomic<std::uint64_t> sessions_{0};
    std::mutex logMu_;
};

}  // namespace vrcm
