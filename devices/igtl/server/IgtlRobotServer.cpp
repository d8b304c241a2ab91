#include "devices/igtl/server/IgtlRobotServer.h"

#include <optional>

#include "control/core/Text.h"

#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/SharedSecret.h"

namespace vrcm {

using robotproto::Command;
using robotproto::Outcome;
using robotproto::Reply;
using robotproto::Verb;

IgtlRobotServer::IgtlRobotServer(Robot& robot, IgtlRobotServerConfig cfg, std::mutex* worldMutex,
                                 DevicePacer* pacer)
    : robot_(robot), cfg_(std::move(cfg)), worldMutex_(worldMutex), pacer_(pacer) {}

IgtlRobotServer::~IgtlRobotServer() { stop(); }

void IgtlRobotServer::emit(const std::string& line) {
    std::lock_guard<std::mutex> lk(logMu_);
    if (log) log(line);
}

void IgtlRobotServer::start() {
    // Anyone who can connect could move the robot: beyond loopback, not without the shared
    // secret (checked before anything listens there).
    if (cfg_.secret.empty() && !isLoopbackHost(cfg_.host)) {
        throw Failure(ErrorKind::BadInput, "robot server: " + cfg_.host +
                                               " is not a loopback address; listening there needs a shared secret "
                                               "(docs/robot-protocol.md, Security)");
    }
    listener_ = TcpListener::bind(cfg_.host, cfg_.port);
    port_ = listener_.port();
    {
        std::optional<std::lock_guard<std::mutex>> lk;
        if (worldMutex_) lk.emplace(*worldMutex_);
        if (robot_.state() == DeviceState::Disconnected) {
            const Status a = robot_.request(DeviceRequest::Connect);
            if (!a) throw Failure(a.kind(), "robot server: the robot refused to connect: " + a.message());
        }
    }
    stop_ = false;
    acceptThread_ = std::thread([this] { acceptLoop(); });
    emit("robot: listening on " + listener_.host() + ":" + std::to_string(port_));
}

void IgtlRobotServer::stop() {
    stop_ = true;
    if (acceptThread_.joinable()) acceptThread_.join();
    if (sessionThread_.joinable()) sessionThread_.join();
    listener_.close();
}

void IgtlRobotServer::acceptLoop() {
    while (!stop_.load()) {
        std::optional<TcpConnection> c = listener_.accept(0.1);
        if (!c) continue;
        if (busy_.load() && !sessionGone()) {
            // One controller at a time: answer the newcomer's first command with a refusal.
            emit("robot: refusing " + c->peer() + ": another controller is connected");
            try {
                IgtlMessage m;
                if (readIgtl(*c, 1.0, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m) ==
                        IgtlRead::Message &&
                    m.type == "STRING") {
                    if (const auto id = robotproto::idFrom(m.deviceName, "CMD_")) {
                        sendIgtl(*c, makeString(robotproto::deviceFor("ACK_", *id), stringOf(m)),
                                 1.0);
                        Reply r{Outcome::Refused, std::nullopt,
                                 "busy: another controller is connected"};
                        sendIgtl(*c,
                                 makeStatus(robotproto::deviceFor("RES_", *id),
                                            robotproto::encodeReply(r)),
                                 1.0);
                    }
                }
            } catch (const std::exception&) {
                // The newcomer is dropped either way.
            }
            continue;
        }
        // A controller that hung up: its session halts and disables the robot, then ends.
        if (sessionThread_.joinable()) sessionThread_.join();
        {
            std::lock_guard<std::mutex> lk(sessionMu_);
            sessionEnding_ = false;
        }
        busy_ = true;
        ++sessions_;
        sessionThread_ = std::thread([this, conn = std::move(*c)]() mutable {
            serve(std::move(conn));
            busy_ = false;
        });
    }
}

bool IgtlRobotServer::sessionGone() const {
    std::lock_guard<std::mutex> lk(sessionMu_);
    return sessionEnding_ || (sessionConn_ && sessionConn_->peerHungUp());
}

void IgtlRobotServer::serve(TcpConnection conn) {
    const std::string peer = conn.peer();
    {
        std::lock_guard<std::mutex> lk(sessionMu_);
        sessionConn_ = &conn;
    }
    emit("robot: controller " + peer + " connected");
    {
        // Every session starts disabled (docs/robot-protocol.md: STATE connected after HELLO),
        // whatever the device was left in: a new controller enables it explicitly.
        std::optional<std::lock_guard<std::mutex>> lk;
        if (worldMutex_) lk.emplace(*worldMutex_);
        if (robot_.state() == DeviceState::Enabled) (void)robot_.request(DeviceRequest::Disable);
    }
    std::thread motionThread;
    std::atomic<bool> motionBusy{false};
    std::atomic<bool> cancelPace{false};
    std::atomic<bool> sendFailed{false};
    std::mutex sendMu;
    auto send = [&](const IgtlMessage& m) {
        std::lock_guard<std::mutex> lk(sendMu);
        sendIgtl(conn, m, cfg_.messageTimeoutS);
    };
    auto stateNow = [&] {
        std::optional<std::lock_guard<std::mutex>> lk;
        if (worldMutex_) lk.emplace(*worldMutex_);
        return robot_.state();
    };
    std::atomic<int> reported{-1};  // the DeviceState last sent in a STATE message
    auto sendState = [&](const std::string& reason) {
        const DeviceState st = stateNow();
        reported = static_cast<int>(st);
        send(makeStatus(robotproto::kStateDevice,
                        robotproto::encodeState(robotproto::StateReport{st, reason})));
    };
    // The robot may change state on its own (a fault, a stop from elsewhere): report it. The
    // world is not waited for; a busy world is looked at again on the next idle turn.
    auto reportChanges = [&] {
        if (reported.load() < 0 || motionBusy.load()) return;
        std::unique_lock<std::mutex> lk;
        if (worldMutex_) {
            lk = std::unique_lock<std::mutex>(*worldMutex_, std::try_to_lock);
            if (!lk.owns_lock()) return;
        }
        const DeviceState st = robot_.state();
        if (static_cast<int>(st) == reported.load()) return;
        lk = {};
        reported = static_cast<int>(st);
        send(makeStatus(robotproto::kStateDevice,
                        robotproto::encodeState(robotproto::StateReport{st, "changed"})));
    };
    auto sendResult = [&](std::uint32_t id, const Reply& r) {
        send(makeStatus(robotproto::deviceFor("RES_", id), robotproto::encodeReply(r)));
    };

    std::string endReason = "server stopping";
    // The handshake: HELLO, then AUTH when the server has a secret, before the deadline.
    bool helloDone = false;
    bool authenticated = cfg_.secret.empty();
    std::string nonce;
    const Deadline handshakeBy = deadlineIn(cfg_.handshakeTimeoutS);
    auto helloText = [&] {
        std::string hello = std::string(robotproto::kProtocol) + " " + cfg_.robotName;
        if (helloDetails) {
            std::optional<std::lock_guard<std::mutex>> lk;
            if (worldMutex_) lk.emplace(*worldMutex_);
            const std::string more = helloDetails();
            if (!more.empty()) hello += " " + more;
        }
        return hello;
    };

    try {
        while (!stop_.load() && !sendFailed.load()) {
            if (!(helloDone && authenticated) && secondsUntil(handshakeBy) <= 0) {
                throw Failure(ErrorKind::Protocol, std::string("no ") + (helloDone ? "AUTH" : "HELLO") + " within " +
                                                       shortest(cfg_.handshakeTimeoutS) + " s of connecting");
            }
            IgtlMessage m;
            const IgtlRead rd = readIgtl(conn, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (rd == IgtlRead::Idle) {
                if (helloDone && authenticated) reportChanges();
                continue;
            }
            if (rd == IgtlRead::Closed) {
                endReason = "the controller closed the connection";
                break;
            }
            if (m.type != "STRING") {
                throw Failure(ErrorKind::Protocol, "unexpected " + m.type + " '" + m.deviceName +
                                "': the robot accepts only STRING CMD_<id> commands");
            }
            const auto id = robotproto::idFrom(m.deviceName, "CMD_");
            if (!id) {
                throw Failure(ErrorKind::Protocol, "STRING '" + m.deviceName + "' is not a command (CMD_<id>)");
            }
            const std::string text = stringOf(m);
            send(makeString(robotproto::deviceFor("ACK_", *id), text));
            const Result<Command> cmd = robotproto::parseCommand(text);
            if (!cmd) {
                sendResult(*id, Reply{Outcome::BadCommand, std::nullopt, cmd.message()});
                continue;
            }
            if (cmd->verb != Verb::Hello && cmd->verb != Verb::Auth && !(helloDone && authenticated)) {
                sendResult(*id, Reply{Outcome::Refused, std::nullopt,
                                      helloDone ? "AUTH first: this robot requires the shared secret"
                                                : "HELLO first"});
                continue;
            }
            switch (cmd->verb) {
                case Verb::Hello: {
                    helloDone = true;
                    if (!authenticated) {
                        // Nothing about the robot or its world before the proof: the protocol,
                        // the name and what to prove.
                        nonce = newNonce();
                        sendResult(*id, Reply{Outcome::Completed, std::nullopt,
                                              std::string(robotproto::kProtocol) + " " + cfg_.robotName +
                                                  " auth=hmac-sha256 nonce=" + nonce});
                        break;
                    }
                    sendResult(*id, Reply{Outcome::Completed, std::nullopt, helloText()});
                    sendState("hello " + cmd->text);
                    break;
                }
                case Verb::Auth: {
                    if (cfg_.secret.empty() || authenticated || !helloDone) {
                        sendResult(*id, Reply{Outcome::Refused, std::nullopt,
                                              cfg_.secret.empty() ? "this robot takes no AUTH"
                                              : authenticated     ? "already authenticated"
                                                                  : "HELLO first"});
                        break;
                    }
                    if (!sameProof(cmd->text, authProof(cfg_.secret, nonce))) {
                        sendResult(*id, Reply{Outcome::Refused, std::nullopt, "wrong proof for the nonce"});
                        throw Failure(ErrorKind::Protocol, "AUTH with a wrong proof");
                    }
                    authenticated = true;
                    sendResult(*id, Reply{Outcome::Completed, std::nullopt, helloText()});
                    sendState("authenticated");
                    break;
                }
                case Verb::SimReset:
                case Verb::SimTruth:
                case Verb::SimCalibrate: {
                    if (!simulator) {
                        sendResult(*id, Reply{Outcome::Refused, std::nullopt,
                                               "this robot is not a simulator"});
                        break;
                    }
                    if (motionBusy.load()) {
                        sendResult(*id, Reply{Outcome::Busy, std::nullopt,
                                               "a motion is under way"});
                        break;
                    }
                    Reply res;
                    {
                        std::optional<std::lock_guard<std::mutex>> lk;
                        if (worldMutex_) lk.emplace(*worldMutex_);
                        res = simulator(*cmd);
                    }
                    sendResult(*id, res);
                    if (cmd->verb != Verb::SimTruth) sendState(robotproto::verbName(cmd->verb));
                    break;
                }
                case Verb::Status:
                    sendResult(*id, Reply{Outcome::Completed, std::nullopt,
                                           std::string("state=") + toString(stateNow())});
                    sendState("status");
                    break;
                case Verb::Enable:
                case Verb::Disable: {
                    const bool enable = cmd->verb == Verb::Enable;
                    Status a;
                    {
                        std::optional<std::lock_guard<std::mutex>> lk;
                        if (worldMutex_) lk.emplace(*worldMutex_);
                        const DeviceState s = robot_.state();
                        if (enable && s == DeviceState::Enabled) {
                            a = Status::success();
                        } else if (!enable && s == DeviceState::Connected) {
                            a = Status::success();
                        } else {
                            a = robot_.request(enable ? DeviceRequest::Enable
                                                      : DeviceRequest::Disable);
                        }
                    }
                    sendResult(*id, a ? Reply{Outcome::Completed, std::nullopt, {}}
                                      : Reply{robotproto::outcomeFor(a.kind()), std::nullopt, a.message()});
                    sendState(enable ? "enable" : "disable");
                    break;
                }
                case Verb::Stop:
                    robot_.stop();  // safe from any thread; never waits behind a motion
                    cancelPace = true;
                    sendResult(*id, Reply{Outcome::Completed, std::nullopt, {}});
                    sendState("stop");
                    break;
                case Verb::MoveStage:
                case Verb::Rotate:
                case Verb::Insert: {
                    if (motionBusy.load()) {
                        sendResult(*id, Reply{Outcome::Busy, std::nullopt,
                                               "a motion is under way"});
                        break;
                    }
                    if (motionThread.joinable()) motionThread.join();
                    motionBusy = true;
                    cancelPace = false;
                    const Command c = *cmd;
                    const std::uint32_t cid = *id;
                    motionThread = std::thread([&, c, cid] {
                        MotionResult r;
                        {
                            std::optional<std::lock_guard<std::mutex>> lk;
                            if (worldMutex_) lk.emplace(*worldMutex_);
                            if (c.verb == Verb::MoveStage) {
                                r = robot_.moveStage(Vector3d(c.args[0], c.args[1], c.args[2]));
                            } else if (c.verb == Verb::Rotate) {
                                r = robot_.rotate(c.args[0], c.args[1]);
                            } else {
                                r = robot_.insert(c.args[0]);
                            }
                        }
                        ++motions_;
                        if (pacer_ && r.ok()) pacer_->waitUntil(r.completedAtS, &cancelPace);
                        // Free before the result goes out: the controller may answer it with
                        // its next motion at once.
                        motionBusy = false;
                        try {
                            sendResult(cid, Reply{robotproto::outcomeFor(r.outcome),
                                                  r.completedAtS + cfg_.clockOffsetS, r.reason});
                            if (!r.ok()) sendState(std::string("motion ") + toString(r.outcome));
                        } catch (const std::exception&) {
                            sendFailed = true;
                        }
                    });
                    break;
                }
            }
        }
    } catch (const std::exception& e) {
        endReason = e.what();
    }
    if (sendFailed.load()) endReason = "sending to the controller failed";
    {
        std::lock_guard<std::mutex> lk(sessionMu_);
        sessionConn_ = nullptr;
        sessionEnding_ = true;
    }
    // Whatever ended the session: halt, wait for the motion under way, and disable.
    robot_.stop();
    cancelPace = true;
    if (motionThread.joinable()) motionThread.join();
    {
        std::optional<std::lock_guard<std::mutex>> lk;
        if (worldMutex_) lk.emplace(*worldMutex_);
        if (robot_.state() == DeviceState::Enabled) (void)robot_.request(DeviceRequest::Disable);
    }
    conn.close();
    emit("robot: controller " + peer + " disconnected: " + endReason);
}

}  // namespace vrcm
