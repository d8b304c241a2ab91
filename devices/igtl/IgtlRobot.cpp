#include "devices/igtl/IgtlRobot.h"

#include <chrono>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/igtl/SharedSecret.h"

namespace vrcm {

using robotproto::Command;
using robotproto::Outcome;
using robotproto::Reply;
using robotproto::Verb;

namespace {

std::string describe(const Command& c) { return robotproto::formatCommand(c); }

}  // namespace

IgtlRobotClient::IgtlRobotClient(IgtlRobotConfig cfg) : LifecycleDevice("robot"), cfg_(std::move(cfg)) {}

IgtlRobotClient::~IgtlRobotClient() {
    bool wasEnabled = false;
    {
        std::lock_guard<std::mutex> lk(mu_);
        wasEnabled = state() == DeviceState::Enabled && !linkBroken_;
    }
    // Leave the robot disabled (it also disables itself when the connection drops).
    if (wasEnabled) sendCommand(Command{Verb::Disable, {}, {}}, true);
    closeLink();
}

DeviceState IgtlRobotClient::reportedState() const {
    std::lock_guard<std::mutex> lk(mu_);
    return reported_;
}

std::string IgtlRobotClient::robotHello() const {
    std::lock_guard<std::mutex> lk(mu_);
    return hello_;
}

void IgtlRobotClient::faultLocked(ErrorKind kind, const std::string& why, bool replace) {
    enterFault(kind, why, replace);
    linkBroken_ = true;
    if (conn_) conn_->shutdown();
    cv_.notify_all();
}

void IgtlRobotClient::closeLink() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        stopReader_ = true;
        if (conn_) conn_->shutdown();
        cv_.notify_all();
    }
    if (reader_.joinable()) reader_.join();
    std::lock_guard<std::mutex> lk(mu_);
    conn_.reset();
    pending_.clear();
    linkBroken_ = true;
}

std::optional<std::uint32_t> IgtlRobotClient::sendCommand(const Command& c, bool detached) {
    std::uint32_t id = 0;
    TcpConnection* conn = nullptr;
    const std::string text = robotproto::formatCommand(c);
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (!conn_ || linkBroken_) return std::nullopt;
        id = nextId_++;
        if (c.verb != Verb::SimTruth && c.verb != Verb::Status) ++changes_;
        Pending p;
        p.text = text;
        p.detached = detached;
        pending_[id] = p;
        conn = conn_.get();
    }
    try {
        std::lock_guard<std::mutex> sl(sendMu_);
        sendIgtl(*conn, makeString(robotproto::deviceFor("CMD_", id), text), cfg_.messageTimeoutS);
    } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lk(mu_);
        pending_.erase(id);
        faultLocked(ErrorKind::Network, "robot: sending " + text + " failed: " + e.what());
        return std::nullopt;
    }
    return id;
}

Result<Reply> IgtlRobotClient::transact(const Command& c) {
    const auto id = sendCommand(c, false);
    if (!id) return failed();
    const std::string what = "CMD_" + std::to_string(*id) + " (" + describe(c) + ")";
    std::unique_lock<std::mutex> lk(mu_);
    auto ready = [&](bool needDone) {
        auto it = pending_.find(*id);
        if (linkBroken_ || it == pending_.end()) return true;
        return needDone ? it->second.done : it->second.acked;
    };
    std::string timeout;
    if (!cv_.wait_for(lk, std::chrono::duration<double>(cfg_.ackTimeoutS),
                      [&] { return ready(false); })) {
        timeout = "robot did not acknowledge " + what + " within " +
                  shortest(cfg_.ackTimeoutS) + " s";
    } else if (!cv_.wait_for(lk, std::chrono::duration<double>(cfg_.resultTimeoutS),
                             [&] { return ready(true); })) {
        timeout = "robot did not report the end of " + what + " within " +
                  shortest(cfg_.resultTimeoutS) + " s";
    }
    if (!timeout.empty()) {
        pending_.erase(*id);
        lk.unlock();
        // Best effort while the link still carries bytes: ask the robot to halt, then fault.
        sendCommand(Command{Verb::Stop, {}, {}}, true);
        lk.lock();
        faultLocked(ErrorKind::Fault, timeout, true);  // the cause, whatever the STOP attempt hit
        return Error{ErrorKind::Fault, timeout};
    }
    auto it = pending_.find(*id);
    if (it == pending_.end() || !it->second.done) {
        if (it != pending_.end()) pending_.erase(it);
        if (state() != DeviceState::Fault) faultLocked(ErrorKind::Network, "robot: connection lost during " + what);
        return failed();
    }
    Reply r = it->second.result;
    pending_.erase(it);
    return r;
}

void IgtlRobotClient::handle(const IgtlMessage& m) {
    // Called by the reader with mu_ NOT held. Throws a Protocol Failure for anything unexpected.
    if (m.type == "STRING") {
        const auto id = robotproto::idFrom(m.deviceName, "ACK_");
        if (!id) throw Failure(ErrorKind::Protocol, "unexpected STRING '" + m.deviceName + "' from the robot");
        const std::string text = stringOf(m);
        std::lock_guard<std::mutex> lk(mu_);
        auto it = pending_.find(*id);
        if (it == pending_.end() || it->second.acked) {
            throw Failure(ErrorKind::Protocol, "robot acknowledged CMD_" + std::to_string(*id) +
                            ", which is not pending");
        }
        if (text != it->second.text) {
            throw Failure(ErrorKind::Protocol, "robot acknowledged CMD_" + std::to_string(*id) + " as '" + text +
                            "' but it was '" + it->second.text + "'");
        }
        it->second.acked = true;
        cv_.notify_all();
        return;
    }
    if (m.type == "STATUS") {
        const IgtlStatus st = statusOf(m);
        if (m.deviceName == robotproto::kStateDevice) {
            const robotproto::StateReport rep = robotproto::decodeState(st);
            std::lock_guard<std::mutex> lk(mu_);
            reported_ = rep.state;
            if (rep.state == DeviceState::Fault) {
                faultLocked(ErrorKind::Fault, "robot reports a fault" +
                                                  (rep.reason.empty() ? std::string() : ": " + rep.reason));
                return;
            }
            if (rep.state != DeviceState::Enabled) {
                changeState(DeviceState::Enabled, DeviceState::Connected);  // the robot disabled itself (stop, limit...)
            }
            cv_.notify_all();
            return;
        }
        const auto id = robotproto::idFrom(m.deviceName, "RES_");
        if (!id) throw Failure(ErrorKind::Protocol, "unexpected STATUS '" + m.deviceName + "' from the robot");
        const Reply r = robotproto::decodeReply(st);
        std::lock_guard<std::mutex> lk(mu_);
        auto it = pending_.find(*id);
        if (it == pending_.end() || !it->second.acked || it->second.done) {
            throw Failure(ErrorKind::Protocol, "robot reported the end of CMD_" + std::to_string(*id) +
                            ", which is not awaiting a result");
        }
        if (it->second.detached) {
            pending_.erase(it);
        } else {
            it->second.done = true;
            it->second.result = r;
        }
        cv_.notify_all();
        return;
    }
    throw Failure(ErrorKind::Protocol, "unexpected " + m.type + " '" + m.deviceName + "' from the robot");
}

void IgtlRobotClient::readerLoop() {
    TcpConnection* c = nullptr;
    {
        std::lock_guard<std::mutex> lk(mu_);
        c = conn_.get();
    }
    while (!stopReader_.load()) {
        Error failure{ErrorKind::Network, "robot closed the connection"};
        try {
            IgtlMessage m;
            const IgtlRead r = readIgtl(*c, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Idle) continue;
            if (r != IgtlRead::Closed) {
                handle(m);
                continue;
            }
        } catch (const Failure& e) {
            failure = Error{e.kind(), std::string("robot: ") + e.what()};
        } catch (const std::exception& e) {
            failure = Error{ErrorKind::Protocol, std::string("robot: ") + e.what()};
        }
        std::lock_guard<std::mutex> lk(mu_);
        if (!stopReader_.load()) faultLocked(failure.kind, failure.message);
        return;
    }
}

Error IgtlRobotClient::failed() const {
    Error e = faultReason();
    if (e.message.empty()) e = Error{ErrorKind::Network, "robot: the connection is closed"};
    return e;
}

Status IgtlRobotClient::onRequest(DeviceRequest r, DeviceState from, DeviceState to) {
    switch (r) {
        case DeviceRequest::Connect: {
            closeLink();  // joins any reader left from an earlier session
            TcpConnection c;
            try {
                c = TcpConnection::connect(cfg_.host, cfg_.port, cfg_.connectTimeoutS);
            } catch (const Failure& e) {
                return Status::failure(e.kind(), std::string("robot: ") + e.what());
            }
            {
                std::lock_guard<std::mutex> lk(mu_);
                conn_ = std::make_unique<TcpConnection>(std::move(c));
                linkBroken_ = false;
                stopReader_ = false;
                pending_.clear();
                nextId_ = 1;
                reported_ = DeviceState::Disconnected;
                // Connected for the duration of the handshake so a fault can be recorded.
                setState(DeviceState::Connected);
            }
            reader_ = std::thread([this] { readerLoop(); });
            Result<Reply> res = transact(Command{Verb::Hello, {}, cfg_.clientName});
            std::optional<Error> why;
            const std::string where = "robot at " + cfg_.host + ":" + std::to_string(cfg_.port);
            if (!res) {
                why = res.error();
            } else if (res->outcome != Outcome::Completed || res->reason.rfind(robotproto::kProtocol, 0) != 0) {
                // A robot that declines (busy with another controller) may be tried again; one
                // that answers otherwise does not speak the protocol.
                const ErrorKind kind = res->outcome != Outcome::Completed &&
                                               robotproto::errorKindFor(res->outcome) == ErrorKind::Refused
                                           ? ErrorKind::Refused
                                           : ErrorKind::Protocol;
                why = Error{kind, where + " does not speak " + robotproto::kProtocol + " (HELLO answered '" +
                                      robotproto::outcomeName(res->outcome) + " " + res->reason + "')"};
            } else if (const std::size_t at = res->reason.find(" auth=hmac-sha256 nonce="); at != std::string::npos) {
                // The robot asks for the shared secret: prove it, then the AUTH answer is the
                // robot's full HELLO text.
                std::string nonce = res->reason.substr(at + 24);
                nonce = nonce.substr(0, nonce.find(' '));
                if (cfg_.secret.empty()) {
                    why = Error{ErrorKind::BadInput,
                                where + " requires the shared secret (add ?secret_file=FILE to the robot URL)"};
                } else {
                    res = transact(Command{Verb::Auth, {}, authProof(cfg_.secret, nonce)});
                    if (!res) {
                        why = res.error();
                    } else if (res->outcome != Outcome::Completed || res->reason.rfind(robotproto::kProtocol, 0) != 0) {
                        why = Error{ErrorKind::BadInput, where + " refused the shared secret (" +
                                                             robotproto::outcomeName(res->outcome) + " " + res->reason + ")"};
                    }
                }
            }
            if (why) {
                closeLink();
                setState(DeviceState::Disconnected);
                return Status::failure(*why);
            }
            std::lock_guard<std::mutex> lk(mu_);
            hello_ = res->reason;
            return {};
        }
        case DeviceRequest::Enable:
        case DeviceRequest::Disable: {
            const Result<Reply> res =
                transact(Command{r == DeviceRequest::Enable ? Verb::Enable : Verb::Disable, {}, {}});
            if (!res) return Status::failure(res.error());
            if (res->outcome == Outcome::Completed) return {};  // a fault meanwhile stands (the base answers with it)
            const std::string answer = robotproto::outcomeName(res->outcome) +
                                       (res->reason.empty() ? std::string() : " (" + res->reason + ")");
            const ErrorKind kind = robotproto::errorKindFor(res->outcome);
            if (kind == ErrorKind::Refused) return Status::refused("robot refused " + std::string(toString(r)) + ": " + answer);
            // The robot failed (or does not speak the protocol): as any fault, until Reset.
            std::lock_guard<std::mutex> lk(mu_);
            faultLocked(kind, "robot answered " + std::string(toString(r)) + " with " + answer);
            return fault();
        }
        case DeviceRequest::Disconnect: {
            if (from == DeviceState::Enabled) (void)transact(Command{Verb::Disable, {}, {}});
            closeLink();
            setState(to);  // whatever the DISABLE met: the link is closed now
            return {};
        }
        case DeviceRequest::Fault: {
            sendCommand(Command{Verb::Stop, {}, {}}, true);
            closeLink();
            enterFault(ErrorKind::Fault, "robot: fault requested");
            return {};
        }
        case DeviceRequest::Reset: {
            closeLink();
            return {};
        }
    }
    return Status::fault("robot: unknown request");
}

MotionResult IgtlRobotClient::motion(const Command& c) {
    std::uint64_t epoch = 0;
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (state() != DeviceState::Enabled) return refusedMotion(0.0);
        epoch = stopEpoch_;
    }
    const Result<Reply> res = transact(c);
    std::lock_guard<std::mutex> lk(mu_);
    if (!res) return MotionResult{MotionOutcome::RefusedFault, res.message(), 0.0};
    MotionResult out;
    out.outcome = robotproto::motionOutcomeFor(res->outcome);
    out.reason = res->reason;
    out.completedAtS = res->deviceTimeS.value_or(0.0);
    if (stopEpoch_ != epoch && out.outcome == MotionOutcome::Completed) {
        out.outcome = MotionOutcome::Stopped;
        out.reason = "stopped on request (the robot reports the motion had completed)";
    }
    if (out.outcome == MotionOutcome::RefusedFault && state() != DeviceState::Fault) {
        faultLocked(ErrorKind::Fault, "robot refused " + describe(c) + ": " + robotproto::outcomeName(res->outcome) +
                                          (res->reason.empty() ? "" : " (" + res->reason + ")"));
        out.reason = faultReason().message;
    }
    if (out.outcome == MotionOutcome::Stopped) changeState(DeviceState::Enabled, DeviceState::Connected);
    return out;
}

MotionResult IgtlRobotClient::moveStage(const Vector3d& dqMm) {
    return motion(Command{Verb::MoveStage, {dqMm.x(), dqMm.y(), dqMm.z()}, {}});
}

MotionResult IgtlRobotClient::rotate(double dAlphaDeg, double dBetaDeg) {
    return motion(Command{Verb::Rotate, {dAlphaDeg, dBetaDeg}, {}});
}

MotionResult IgtlRobotClient::insert(double dDepthMm) {
    return motion(Command{Verb::Insert, {dDepthMm}, {}});
}

Result<Reply> IgtlRobotClient::call(const Command& c) {
    const DeviceState s = state();
    if (s == DeviceState::Fault) return failed();
    if (s == DeviceState::Disconnected) return Error{ErrorKind::Refused, "robot is disconnected"};
    return transact(c);
}

std::uint64_t IgtlRobotClient::changeCount() const {
    std::lock_guard<std::mutex> lk(mu_);
    return changes_;
}

void IgtlRobotClient::stop() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        ++stopEpoch_;
        changeState(DeviceState::Enabled, DeviceState::Connected);
        cv_.notify_all();
    }
    sendCommand(Command{Verb::Stop, {}, {}}, true);
}

}  // namespace vrcm
