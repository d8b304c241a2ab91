#include "devices/sim/FaultInjection.h"

#include <limits>

namespace vrcm {

const char* toString(FaultSpec::Kind k) {
    using K = FaultSpec::Kind;
    switch (k) {
        case K::DropoutBurst: return "dropout-burst";
        case K::FrozenStream: return "frozen-stream";
        case K::PoseJump: return "pose-jump";
        case K::NanPose: return "nan-pose";
        case K::ClockOffset: return "clock-offset";
        case K::Outliers: return "outliers";
        case K::StuckJoint: return "stuck-joint";
        case K::LostSteps: return "lost-steps";
        case K::PartialMotion: return "partial-motion";
        case K::Estop: return "estop";
    }
    return "?";
}

std::vector<FaultSpec> catalogueFaults() {
    using K = FaultSpec::Kind;
    std::vector<FaultSpec> v;
    auto add = [&](K k, int count, double mm, double s, double fraction) {
        FaultSpec f;
        f.kind = k;
        f.atMotion = 2;
        f.count = count;
        f.sizeMm = mm;
        f.sizeS = s;
        f.fraction = fraction;
        v.push_back(f);
    };
    add(K::DropoutBurst, 20, 0, 0, 0);     // 0.2 s at 100 Hz: shorter than sensing.timeoutS
    add(K::FrozenStream, 0, 0, 0, 0);
    add(K::PoseJump, 2, 30, 0, 0);         // a 30 mm jump two samples into a reading
    add(K::NanPose, 3, 0, 0, 0);         // three NaN samples, three samples into a reading
    add(K::ClockOffset, 0, 0, 1.0, 0);     // timestamps 1 s in the past
    add(K::Outliers, 25, 50, 0, 0);        // every 25th sample 50 mm off
    add(K::StuckJoint, 0, 0, 0, 0);
    add(K::LostSteps, 0, 0, 0, 0.3);       // 30 % of every increment lost
    add(K::PartialMotion, 0, 0, 0, 0);
    add(K::Estop, 0, 0, 0, 0);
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
    std::optional<TrackerSample> s = t_.nextSample(timeoutS);
    if (!s) return s;
    using K = FaultSpec::Kind;
    const K k = f_.spec().kind;
    const bool trackerFault = k == K::DropoutBurst || k == K::FrozenStream || k == K::PoseJump ||
                              k == K::NanPose || k == K::ClockOffset || k == K::Outliers;
    if (!trackerFault || !f_.active()) {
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

// ---- robot --------------------------------------------------------------------------------

bool FaultyRobot::beginIfDue() {
    using K = FaultSpec::Kind;
    const K k = f_.spec().kind;
    const bool robotFault = k == K::StuckJoint || k == K::LostSteps || k == K::PartialMotion || k == K::Estop;
    f_.motionSent();
    if (!robotFault || !f_.active()) return false;
    f_.begin();
    return true;
}

MotionResult FaultyRobot::finish(MotionResult m, bool partial) {
    if (partial && m.ok()) {
        m.outcome = MotionOutcome::RefusedFault;
        m.reason = "injected fault: the motion stopped part-way";
    }
    if (m.ok()) f_.motionCompleted();
    return m;
}

MotionResult FaultyRobot::moveStage(const Vector3d& dq) {
    using K = FaultSpec::Kind;
    if (!beginIfDue()) return finish(r_.moveStage(dq), false);
    Vector3d e = dq;
    bool partial = false;
    switch (f_.spec().kind) {
        case K::StuckJoint: e(0) = 0.0; break;
        case K::LostSteps: e *= 1.0 - f_.spec().fraction; break;
        case K::PartialMotion:
            if (!partialDone_) {
                partialDone_ = partial = true;
                e *= 0.5;
            }
            break;
        default: break;
    }
    return finish(r_.moveStage(e), partial);
}

MotionResult FaultyRobot::rotate(double a, double b) {
    using K = FaultSpec::Kind;
    if (!beginIfDue()) return finish(r_.rotate(a, b), false);
    double s = 1.0;
    bool partial = false;
    switch (f_.spec().kind) {
        case K::LostSteps: s = 1.0 - f_.spec().fraction; break;
        case K::PartialMotion:
            if (!partialDone_) {
                partialDone_ = partial = true;
                s = 0.5;
            }
            break;
        default: break;  // a stuck stage axis leaves the rotation stage alone
    }
    return finish(r_.rotate(s * a, s * b), partial);
}

MotionResult FaultyRobot::insert(double d) {
    using K = FaultSpec::Kind;
    if (!beginIfDue()) return finish(r_.insert(d), false);
    double s = 1.0;
    bool partial = false;
    switch (f_.spec().kind) {
        case K::LostSteps: s = 1.0 - f_.spec().fraction; break;
        case K::PartialMotion:
            if (!partialDone_) {
                partialDone_ = partial = true;
                s = 0.5;
            }
            break;
        default: break;
    }
    return finish(r_.insert(s * d), partial);
}

}  // namespace vrcm
