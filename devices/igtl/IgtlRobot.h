#pragma once
// A Robot driven over OpenIGTLink with the vrcm robot protocol (docs/robot-protocol.md):
// every motion and lifecycle request is a STRING "CMD_<id>" the robot must acknowledge
// (ACK_<id>) within ackTimeoutS and finish (STATUS RES_<id>) within resultTimeoutS. A
// missing acknowledgement or result (Fault), a lost connection (Network), or anything malformed
// or unexpected from the robot (Protocol) puts this client in Fault (devices/DeviceLifecycle.h):
// the pending motion returns RefusedFault with the reason, a STOP is sent if the link still
// works, every later motion is refused until Reset, and fault() says why. A robot that declines
// a request (ENABLE refused, busy with another controller) answers Refused, which may be
// retried. The robot itself stops and disables when its controller's connection goes away.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlSocket.h"
#include "control/core/Error.h"
#include "devices/DeviceLifecycle.h"
#include "devices/Robot.h"

namespace vrcm {

struct IgtlMessage;

struct IgtlRobotConfig {
    std::string host = "127.0.0.1";
    int port = robotproto::kDefaultPort;
    std::string clientName = "vrcm";
    double connectTimeoutS = 2.0;
    double ackTimeoutS = 1.0;      // the robot must acknowledge a command within this
    double resultTimeoutS = 10.0;  // and report its end within this after the acknowledgement
    double messageTimeoutS = 2.0;  // a message begun must be complete within this
    std::uint64_t maxBodyBytes = 1u << 20;
    std::string secret;  // answers a HELLO that asks for AUTH (devices/igtl/SharedSecret.h)
};

class IgtlRobotClient : public LifecycleDevice<Robot> {
public:
    explicit IgtlRobotClient(IgtlRobotConfig cfg);
    ~IgtlRobotClient() override;

    MotionResult moveStage(const Vector3d& dqMm) override;
    MotionResult rotate(double dAlphaDeg, double dBetaDeg) override;
    MotionResult insert(double dDepthMm) override;
    void stop() override;

    const IgtlRobotConfig& config() const { return cfg_; }
    // The lifecycle state the robot last reported (STATE), and the protocol it announced.
    DeviceState reportedState() const;
    std::string robotHello() const;
    // Any protocol command (e.g. the simulator extension, IgtlSimulatorLink), whatever the
    // lifecycle state while connected: the robot's reply, or why there is none (the client
    // faulted: Fault, Network or Protocol; Refused while disconnected).
    Result<robotproto::Reply> call(const robotproto::Command& c);
    // Counts every command sent except SIM_TRUTH and STATUS: when it changes, the robot (or
    // the simulated world behind it) may have changed.
    std::uint64_t changeCount() const;

private:
    struct Pending {
        std::string text;       // the command text, which the ACK must echo
        bool acked = false;
        bool done = false;
        bool detached = false;  // nobody waits (STOP): dropped when done
        robotproto::Reply result;
    };

    MotionResult motion(const robotproto::Command& c);
    // Sends a command and waits for its acknowledgement and result. On a timeout or a broken
    // link the client goes to Fault and the reason is returned.
    Result<robotproto::Reply> transact(const robotproto::Command& c);
    Status onRequest(DeviceRequest r, DeviceState from, DeviceState to) override;
    Error failed() const;  // why a command could not be made (the fault, or a closed link)
    std::optional<std::uint32_t> sendCommand(const robotproto::Command& c, bool detached);
    void readerLoop();
    void handle(const IgtlMessage& m);
    void faultLocked(ErrorKind kind, const std::string& why, bool replace = false);  // mu_ held
    void closeLink();                           // joins the reader; mu_ not held

    IgtlRobotConfig cfg_;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::mutex sendMu_;
    DeviceState reported_ = DeviceState::Disconnected;
    std::string hello_;
    std::unique_ptr<TcpConnection> conn_;
    std::thread reader_;
    std::atomic<bool> stopReader_{false};
    bool linkBroken_ = false;
    std::map<std::uint32_t, Pending> pending_;
    std::uint32_t nextId_ = 1;
    std::uint64_t stopEpoch_ = 0;  // incremented by stop(); a motion seeing it change ends Stopped
    std::uint64_t changes_ = 0;
};

}  // namespace vrcm
