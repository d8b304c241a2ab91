#include "control/safety/SafetySupervisor.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "control/core/Text.h"

namespace vrcm {

// ---- names --------------------------------------------------------------------------------

const char* toString(SafetyState s) {
    switch (s) {
        case SafetyState::Idle: return "idle";
        case SafetyState::Watching: return "watching";
        case SafetyState::CheckingMotion: return "checking-motion";
        case SafetyState::Moving: return "moving";
        case SafetyState::Verifying: return "verifying";
        case SafetyState::JudgingFirst: return "judging-first";
        case SafetyState::JudgingStill: return "judging-still";
        case SafetyState::JudgingMotion: return "judging-motion";
        case SafetyState::Halted: return "halted";
    }
    return "?";
}

const char* toString(SafetyInput i) {
    switch (i) {
        case SafetyInput::Reading: return "reading";
        case SafetyInput::MotionRequest: return "motion-request";
        case SafetyInput::MotionDone: return "motion-done";
        case SafetyInput::MotionEnded: return "motion-ended";
        case SafetyInput::Allow: return "allow";
        case SafetyInput::Refuse: return "refuse";
        case SafetyInput::Agrees: return "agrees";
        case SafetyInput::Frozen: return "frozen";
        case SafetyInput::Jump: return "jump";
        case SafetyInput::Mismatch: return "mismatch";
        case SafetyInput::Invalid: return "invalid";
        case SafetyInput::NoGo: return "no-go";
    }
    return "?";
}

const char* toString(SafetyAction a) {
    switch (a) {
        case SafetyAction::JudgeFirst: return "judgeFirst";
        case SafetyAction::JudgeStill: return "judgeStill";
        case SafetyAction::JudgeMotion: return "judgeMotion";
        case SafetyAction::KeepReference: return "keepReference";
        case SafetyAction::CheckMotion: return "checkMotion";
        case SafetyAction::SendMotion: return "sendMotion";
        case SafetyAction::RefuseMotion: return "refuseMotion";
        case SafetyAction::ExpectObservation: return "expectObservation";
        case SafetyAction::ForgetMotion: return "forgetMotion";
        case SafetyAction::AcceptMotion: return "acceptMotion";
        case SafetyAction::HaltFrozen: return "haltFrozen";
        case SafetyAction::HaltJump: return "haltJump";
        case SafetyAction::HaltMismatch: return "haltMismatch";
        case SafetyAction::HaltInvalid: return "haltInvalid";
        case SafetyAction::HaltNoGo: return "haltNoGo";
        case SafetyAction::RefuseHalted: return "refuseHalted";
    }
    return "?";
}

const char* describe(SafetyState s) {
    switch (s) {
        case SafetyState::Idle: return "no reading yet: no motion is allowed";
        case SafetyState::Watching: return "a reference reading; no motion out";
        case SafetyState::CheckingMotion: return "decision: is the requested motion safe?";
        case SafetyState::Moving: return "the motion was sent to the robot";
        case SafetyState::Verifying: return "the motion completed; the next reading must show it";
        case SafetyState::JudgingFirst: return "decision: the first reading";
        case SafetyState::JudgingStill: return "decision: a reading with no motion since the reference";
        case SafetyState::JudgingMotion: return "decision: the reading after a motion";
        case SafetyState::Halted: return "final: every motion is refused";
    }
    return "?";
}

const char* describe(SafetyAction a) {
    switch (a) {
        case SafetyAction::JudgeFirst: return "check the samples (finite, no jump between two)";
        case SafetyAction::JudgeStill: return "check the samples; compare with the reference (no motion: no change)";
        case SafetyAction::JudgeMotion: return "check the samples; compare the change with the commanded motion";
        case SafetyAction::KeepReference: return "the reading becomes the reference";
        case SafetyAction::CheckMotion: return "limits, step per axis, no-go region, insertion only along the path";
        case SafetyAction::SendMotion: return "count the commanded totals; the session sends the motion";
        case SafetyAction::RefuseMotion: return "halt: limit (nothing is sent)";
        case SafetyAction::ExpectObservation: return "wait for the reading that shows the motion";
        case SafetyAction::ForgetMotion: return "refused or stopped by the robot: take back its totals";
        case SafetyAction::AcceptMotion: return "the motion is confirmed; the reading becomes the reference";
        case SafetyAction::HaltFrozen: return "halt: tracker-frozen";
        case SafetyAction::HaltJump: return "halt: tracker-jump";
        case SafetyAction::HaltMismatch: return "halt: motion-mismatch";
        case SafetyAction::HaltInvalid: return "halt: tracker-invalid";
        case SafetyAction::HaltNoGo: return "halt: limit (the tip entered the no-go region)";
        case SafetyAction::RefuseHalted: return "refuse: the run is halted";
    }
    return "?";
}

bool isDecision(SafetyState s) {
    return s == SafetyState::CheckingMotion || s == SafetyState::JudgingFirst || s == SafetyState::JudgingStill ||
           s == SafetyState::JudgingMotion;
}

// ---- the table ----------------------------------------------------------------------------

const std::vector<SafetyTransition>& safetyTransitions() {
    using S = SafetyState;
    using I = SafetyInput;
    using A = SafetyAction;
    static const std::vector<SafetyTransition> t = {
        {S::Idle, I::Reading, S::JudgingFirst, A::JudgeFirst},
        {S::JudgingFirst, I::Agrees, S::Watching, A::KeepReference},
        {S::JudgingFirst, I::Jump, S::Halted, A::HaltJump},
        {S::JudgingFirst, I::Invalid, S::Halted, A::HaltInvalid},
        {S::Watching, I::Reading, S::JudgingStill, A::JudgeStill},
        {S::Watching, I::MotionRequest, S::CheckingMotion, A::CheckMotion},
        {S::JudgingStill, I::Agrees, S::Watching, A::KeepReference},
        {S::JudgingStill, I::Jump, S::Halted, A::HaltJump},
        {S::JudgingStill, I::Invalid, S::Halted, A::HaltInvalid},
        {S::CheckingMotion, I::Allow, S::Moving, A::SendMotion},
        {S::CheckingMotion, I::Refuse, S::Halted, A::RefuseMotion},
        {S::Moving, I::MotionDone, S::Verifying, A::ExpectObservation},
        {S::Moving, I::MotionEnded, S::Watching, A::ForgetMotion},
        {S::Verifying, I::Reading, S::JudgingMotion, A::JudgeMotion},
        {S::JudgingMotion, I::Agrees, S::Watching, A::AcceptMotion},
        {S::JudgingMotion, I::Frozen, S::Halted, A::HaltFrozen},
        {S::JudgingMotion, I::Jump, S::Halted, A::HaltJump},
        {S::JudgingMotion, I::Mismatch, S::Halted, A::HaltMismatch},
        {S::JudgingMotion, I::Invalid, S::Halted, A::HaltInvalid},
        {S::JudgingMotion, I::NoGo, S::Halted, A::HaltNoGo},
        {S::Halted, I::Reading, S::Halted, A::RefuseHalted},
        {S::Halted, I::MotionRequest, S::Halted, A::RefuseHalted},
        {S::Halted, I::MotionDone, S::Halted, A::RefuseHalted},
        {S::Halted, I::MotionEnded, S::Halted, A::RefuseHalted},
    };
    return t;
}

namespace {

const SafetyTransition* find(SafetyState s, SafetyInput i) {
    for (const SafetyTransition& t : safetyTransitions())
        if (t.state == s && t.input == i) return &t;
    return nullptr;
}

const SafetyState kAllStates[] = {SafetyState::Idle,         SafetyState::Watching,     SafetyState::CheckingMotion,
                                  SafetyState::Moving,       SafetyState::Verifying,    SafetyState::JudgingFirst,
                                  SafetyState::JudgingStill, SafetyState::JudgingMotion, SafetyState::Halted};

double rotationAngleDeg(const Matrix3d& a, const Matrix3d& b) {
    return radToDeg(Eigen::AngleAxisd(a.transpose() * b).angle());
}

bool sameBits(const Pose& a, const Pose& b) { return a.matrix() == b.matrix(); }

}  // namespace

std::string safetyStateMachineDot() {
    std::ostringstream o;
    o << "digraph safety_supervisor {\n  rankdir=TB;\n"
         "  node [shape=box, style=rounded, fontname=\"Helvetica\", fontsize=10];\n"
         "  edge [fontname=\"Helvetica\", fontsize=8];\n";
    for (SafetyState s : kAllStates) {
        o << "  \"" << toString(s) << "\"";
        if (isDecision(s)) o << " [shape=diamond, style=\"\"]";
        if (s == SafetyState::Halted) o << " [shape=doublecircle, style=\"\"]";
        o << ";\n";
    }
    for (const SafetyTransition& t : safetyTransitions())
        o << "  \"" << toString(t.state) << "\" -> \"" << toString(t.next) << "\" [label=\"" << toString(t.input)
          << " / " << toString(t.action) << "\"];\n";
    o << "}\n";
    return o.str();
}

std::string safetyStateMachineMarkdown() {
    std::ostringstream o;
    o << "| state | input | next state | action |\n|---|---|---|---|\n";
    for (const SafetyTransition& t : safetyTransitions())
        o << "| `" << toString(t.state) << "` | `" << toString(t.input) << "` | `" << toString(t.next) << "` | `"
          << toString(t.action) << "`: " << describe(t.action) << " |\n";
    return o.str();
}

// ---- the supervisor -----------------------------------------------------------------------

SafetyModel safetyModelFor(const Plan& plan, const ControllerKnowledge& knowledge, const RunParameters& params) {
    SafetyModel m;
    m.plan = plan;
    m.knowledge = knowledge;
    m.boundMm = params.excursionBoundMm;
    m.acceptAngleDeg = params.acceptAngleDeg;
    m.maxRotationStepDeg = params.maxStepDeg;
    return m;
}

SafetySupervisor::SafetySupervisor(SafetyModel model) : model_(std::move(model)) {}

bool SafetySupervisor::observe(const SafetyReading& r) {
    in_ = r;
    poolScatter(r);
    run(SafetyInput::Reading);
    return !halted();
}

bool SafetySupervisor::allow(const WorkflowRequest& q) {
    request_ = q;
    run(SafetyInput::MotionRequest);
    return !halted();
}

void SafetySupervisor::motionEnded(MotionOutcome outcome) {
    run(outcome == MotionOutcome::Completed ? SafetyInput::MotionDone : SafetyInput::MotionEnded);
}

void SafetySupervisor::run(SafetyInput input) {
    verdicts_.clear();
    for (;;) {
        const SafetyTransition* t = find(state_, input);
        if (!t) {
            // Answered and never acted upon: the caller and the supervisor disagree about the
            // robot, so nothing more may move.
            halt(RunStatus::BadInput, std::string("safety supervisor refused input '") + toString(input) +
                                          "' in state '" + toString(state_) + "' (" + describe(state_) + ")");
            return;
        }
        state_ = t->next;
        perform(t->action);
        if (verdicts_.empty()) return;
        input = verdicts_.front();
        verdicts_.erase(verdicts_.begin());
    }
}

void SafetySupervisor::halt(RunStatus s, std::string why) {
    state_ = SafetyState::Halted;
    verdicts_.clear();
    status_ = s;
    message_ = "safety supervisor: " + std::move(why);
}

void SafetySupervisor::perform(SafetyAction a) {
    using A = SafetyAction;
    switch (a) {
        case A::JudgeFirst: verdicts_.push_back(judge(false)); return;
        case A::JudgeStill: verdicts_.push_back(judge(false)); return;
        case A::JudgeMotion: verdicts_.push_back(judge(true)); return;
        case A::KeepReference:
        case A::AcceptMotion:
            ref_ = in_.reading;
            if (!in_.samples.empty()) {
                refLastSample_ = in_.samples.back();
                refHasSample_ = true;
            }
            return;
        case A::CheckMotion: verdicts_.push_back(checkRequest()); return;
        case A::SendMotion:
            motion_ = request_;
            ++checkedMotions_;
            if (motion_.kind == RequestKind::MoveStage) stageTotalMm_ += motion_.dqMm;
            if (motion_.kind == RequestKind::Rotate) {
                alphaTotalDeg_ += motion_.dAlphaDeg;
                betaTotalDeg_ += motion_.dBetaDeg;
            }
            if (motion_.kind == RequestKind::Insert) depthTotalMm_ += motion_.dDepthMm;
            return;
        case A::RefuseMotion: return halt(RunStatus::Limit, why_);
        case A::ExpectObservation: return;
        case A::ForgetMotion:
            // Refused or stopped: counted as not executed (a stopped motion ends the run anyway).
            if (motion_.kind == RequestKind::MoveStage) stageTotalMm_ -= motion_.dqMm;
            if (motion_.kind == RequestKind::Rotate) {
                alphaTotalDeg_ -= motion_.dAlphaDeg;
                betaTotalDeg_ -= motion_.dBetaDeg;
            }
            if (motion_.kind == RequestKind::Insert) depthTotalMm_ -= motion_.dDepthMm;
            return;
        case A::HaltFrozen: return halt(RunStatus::TrackerFrozen, why_);
        case A::HaltJump: return halt(RunStatus::TrackerJump, why_);
        case A::HaltMismatch: return halt(RunStatus::MotionMismatch, why_);
        case A::HaltInvalid: return halt(RunStatus::TrackerInvalid, why_);
        case A::HaltNoGo: return halt(RunStatus::Limit, why_);
        case A::RefuseHalted: return;  // status and message stay those of the halt
    }
}

// ---- helpers ------------------------------------------------------------------------------

Vector3d SafetySupervisor::tipOf(const TrackerReading& r) const {
    return r.sensorToTracker * model_.knowledge.tipInSensorMm;
}

double SafetySupervisor::tipStdErrMm(const TrackerReading& r) const {
    const double lever = (r.sensorToTracker.linear() * model_.knowledge.tipInSensorMm).norm();
    const double rot = degToRad(rotationStdErrDeg(r)) * lever * std::sqrt(2.0 / 3.0);
    return std::hypot(positionStdErrMm(r), rot);
}

void SafetySupervisor::poolScatter(const SafetyReading& r) {
    const std::size_t n = r.samples.size();
    if (n < 2) return;
    Vector3d mean = Vector3d::Zero();
    std::vector<Vector3d> w(n);
    Vector3d wMean = Vector3d::Zero();
    const Matrix3d first = r.samples.front().linear();
    for (std::size_t i = 0; i < n; ++i) {
        mean += r.samples[i].translation();
        const Eigen::AngleAxisd a(first.transpose() * r.samples[i].linear());
        w[i] = radToDeg(a.angle()) * a.axis();
        wMean += w[i];
    }
    mean /= double(n);
    wMean /= double(n);
    for (std::size_t i = 0; i < n; ++i) {
        pooledPosition2_ += (r.samples[i].translation() - mean).squaredNorm();
        pooledRotation2_ += (w[i] - wMean).squaredNorm();
    }
    pooledDof_ += static_cast<int>(n) - 1;
}

namespace {

// n samples of AR(1) jitter with lag-1 correlation rho average like this many independent ones.
double effectiveSamples(int n, double rho) {
    if (n <= 1 || rho <= 0.0) return std::max(1, n);
    double s = 0.0, rk = 1.0;
    for (int k = 1; k < n; ++k) {
        rk *= rho;
        s += (n - k) * rk;
    }
    return std::max(1.0, double(n) * double(n) / (double(n) + 2.0 * s));
}

}  // namespace

double SafetySupervisor::positionStdErrMm(const TrackerReading& r) const {
    const int n = std::max(1, r.samplesUsed);
    const double neff = effectiveSamples(n, model_.trackerSampleCorrelation);
    double se = r.positionStdErrMm;
    if (model_.trackerPositionRmsMm > 0.0) se = std::max(se, model_.trackerPositionRmsMm / std::sqrt(neff));
    if (pooledDof_ > 0) se = std::max(se, std::sqrt(pooledPosition2_ / pooledDof_) / std::sqrt(neff));
    return se;
}

double SafetySupervisor::rotationStdErrDeg(const TrackerReading& r) const {
    const int n = std::max(1, r.samplesUsed);
    const double neff = effectiveSamples(n, model_.trackerSampleCorrelation);
    double se = r.rotationStdErrDeg;
    if (model_.trackerOrientationRmsDeg > 0.0) se = std::max(se, model_.trackerOrientationRmsDeg / std::sqrt(neff));
    if (pooledDof_ > 0) se = std::max(se, std::sqrt(pooledRotation2_ / pooledDof_) / std::sqrt(neff));
    return se;
}

double SafetySupervisor::depthBeyondSkinMm(const Vector3d& tip) const {
    return (tip - model_.plan.entryMm).dot(model_.plan.direction());
}

// ---- the checks ---------------------------------------------------------------------------

SafetyInput SafetySupervisor::judgeSamples() const {
    if (in_.nonFinite > 0) return SafetyInput::Invalid;
    if (model_.trackerPositionRmsMm < 0.0 || model_.trackerOrientationRmsDeg < 0.0) return SafetyInput::Agrees;
    // Two samples of one reading (the robot standing still) differ by the noise alone: per
    // axis sigma * sqrt(2), sigma = rms / sqrt(3). A rounding floor keeps a noise-free tracker
    // from failing on the last bit.
    const double dp = kSafetySampleSigma * std::sqrt(2.0 / 3.0) * model_.trackerPositionRmsMm + 1e-6;
    const double dr = kSafetySampleSigma * std::sqrt(2.0 / 3.0) * model_.trackerOrientationRmsDeg + 1e-6;
    for (std::size_t i = 1; i < in_.samples.size(); ++i) {
        const Pose& a = in_.samples[i - 1];
        const Pose& b = in_.samples[i];
        if ((b.translation() - a.translation()).norm() > dp || rotationAngleDeg(a.linear(), b.linear()) > dr)
            return SafetyInput::Jump;
    }
    return SafetyInput::Agrees;
}

SafetyInput SafetySupervisor::judge(bool afterMotion) {
    why_.clear();
    const SafetyInput s = judgeSamples();
    if (s == SafetyInput::Invalid) {
        why_ = format("%d tracker samples reported OK had a non-finite pose", in_.nonFinite);
        return s;
    }
    if (s == SafetyInput::Jump) {
        why_ = format("two consecutive tracker samples, with the robot standing still, differ by more than %.0f "
                      "times the tracker's noise (%s mm, %s deg RMS)",
                      kSafetySampleSigma, significant(model_.trackerPositionRmsMm, 3).c_str(),
                      significant(model_.trackerOrientationRmsDeg, 3).c_str());
        return s;
    }
    if (state_ == SafetyState::JudgingFirst) return SafetyInput::Agrees;
    const TrackerReading& r = in_.reading;
    const Vector3d dp = r.sensorToTracker.translation() - ref_.sensorToTracker.translation();
    const double sigmaP = std::hypot(positionStdErrMm(r), positionStdErrMm(ref_)) + 1e-6;
    const double dRot = rotationAngleDeg(ref_.sensorToTracker.linear(), r.sensorToTracker.linear());
    const double sigmaR = std::hypot(rotationStdErrDeg(r), rotationStdErrDeg(ref_)) + 1e-6;
    if (!afterMotion) {
        if (dp.norm() > kSafetySigma * sigmaP || dRot > kSafetySigma * sigmaR) {
            why_ = format("the sensor moved %.3f mm, %.3f deg between two readings with no motion between them "
                          "(%.0f standard errors allow %.3f mm, %.3f deg)",
                          dp.norm(), dRot, kSafetySigma, kSafetySigma * sigmaP, kSafetySigma * sigmaR);
            return SafetyInput::Jump;
        }
        return SafetyInput::Agrees;
    }
    return judgeMotionKind();
}

SafetyInput SafetySupervisor::judgeMotionKind() {
    const TrackerReading& r = in_.reading;
    const Vector3d dp = r.sensorToTracker.translation() - ref_.sensorToTracker.translation();
    const double sigmaP = std::hypot(positionStdErrMm(r), positionStdErrMm(ref_)) + 1e-6;
    const double dRot = rotationAngleDeg(ref_.sensorToTracker.linear(), r.sensorToTracker.linear());
    const double sigmaR = std::hypot(rotationStdErrDeg(r), rotationStdErrDeg(ref_)) + 1e-6;
    // Frozen: every sample after the motion is, to the bit, the last one before it.
    bool frozen = refHasSample_ && !in_.samples.empty();
    for (const Pose& p : in_.samples) frozen = frozen && sameBits(p, refLastSample_);
    const Matrix3d& M = model_.knowledge.stageMatrix;
    switch (motion_.kind) {
        case RequestKind::MoveStage: {
            const Vector3d predicted = M * motion_.dqMm;
            if (frozen && predicted.norm() > 0.0) {
                why_ = format("the tracker reports the same pose, to the bit, in all %d samples after a %.3f mm "
                                   "stage move as before it",
                                   static_cast<int>(in_.samples.size()), predicted.norm());
                return SafetyInput::Frozen;
            }
            // The model's spread of the observed displacement around M dq.
            double sigma2 = sigmaP * sigmaP;
            const bool known = model_.stageExecutionError >= 0.0 && model_.stageResidualMm >= 0.0 &&
                               model_.trackerStaticErrorMm >= 0.0;
            if (known) {
                double moved2 = 0.0;  // |M diag(dq)|_F^2: what a relative error per axis scales
                for (int i = 0; i < 3; ++i) moved2 += M.col(i).squaredNorm() * motion_.dqMm(i) * motion_.dqMm(i);
                const double relCal = model_.stageResidualMm / std::max(model_.stageSpanMm, 1e-9);
                sigma2 += (model_.stageExecutionError * model_.stageExecutionError + relCal * relCal) * moved2 +
                          2.0 * model_.stageResidualMm * model_.stageResidualMm +
                          4.0 * model_.trackerStaticErrorMm * model_.trackerStaticErrorMm;
                const double miss = (dp - predicted).norm();
                const double allowed = kSafetySigma * std::sqrt(sigma2);
                if (miss > allowed) {
                    why_ = format("a stage move predicted to move the sensor by %.3f mm moved it by %.3f mm, "
                                       "%.3f mm off the prediction (the model allows %.3f mm)",
                                       predicted.norm(), dp.norm(), miss, allowed);
                    return SafetyInput::Mismatch;
                }
            } else if (predicted.norm() > 2.0 * kSafetySigma * sigmaP && dp.norm() < kSafetySigma * sigmaP) {
                why_ = format("a stage move predicted to move the sensor by %.3f mm moved it by %.3f mm "
                                   "(the readings resolve %.3f mm)",
                                   predicted.norm(), dp.norm(), kSafetySigma * sigmaP);
                return SafetyInput::Mismatch;
            }
            // A translation leaves the true orientation, but a distorted field reads another
            // orientation bias at the new place: up to twice its static error.
            const double turnAllowed =
                kSafetySigma * sigmaR + 2.0 * std::max(0.0, model_.trackerStaticErrorDeg) + 1e-6;
            if (model_.trackerStaticErrorDeg >= 0.0 && dRot > turnAllowed) {
                why_ = format(
                    "a stage move turned the sensor by %.3f deg (a translation leaves the "
                    "orientation; "
                    "the readings and the tracker's static error allow %.3f deg)",
                    dRot, turnAllowed);
                return SafetyInput::Mismatch;
            }
            return SafetyInput::Agrees;
        }
        case RequestKind::Rotate: {
            const double commanded = std::hypot(motion_.dAlphaDeg, motion_.dBetaDeg);
            if (frozen && commanded > 0.0) {
                why_ = format("the tracker reports the same pose, to the bit, in all %d samples after a %.3f deg "
                                   "rotation as before it",
                                   static_cast<int>(in_.samples.size()), commanded);
                return SafetyInput::Frozen;
            }
            // The rotation stage is not calibrated (its scale is unknown): only a rotation the
            // tracker does not see at all, where it would resolve half of it, is a mismatch.
            const double lower = model_.rotationExecutionError >= 0.0
                                     ? commanded * std::max(0.0, 1.0 - kSafetySigma * model_.rotationExecutionError)
                                     : 0.5 * commanded;
            if (lower > 2.0 * kSafetySigma * sigmaR && dRot < kSafetySigma * sigmaR) {
                why_ = format("a %.3f deg rotation turned the sensor by %.3f deg (the readings resolve %.3f deg)",
                                   commanded, dRot, kSafetySigma * sigmaR);
                return SafetyInput::Mismatch;
            }
            // The tip must not swing into the patient.
            const double before = depthBeyondSkinMm(tipOf(ref_));
            const double after = depthBeyondSkinMm(tipOf(r));
            const double se = std::hypot(tipStdErrMm(r), tipStdErrMm(ref_));
            if (after > model_.boundMm + 3.0 * tipStdErrMm(r) && after > before + kSafetySigma * se) {
                why_ = format("after a rotation the measured tip is %.2f mm beyond the skin surface (%.2f mm "
                                   "before it; the bound is %.2f mm)",
                                   after, before, model_.boundMm);
                return SafetyInput::NoGo;
            }
            return SafetyInput::Agrees;
        }
        case RequestKind::Insert:
            // The sensor rides on the tool holder, which the insertion stage does not move.
            if (dp.norm() > kSafetySigma * sigmaP + 2.0 * std::max(0.0, model_.trackerStaticErrorMm) ||
                dRot > kSafetySigma * sigmaR) {
                why_ = format("the tool holder moved %.3f mm, %.3f deg during an insertion", dp.norm(), dRot);
                return SafetyInput::Mismatch;
            }
            return SafetyInput::Agrees;
        case RequestKind::ReadTracker:
        case RequestKind::Finished: break;
    }
    return SafetyInput::Agrees;
}

SafetyInput SafetySupervisor::checkRequest() {
    why_.clear();
    const WorkflowRequest& q = request_;
    const double eps = 1e-9;
    auto refuse = [&](std::string why) {
        why_ = "refused a " + std::string(toString(q.kind)) + " command: " + std::move(why);
        return SafetyInput::Refuse;
    };
    switch (q.kind) {
        case RequestKind::MoveStage: {
            if (!q.dqMm.allFinite()) return refuse("a non-finite increment");
            if (depthTotalMm_ > eps) return refuse("the needle is inserted: only the insertion stage may move");
            for (int i = 0; i < 3; ++i) {
                const double travel = model_.stageTravelMm(i);
                if (std::abs(q.dqMm(i)) > travel + eps || std::abs(stageTotalMm_(i) + q.dqMm(i)) > travel + eps)
                    return refuse(format("stage axis %d: %.3f mm (%.3f mm since the start) exceeds its whole travel "
                                         "of %.3f mm",
                                         i + 1, q.dqMm(i), stageTotalMm_(i) + q.dqMm(i), travel));
            }
            const Vector3d tip = tipOf(ref_);
            const Vector3d predicted = tip + model_.knowledge.stageMatrix * q.dqMm;
            const double now = depthBeyondSkinMm(tip);
            const double then = depthBeyondSkinMm(predicted);
            if (then > model_.boundMm + 3.0 * tipStdErrMm(ref_) && then > now + eps)
                return refuse(format("the tip would end %.2f mm beyond the skin surface (now %.2f mm; the bound is "
                                     "%.2f mm)",
                                     then, now, model_.boundMm));
            return SafetyInput::Allow;
        }
        case RequestKind::Rotate: {
            if (!std::isfinite(q.dAlphaDeg) || !std::isfinite(q.dBetaDeg)) return refuse("a non-finite increment");
            if (depthTotalMm_ > eps) return refuse("the needle is inserted: only the insertion stage may move");
            if (std::max(std::abs(q.dAlphaDeg), std::abs(q.dBetaDeg)) > model_.maxRotationStepDeg + eps)
                return refuse(format("%.3f, %.3f deg exceeds the step of %.3f deg per axis", q.dAlphaDeg, q.dBetaDeg,
                                     model_.maxRotationStepDeg));
            if (std::abs(alphaTotalDeg_ + q.dAlphaDeg) > model_.alphaTravelDeg + eps ||
                std::abs(betaTotalDeg_ + q.dBetaDeg) > model_.betaTravelDeg + eps)
                return refuse("the commanded rotation since the start exceeds the rotation stage's whole travel");
            return SafetyInput::Allow;
        }
        case RequestKind::Insert: {
            if (!std::isfinite(q.dDepthMm)) return refuse("a non-finite increment");
            const double total = depthTotalMm_ + q.dDepthMm;
            const double maxDepth = model_.plan.depthMm() + 2.0 * model_.boundMm;
            if (total > maxDepth + eps || total < -model_.boundMm - eps)
                return refuse(format("a total depth of %.2f mm is outside [%.2f, %.2f] mm (the planned depth %.2f mm)",
                                     total, -model_.boundMm, maxDepth, model_.plan.depthMm()));
            if (q.dDepthMm > 0.0) {
                // Into the patient only along the planned path (looser than the workflow's own
                // check by the reading's standard errors: an independent guard, not a second judge).
                const Vector3d tip = tipOf(ref_);
                const double off = (tip - model_.plan.entryMm).norm();
                if (off > model_.boundMm + 2.0 * tipStdErrMm(ref_))
                    return refuse(format("the tip is %.2f mm from the entry (the bound is %.2f mm)", off,
                                         model_.boundMm));
                const Vector3d axis =
                    (ref_.sensorToTracker.linear() * (model_.knowledge.tipInSensorMm - model_.knowledge.baseInSensorMm))
                        .normalized();
                const double angle = angleBetweenDeg(axis, model_.plan.direction());
                if (angle > model_.acceptAngleDeg + 3.0 * rotationStdErrDeg(ref_))
                    return refuse(format("the needle is %.2f deg off the path (acceptAngleDeg %.2f)", angle,
                                         model_.acceptAngleDeg));
            }
            return SafetyInput::Allow;
        }
        case RequestKind::ReadTracker:
        case RequestKind::Finished: break;
    }
    return refuse("not a motion");
}

}  // namespace vrcm
