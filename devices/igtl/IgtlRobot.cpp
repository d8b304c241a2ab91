#include "devices/igtl/IgtlRobot.h"

#include <chrono>

#include "control/core/Text.h"
#include "devices/igtl/IgtlWire.h"

namespace vrcm {

using robotproto::Command;
using robotproto::Outcome;
using robotproto::Reply;
using robotproto::Verb;

namespace {

std::string describe(const Command& c) { return robotproto::formatCommand(c); }

}  // namespace

IgtlRobotClient::IgtlRobotClient(IgtlRobotConfig cfg) : cfg_(std::move(cfg)) {}

IgtlRobotClient::~IgtlRobotClient() {
    bool wasEnabled = false;
    {
        std::lock_guard<std::mutex> lk(mu_);
        wasEnabled = state_ == DeviceState::Enabled && !linkBroken_;
    }
    // Leave the robot disabled (it also disables itself when the connection drops).
    if (wasEnabled) sendCommand(Command{Verb::Disable, {}, {}}, true);
    closeLink();
}

DeviceState IgtlRobotClient::state() const {
    std::lock_guard<std::mutex> lk(mu_);
    return state_;
}

std::string IgtlRobotClient::lastError() const {
    std::lock_guard<std::mutex> lk(mu_);
    return lastError_;
}

DeviceState IgtlRobotClient::reportedState() const {
    std::lock_guard<std::mutex> lk(mu_);
    return reported_;
}

std::string IgtlRobotClient::robotHello() const {
    std::lock_guard<std::mutex> lk(mu_);
    return hello_;
}

void IgtlRobotClient::faultLocked(const std::string& why) {
    if (state_ != DeviceState::Fault) lastError_ = why;
    state_ = DeviceState::Fault;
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
        faultLocked("robot: sending " + text + " failed: " + e.what());
        return std::nullopt;
    }
    return id;
}

std::optional<Reply> IgtlRobotClient::transact(const Command& c) {
    const auto id = sendCommand(c, false);
    if (!id) return std::nullopt;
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
        faultLocked(timeout);
        lastError_ = timeout;  // the timeout is the cause, whatever the STOP attempt hit
        return std::nullopt;
    }
    auto it = pending_.find(*id);
    if (it == pending_.end() || !it->second.done) {
        if (it != pending_.end()) pending_.erase(it);
        if (state_ != DeviceState::Fault) faultLocked("robot: connection lost during " + what);
        return std::nullopt;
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
                faultLocked("robot reports a fault" +
                            (rep.reason.empty() ? std::string() : ": " + rep.reason));
                return;
            }
            if (rep.state != DeviceState::Enabled && state_ == DeviceState::Enabled) {
                state_ = DeviceState::Connected;  // the robot disabled itself (stop, limit...)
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
        std::string failure;
        try {
            IgtlMessage m;
            const IgtlRead r = readIgtl(*c, 0.1, cfg_.messageTimeoutS, cfg_.maxBodyBytes, m);
            if (r == IgtlRead::Idle) continue;
            if (r == IgtlRead::Closed) {
                failure = "robot closed the connection";
            } else {
                handle(m);
                continue;
            }
        } catch (const std::exception& e) {
            failure = std::string("robot: ") + e.what();
        }
        std::lock_guard<std::mutex> lk(mu_);
        if (!stopReader_.load()) faultLocked(failure);
        return;
    }
}

DeviceAnswer IgtlRobotClient::request(DeviceRequest r) {
    DeviceState current;
    {
        std::lock_guard<std::mutex> lk(mu_);
        current = state_;
    }
    const auto next = nextState(current, r);
    if (!next) {
        return DeviceAnswer::refused(std::string("robot: '") + toString(r) +
                                     "' is not valid while " + toString(current));
    }
    switch (r) {
        case DeviceRequest::Connect: {
            closeLink();  // joins any reader left from an earlier session
            TcpConnection c;
            try {
                c = TcpConnection::connect(cfg_.host, cfg_.port, cfg_.connectTimeoutS);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lk(mu_);
                lastError_ = std::string("robot: ") + e.what();
                return DeviceAnswer::refused(lastError_);
            }
            {
                std::lock_guard<std::mutex> lk(mu_);
                conn_ = std::make_unique<TcpConnection>(std::move(c));
                linkBroken_ = false;
                stopReader_ = false;
                pending_.clear();
                nextId_ = 1;
                lastError_.clear();
                reported_ = DeviceState::Disconnected;
                // Connected for the duration of the handshake so a fault can be recorded.
                state_ = DeviceState::Connected;
            }
            reader_ = std::thread([this] { readerLoop(); });
            const auto res = transact(Command{Verb::Hello, {}, cfg_.clientName});
            std::string why;
            if (!res) {
                why = lastError();
            } else if (res->outcome != Outcome::Completed ||
                       res->reason.rfind(robotproto::kProtocol, 0) != 0) {
                why = "robot at " + cfg_.host + ":" + std::to_string(cfg_.port) +
                      " does not speak " + robotproto::kProtocol + " (HELLO answered '" +
                      robotproto::outcomeName(res->outcome) + " " + res->reason + "')";
            }
            if (!why.empty()) {
                closeLink();
                std::lock_guard<std::mutex> lk(mu_);
                state_ = DeviceState::Disconnected;
                lastError_ = why;
                return DeviceAnswer::refused(why);
            }
            std::lock_guard<std::mutex> lk(mu_);
            hello_ = res->reason;
            return DeviceAnswer::accepted();
        }
        case DeviceRequest::Enable:
        case DeviceRequest::Disable: {
            const auto res =
                transact(Command{r == DeviceRequest::Enable ? Verb::Enable : Verb::Disable, {}, {}});
            std::lock_guard<std::mutex> lk(mu_);
            if (!res) return DeviceAnswer::refused(lastError_);
            if (res->outcome != Outcome::Completed) {
                return DeviceAnswer::refused("robot refused " + std::string(toString(r)) + ": " +
                                             robotproto::outcomeName(res->outcome) +
                                             (res->reason.empty() ? "" : " (" + res->reason + ")"));
            }
            if (state_ == DeviceState::Fault) return DeviceAnswer::refused(lastError_);
            state_ = *next;
            return DeviceAnswer::accepted();
        }
        case DeviceRequest::Disconnect: {
            if (current == DeviceState::Enabled) transact(Command{Verb::Disable, {}, {}});
            closeLink();
            std::lock_guard<std::mutex> lk(mu_);
            state_ = DeviceState::Disconnected;
            return DeviceAnswer::accepted();
        }
        case DeviceRequest::Fault: {
            sendCommand(Command{Verb::Stop, {}, {}}, true);
            closeLink();
            std::lock_guard<std::mutex> lk(mu_);
            state_ = DeviceState::Fault;
            if (lastError_.empty()) lastError_ = "robot: fault requested";
            return DeviceAnswer::accepted();
        }
        case DeviceRequest::Reset: {
            closeLink();
            std::lock_guard<std::mutex> lk(mu_);
            state_ = DeviceState::Disconnected;
            return DeviceAnswer::accepted();
        }
    }
    return DeviceAnswer::refused("robot: unknown request");
}

MotionResult IgtlRobotClient::motion(const Command& c) {
    std::uint64_t epoch = 0;
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (state_ == DeviceState::Fault) {
            return MotionResult{MotionOutcome::RefusedFault, "robot is in fault: " + lastError_,
                                0.0};
        }
        if (state_ != DeviceState::Enabled) {
            return MotionResult{MotionOutcome::RefusedNotEnabled,
                                std::string("robot is ") + toString(state_) + ", not enabled", 0.0};
        }
        epoch = stopEpoch_;
    }
    const auto res = transact(c);
    std::lock_guard<std::mutex> lk(mu_);
    if (!res) return MotionResult{MotionOutcome::RefusedFault, lastError_, 0.0};
    MotionResult out;
    out.outcome = robotproto::motionOutcomeFor(res->outcome);
    out.reason = res->reason;
    out.completedAtS = res->deviceTimeS.value_or(0.0);
    if (stopEpoch_ != epoch && out.outcome == MotionOutcome::Completed) {
        out.outcome = MotionOutcome::Stopped;
        out.reason = "stopped on request (the robot reports the motion had completed)";
    }
    if (out.outcome == MotionOutcome::RefusedFault && state_ != DeviceState::Fault) {
        faultLocked("robot refused " + describe(c) + ": " + robotproto::outcomeName(res->outcome) +
                    (res->reason.empty() ? "" : " (" + res->reason + ")"));
        out.reason = lastError_;
    }
    if (out.outcome == MotionOutcome::Stopped && state_ == DeviceState::Enabled) {
        state_ = DeviceState::Connected;
    }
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

std::optional<Reply> IgtlRobotClient::call(const Command& c) {
    {
        std::lock_guard<std::mutex> lk(mu_);
        if (state_ == DeviceState::Fault) return std::nullopt;  // lastError_ says why
        if (state_ == DeviceState::Disconnected) {
            lastError_ = "robot is disconnected";
            return std::nullopt;
        }
    }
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
        if (state_ == DeviceState::Enabled) state_ = DeviceState::Connected;
        cv_.notify_all();
    }
    sendCommand(Command{Verb::Stop, {}, {}}, true);
}

}  // namespace vrcm
