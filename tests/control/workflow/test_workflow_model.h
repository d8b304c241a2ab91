#pragma once
// A small analytic robot for control/ tests (the contract's kinematics, written out here so the
// controller's tests do not depend on devices/):
//   T_tracker_sensor = T_base * Trans(S q) * T_arm * Rx(alpha) Ry(beta) * T_rcm_sensor,
// commanded increments executed exactly (or with a seeded relative execution error), the
// needle inserted along its own axis, optional Gaussian pose noise per sample (averaged by the
// driver like devices/RunSession does), and joint limits that refuse a motion.
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "control/geometry/Geometry.h"
#include "control/workflow/RunTypes.h"
#include "control/workflow/Workflow.h"

namespace vrcm::test {

struct ModelRobot {
    Pose base = Pose::Identity();
    Matrix3d S = Matrix3d::Identity();  // columns s_i a_i
    Pose arm = Pose::Identity();
    Pose rcmToSensorInv = Pose::Identity();  // T_rcm_sensor
    Vector3d tipRcm{0, 0, -40};
    Vector3d baseRcm{0, 0, 60};
    Eigen::Vector2d rotScale{1, 1};
    double execError = 0.0;
    double alphaMin = -90, alphaMax = 90, betaMin = -90, betaMax = 90;
    // State (true values).
    Vector3d q = Vector3d::Zero();
    double alpha = 0, beta = 0, depth = 0;
    // Tracker noise (3-D RMS values, as the contract's presets), per sample.
    double positionRmsMm = 0.0, orientationRmsDeg = 0.0;
    std::mt19937_64 rng{1};

    Pose rcmToTracker() const {
        Pose t = Pose::Identity();
        t.translation() = S * q;
        Pose r = Pose::Identity();
        r.linear() = rotX(degToRad(alpha)) * rotY(degToRad(beta));
        return base * t * arm * r;
    }
    Pose sensorToTracker() const { return rcmToTracker() * rcmToSensorInv; }
    Vector3d axisRcm() const { return (tipRcm - baseRcm).normalized(); }
    Vector3d tip() const { return rcmToTracker() * (tipRcm + depth * axisRcm()); }
    Vector3d axis() const { return rcmToTracker().linear() * axisRcm(); }
    Vector3d tipAt(double a, double b) const {
        const double sa = alpha, sb = beta;
        ModelRobot* self = const_cast<ModelRobot*>(this);
        self->alpha = a;
        self->beta = b;
        const Vector3d t = tip();
        self->alpha = sa;
        self->beta = sb;
        return t;
    }
    Vector3d axisAt(double a, double b) const {
        Pose r = Pose::Identity();
        r.linear() = rotX(degToRad(a)) * rotY(degToRad(b));
        return (base.linear() * arm.linear() * r.linear()) * axisRcm();
    }
    ControllerKnowledge idealKnowledge() const {
        ControllerKnowledge k;
        const Pose sensorToRcm = rcmToSensorInv;
        k.tipInSensorMm = sensorToRcm.inverse() * tipRcm;
        k.baseInSensorMm = sensorToRcm.inverse() * baseRcm;
        k.stageMatrix = base.linear() * S;
        return k;
    }
    double err() {
        if (execError <= 0.0) return 1.0;
        std::normal_distribution<double> n(0.0, execError);
        return 1.0 + n(rng);
    }
    Pose noisySample() {
        Pose p = sensorToTracker();
        if (positionRmsMm > 0.0 || orientationRmsDeg > 0.0) {
            std::normal_distribution<double> nt(0.0, positionRmsMm / std::sqrt(3.0));
            std::normal_distribution<double> nr(0.0, degToRad(orientationRmsDeg) / std::sqrt(3.0));
            const Vector3d dphi(nr(rng), nr(rng), nr(rng));
            const Vector3d dt(nt(rng), nt(rng), nt(rng));
            if (dphi.norm() > 0)
                p.linear() = Eigen::AngleAxisd(dphi.norm(), dphi.normalized()).toRotationMatrix() * p.linear();
            p.translation() += dt;
        }
        return p;
    }
};

// Averages N samples the way RunSession does (mean translation, mean rotation in the tangent
// space of the first sample) and reports the standard errors of the mean.
inline TrackerReading averagedReading(ModelRobot& w, int n) {
    TrackerReading r;
    r.ok = true;
    if (w.positionRmsMm <= 0.0 && w.orientationRmsDeg <= 0.0) {
        r.sensorToTracker = w.sensorToTracker();
        r.samplesUsed = 1;
        return r;
    }
    std::vector<Pose> s;
    for (int i = 0; i < n; ++i) s.push_back(w.noisySample());
    const Matrix3d R0 = s[0].linear();
    Vector3d mt = Vector3d::Zero(), mv = Vector3d::Zero();
    std::vector<Vector3d> vs;
    for (const Pose& p : s) {
        mt += p.translation();
        const Eigen::AngleAxisd aa(R0.transpose() * p.linear());
        vs.push_back(aa.angle() * aa.axis());
        mv += vs.back();
    }
    mt /= n;
    mv /= n;
    double vt = 0, vr = 0;
    for (int i = 0; i < n; ++i) {
        vt += (s[i].translation() - mt).squaredNorm();
        vr += (vs[i] - mv).squaredNorm();
    }
    const double dof = std::max(1, n - 1);
    r.sensorToTracker.linear() =
        mv.norm() > 0 ? R0 * Eigen::AngleAxisd(mv.norm(), mv.normalized()).toRotationMatrix() : R0;
    r.sensorToTracker.translation() = mt;
    r.samplesUsed = n;
    r.positionStdErrMm = std::sqrt(vt / dof / n);
    r.rotationStdErrDeg = radToDeg(std::sqrt(vr / dof / n));
    return r;
}

// Answers one request exactly: a reading of one sample, motions as commanded (through the
// rotation stage's scale, without execution error or joint limits).
inline WorkflowOutcome answerExactly(ModelRobot& w, const WorkflowRequest& q) {
    switch (q.kind) {
        case RequestKind::ReadTracker: return WorkflowOutcome::of(averagedReading(w, 1));
        case RequestKind::MoveStage: w.q += q.dqMm; break;
        case RequestKind::Rotate:
            w.alpha += q.dAlphaDeg * w.rotScale(0);
            w.beta += q.dBetaDeg * w.rotScale(1);
            break;
        case RequestKind::Insert: w.depth += q.dDepthMm; break;
        case RequestKind::Finished: return WorkflowOutcome{};
    }
    return WorkflowOutcome::of(MotionOutcome::Completed);
}

struct DriveLog {
    int rotations = 0, translations = 0, insertions = 0, readings = 0, refusals = 0;
    WorkflowRequest finished;
    double maxExcursionNearEntryMm = 0.0;  // truth, during the Virtual RCM phases
    double angleAtEndDeg = 0.0;
    double entryErrorAtAlignmentEndMm = -1.0;
    double targetDisplacementMm = 0.0;
};

// Runs a workflow to the end against the model. onMotion is called after every executed
// motion with the workflow's phase.
inline DriveLog drive(Workflow& wf, ModelRobot& w, const Plan& plan,
                      const std::function<void(const std::string&, const ModelRobot&)>& onMotion = {},
                      int maxRequests = 100000) {
    DriveLog log;
    WorkflowRequest q = wf.step(WorkflowOutcome::start());
    for (int i = 0; i < maxRequests && q.kind != RequestKind::Finished; ++i) {
        const std::string phase = wf.progress().phase;
        if (wf.progress().alignmentEnded && log.entryErrorAtAlignmentEndMm < 0)
            log.entryErrorAtAlignmentEndMm = (w.tip() - plan.entryMm).norm();
        WorkflowOutcome o;
        switch (q.kind) {
            case RequestKind::ReadTracker:
                ++log.readings;
                o = WorkflowOutcome::of(averagedReading(w, q.samples));
                break;
            case RequestKind::MoveStage:
                ++log.translations;
                for (int a = 0; a < 3; ++a) w.q(a) += q.dqMm(a) * w.err();
                o = WorkflowOutcome::of(MotionOutcome::Completed);
                break;
            case RequestKind::Rotate: {
                ++log.rotations;
                const double na = w.alpha + q.dAlphaDeg * w.rotScale(0) * w.err();
                const double nb = w.beta + q.dBetaDeg * w.rotScale(1) * w.err();
                if (na < w.alphaMin || na > w.alphaMax || nb < w.betaMin || nb > w.betaMax) {
                    ++log.refusals;
                    o = WorkflowOutcome::of(MotionOutcome::RefusedLimit, "joint limit");
                } else {
                    w.alpha = na;
                    w.beta = nb;
                    o = WorkflowOutcome::of(MotionOutcome::Completed);
                }
                break;
            }
            case RequestKind::Insert:
                ++log.insertions;
                w.depth += q.dDepthMm;
                o = WorkflowOutcome::of(MotionOutcome::Completed);
                break;
            case RequestKind::Finished: break;
        }
        if (q.kind != RequestKind::ReadTracker) {
            if ((phase == "fine" || phase == "final") && q.kind != RequestKind::Insert)
                log.maxExcursionNearEntryMm =
                    std::max(log.maxExcursionNearEntryMm, (w.tip() - plan.entryMm).norm());
            if (onMotion) onMotion(phase, w);
        }
        q = wf.step(o);
    }
    if (log.entryErrorAtAlignmentEndMm < 0) log.entryErrorAtAlignmentEndMm = (w.tip() - plan.entryMm).norm();
    log.finished = q;
    log.angleAtEndDeg = angleBetweenDeg(w.axis(), plan.direction());
    log.targetDisplacementMm = (w.tip() - plan.targetMm).norm();
    return log;
}

// A random robot in the spirit of the article's: non-orthogonal, scaled stage axes, a
// passive arm of unknown pose, the needle held off the fulcrum, a sensor on the holder; the
// plan's path direction is the needle's at a random reachable (alpha*, beta*) with the
// entry a few centimetres from the start tip. Returns the initial misalignment in degrees.
inline double randomGeometry(std::mt19937_64& rng, ModelRobot& w, Plan& plan,
                             double minAngleDeg = 5.0, double maxAngleDeg = 60.0) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto randRot = [&](double maxDeg) {
        const Vector3d ax(u(rng), u(rng), u(rng));
        return rotationFromAxisAngleDeg(ax.norm() > 1e-9 ? ax : Vector3d::UnitZ(), maxDeg * u(rng));
    };
    w = ModelRobot{};
    w.base = makePose(randRot(180), Vector3d(u(rng), u(rng), u(rng)) * 200.0);
    for (int i = 0; i < 3; ++i) {
        const Vector3d a = (randRot(12) * Vector3d::Unit(i)).normalized();
        w.S.col(i) = a * (1.0 + 0.1 * u(rng));
    }
    w.arm = makePose(randRot(25), Vector3d(u(rng), u(rng), u(rng)) * 50.0);
    w.rcmToSensorInv = makePose(randRot(60), Vector3d(u(rng), u(rng), u(rng)) * 60.0);
    w.tipRcm = Vector3d(8.0 * u(rng), 8.0 * u(rng), -45.0 + 15.0 * u(rng));
    w.baseRcm = w.tipRcm + 100.0 * (Vector3d(0.1 * u(rng), 0.1 * u(rng), 1.0)).normalized();
    w.rotScale = Eigen::Vector2d(1.0 + 0.05 * u(rng), 1.0 + 0.05 * u(rng));
    double angle = 0.0, a = 0.0, b = 0.0;
    do {
        a = 45.0 * u(rng);
        b = 45.0 * u(rng);
        angle = angleBetweenDeg(w.axisAt(0, 0), w.axisAt(a, b));
    } while (angle < minAngleDeg || angle > maxAngleDeg);
    const Vector3d wdir = w.axisAt(a, b);
    const Vector3d start = w.tipAt(0, 0);
    const Vector3d off = Vector3d(u(rng), u(rng), u(rng)).normalized() * (30.0 + 30.0 * std::abs(u(rng)));
    plan.entryMm = start + off;
    plan.targetMm = plan.entryMm + wdir * (60.0 + 40.0 * std::abs(u(rng)));
    return angle;
}

}  // namespace vrcm::test
