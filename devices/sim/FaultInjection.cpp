#include "devices/sim/FaultInjection.h"

#include <chrono>
#include <limits>
#include <thread>

namespace vrcm {

namespace {
struct KindName {
    FaultSpec::Kind kind;
    const char* name;
};
// In catalogue order.
constexpr KindName kKinds[] = {
    {FaultSpec::Kind::DropoutBurst, "dropout-burst"},
    {FaultSpec::Kind::LatencySpike, "latency-spike"},
    {FaultSpec::Kind::FrozenStream, "frozen-stream"},
    {FaultSpec::Kind::PoseJump, "pose-jump"},
    {FaultSpec::Kind::NanPose, "nan-pose"},
    {FaultSpec::Kind::ClockOffset, "clock-offset"},
    {FaultSpec::Kind::Outliers, "outliers"},
    {FaultSpec::Kind::StuckJoint, "stuck-joint"},
    {FaultSpec::Kind::LostSteps, "lost-steps"},
    {FaultSpec::Kind::PartialMotion, "partial-motion"},
    {FaultSpec::Kind::SlowReply, "slow-reply"},
    {FaultSpec::Kind::MissingReply, "missing-reply"},
    {FaultSpec::Kind::Disconnect, "disconnect"},
    {FaultSpec::Kind::Estop, "estop"},
};
}  // namespace

const char* toString(FaultSpec::Kind k) {
    for (const KindName& n : kKinds)
        if (n.kind == k) return n.name;
    return "?";
}

std::optional<FaultSpec::Kind> faultKindFromString(const std::string& name) {
    for (const KindName& n : kKinds)
        if (name == n.name) return n.kind;
    return std::nullopt;
}

std::vector<FaultSpec::Kind> allFaultKinds() {
    std::vector<FaultSpec::Kind> v;
    for (const KindName& n : kKinds) v.push_back(n.kind);
    return v;
}

bool isTrackerFault(FaultSpec::Kind k) {
    using K = FaultSpec::Kind;
    return k == K::DropoutBurst || k == K::LatencySpike || k == K::FrozenStream ||
           k == K::PoseJump || k == K::NanPose || k == K::ClockOffset || k == K::Outliers;
}

FaultSpec defaultFault(FaultSpec::Kind k) {
    using K = FaultSpec::Kind;
    FaultSpec f;
    f.kind = k;
    f.atMotion = 2;
    switch (k) {
        case K::DropoutBurst:
            f.count = 20;
            break;             // 0.2 s at 100 Hz: shorter than sensing.timeoutS
        case K::LatencySpike:  // 40 samples 0.3 s late
            f.count = 40;
            f.sizeS = 0.3;
            break;
        case K::PoseJump:  // a 30 mm jump two samples into a reading
            f.count = 2;
            f.sizeMm = 30;
            break;
        case K::NanPose:
            f.count = 3;
            break;  // three NaN samples, three samples into a reading
        case K::ClockOffset:
            f.sizeS = 1.0;
            break;         // timestamps 1 s in the past
        case K::Outliers:  // every 25th sample 50 mm off
            f.count = 25;
            f.sizeMm = 50;
            break;
        case K::LostSteps:
            f.fraction = 0.3;
            break;  // 30 % of every increment lost
        case K::SlowReply:
            f.sizeS = 0.01;
            break;  // every reply 10 ms late
        default:
            break;
    }
    return f;
}

std::vector<FaultSpec> catalogueFaults() {
    std::vector<FaultSpec> v;
    for (FaultSpec::Kind k : allFaultKinds()) v.push_back(defaultFault(k));
    return v;
}

void FaultInjector::begin() {
    if (begun_) return;
    begun_ = true;
    sentAtOnset_ = sent_;
    if (spec_.kind == FaultSpec::Kind::Estop && onEstop) onEstop();
}

// ---- tracker ------------------------------------------------------------------------------

std::optional<TrackerSample> FaultyTracker::nextSample(double timeoutS) {
    std::optional<TrackerSample> s = target().nextSample(timeoutS);
    if (!s) return s;
    using K = FaultSpec::Kind;
    const K k = f_.spec().kind;
    if (k == K::LatencySpike) {
        history_.push_back(*s);
        while (history_.size() > 1 &&
               history_.front().acquiredAtS < s->acquiredAtS - f_.spec().sizeS - 1.0)
            history_.pop_front();
    }
    if (!isTrackerFault(k) || !f_.active()) {
        if (s->status == ToolStatus::Ok) lastOk_ = s->sensorToTracker;
        return s;
    }
    f_.begin();
    const int i = since_++;
    switch (k) {
        case K::DropoutBurst:
            if (i < f_.spec().count) {
                s->status = ToolStatus::OutOfView;
                s->sensorToTracker = Pose::Identity();
            }
            break;
        case K::LatencySpike:
            if (i < f_.spec().count) *s = delayed(*s);
            break;
        case K::FrozenStream:
            s->status = ToolStatus::Ok;
            s->sensorToTracker = lastOk_;
            return s;
        case K::PoseJump:
            if (i >= f_.spec().count) s->sensorToTracker.translation().x() += f_.spec().sizeMm;
            break;
        case K::NanPose:
            // A short burst, `count` samples after the onset (the first samples after a motion
            // may be from before it and are skipped as stale before anything else is looked at).
            if (i >= f_.spec().count && i < f_.spec().count + 3) {
                s->status = ToolStatus::Ok;
                s->sensorToTracker.translation().x() = std::numeric_limits<double>::quiet_NaN();
                return s;
            }
            break;
        case K::ClockOffset: s->acquiredAtS -= f_.spec().sizeS; break;
        case K::Outliers:
            if (f_.spec().count > 0 && i % f_.spec().count == f_.spec().count - 1)
                s->sensorToTracker.translation().y() += f_.spec().sizeMm;
            break;
        default: break;
    }
    if (s->status == ToolStatus::Ok) lastOk_ = s->sensorToTracker;
    return s;
}

TrackerSample FaultyTracker::delayed(const TrackerSample& newest) {
    // The newest sample taken at least sizeS before `newest` (the oldest kept if none is).
    const TrackerSample* pick = &history_.front();
    for (const TrackerSample& h : history_) {
        if (h.acquiredAtS <= newest.acquiredAtS - f_.spec().sizeS) pick = &h;
    }
    return *pick;
}

// ---- robot --------------------------------------------------------------------------------

bool FaultyRobot::beginIfDue() {
    f_.motionSent();
    if (isTrackerFault(f_.spec().kind) || !f_.active()) return false;
    f_.begin();
    return true;
}

bool FaultyRobot::disconnected() const {
    return f_.spec().kind == FaultSpec::Kind::Disconnect && f_.begun();
}

DeviceState FaultyRobot::state() const {
    return disconnected() ? DeviceState::Disconnected : target().state();
}

Status FaultyRobot::request(DeviceRequest q) {
    if (disconnected())
        return Status::refused("robot is disconnected (injected fault: the connection dropped)");
    return target().request(q);
}

void FaultyRobot::stop() {
    if (!disconnected()) target().stop();  // nothing reaches a robot whose connection dropped
}

MotionResult FaultyRobot::refusedDisconnected() const {
    MotionResult m;
    m.outcome = MotionOutcome::RefusedFault;
    m.reason = "robot connection lost (injected fault: disconnect); the motion was not sent";
    return m;
}

MotionResult FaultyRobot::finish(MotionResult m, bool partial) {
    using K = FaultSpec::Kind;
    if (partial && m.ok()) {
        m.outcome = MotionOutcome::RefusedFault;
        m.reason = "injected fault: the motion stopped part-way";
    }
    if (f_.begun() && f_.spec().kind == K::SlowReply) {
        std::this_thread::sleep_for(std::chrono::duration<double>(f_.spec().sizeS));
    }
    if (f_.begun() && f_.spec().kind == K::MissingReply && !replyLost_) {
        // The robot moved, but the caller never hears so: as the network robot does on a
        // reply timeout, the motion is a fault and the robot is sent STOP.
        replyLost_ = true;
        target().stop();
        m.outcome = MotionOutcome::RefusedFault;
        m.reason = "robot did not report the end of the motion (injected fault: missing reply)";
        return m;
    }
    if (m.ok()) f_.motionCompleted();
    return m;
}

double FaultyRobot::incrementScale(bool& partial) {
    partial = false;
    switch (f_.spec().kind) {
        case FaultSpec::Kind::LostSteps:
            return 1.0 - f_.spec().fraction;
        case FaultSpec::Kind::PartialMotion:
            if (partialDone_) return 1.0;
            partialDone_ = partial = true;
            return 0.5;
        default:
            return 1.0;  // a stuck stage axis leaves the rotation and insertion alone
    }
}

MotionResult FaultyRobot::moveStage(const Vector3d& dq) {
    if (!beginIfDue()) return finish(target().moveStage(dq), false);
    if (disconnected()) return refusedDisconnected();
    bool partial = false;
    Vector3d e = incrementScale(partial) * dq;
    if (f_.spec().kind == FaultSpec::Kind::StuckJoint) e(0) = 0.0;
    return finish(target().moveStage(e), partial);
}

MotionResult FaultyRobot::rotate(double a, double b) {
    if (!beginIfDue()) return finish(target().rotate(a, b), false);
    if (disconnected()) return refusedDisconnected();
    bool partial = false;
    const double s = incrementScale(partial);
    return finish(target().rotate(s * a, s * b), partial);
}

MotionResult FaultyRobot::insert(double d) {
    if (!beginIfDue()) return finish(target().insert(d), false);
    if (disconnected()) return refusedDisconnected();
    bool partial = false;
    const double s = incrementScale(partial);
    return finish(target().insert(s * d), partial);
}

}  // namespace vrcm
