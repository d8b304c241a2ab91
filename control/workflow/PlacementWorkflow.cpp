#include "control/workflow/PlacementWorkflow.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>

namespace vrcm {

const char* toString(RequestKind k) {
    switch (k) {
        case RequestKind::ReadTracker: return "read";
        case RequestKind::MoveStage: return "translate";
        case RequestKind::Rotate: return "rotate";
        case RequestKind::Insert: return "insert";
        case RequestKind::Finished: return "finish";
    }
    return "?";
}

namespace {

double tolFor(const RunParameters& p) {
    return p.strategy == StrategyKind::Jacobian ? p.jacobian.toleranceDeg : p.adaptive.minDeg;
}

// Sample-weighted mean of two rotations (quaternions on the same hemisphere).
Matrix3d meanRotation(const Matrix3d& a, double wa, const Matrix3d& b, double wb) {
    Eigen::Quaterniond qa(a), qb(b);
    if (qa.dot(qb) < 0.0) qb.coeffs() = -qb.coeffs();
    Eigen::Quaterniond q;
    q.coeffs() = wa * qa.coeffs() + wb * qb.coeffs();
    q.normalize();
    return q.toRotationMatrix();
}

double combinedStdErr(double a, double b) {
    if (a <= 0.0 || b <= 0.0) return std::min(a, b);
    return 1.0 / std::sqrt(1.0 / (a * a) + 1.0 / (b * b));
}

}  // namespace

PlacementWorkflow::PlacementWorkflow(WorkflowKind kind, const Plan& plan,
                                     const ControllerKnowledge& knowledge,
                                     const RunParameters& params)
    : kind_(kind),
      plan_(plan),
      k_(knowledge),
      p_(params),
      excursion_(params.excursionBoundMm, params.maxLeverMm, params.excursionSafetyFactor) {
    p_.workflow = kind;
    const std::string bad = validate(p_);
    if (!bad.empty()) throw std::invalid_argument(bad);
    if (!((plan.targetMm - plan.entryMm).norm() > 0.0) || !plan.entryMm.allFinite() ||
        !plan.targetMm.allFinite())
        throw std::invalid_argument("plan: entry and target must be distinct finite points");
    if (!((k_.tipInSensorMm - k_.baseInSensorMm).norm() > 0.0))
        throw std::invalid_argument("calibration: needle tip and base coincide");
    if (!(std::abs(k_.stageMatrix.determinant()) > 1e-12) || !k_.stageMatrix.allFinite())
        throw std::invalid_argument("calibration: the stage matrix is singular");
    fineTolerance_ = tolFor(p_);
    const double first = kind == WorkflowKind::Hybrid ? p_.coarseToleranceDeg : fineTolerance_;
    strategy_ = makeStrategy(p_, first);
    phase_ = kind == WorkflowKind::VirtualRcm ? Phase::Approach : Phase::Coarse;
    lastEval_.value = std::numeric_limits<double>::quiet_NaN();
}

// ---- small helpers ------------------------------------------------------------------------

int PlacementWorkflow::phaseSamples() const {
    if (finalMode_) return p_.sensing.finalSamples;
    return phase_ == Phase::Coarse ? p_.sensing.samples : p_.sensing.fineSamples;
}

HeuristicKind PlacementWorkflow::phaseHeuristic() const {
    // Away from the patient only the spatially invariant cross product is usable.
    return phase_ == Phase::Coarse ? HeuristicKind::Cross : p_.heuristic;
}

Vector3d PlacementWorkflow::tipOf(const TrackerReading& r) const {
    return r.sensorToTracker * k_.tipInSensorMm;
}

double PlacementWorkflow::tipStdErrMm(const TrackerReading& r) const {
    const double lever = (r.sensorToTracker.linear() * k_.tipInSensorMm).norm();
    const double rot = degToRad(r.rotationStdErrDeg) * lever * std::sqrt(2.0 / 3.0);
    return std::sqrt(r.positionStdErrMm * r.positionStdErrMm + rot * rot);
}

double PlacementWorkflow::entryTolerance(const TrackerReading& r) const {
    return std::max(p_.entryToleranceMm, 2.0 * tipStdErrMm(r));
}

Evaluation PlacementWorkflow::evaluate(const TrackerReading& r) {
    lastEval_ = evaluateHeuristic(phaseHeuristic(), r.sensorToTracker, plan_, k_,
                                  r.positionStdErrMm, r.rotationStdErrDeg);
    haveEval_ = true;
    return lastEval_;
}

WorkflowRequest PlacementWorkflow::read(int samples, Pending then) {
    pending_ = then;
    requestedSamples_ = samples;
    WorkflowRequest q;
    q.kind = RequestKind::ReadTracker;
    q.samples = samples;
    q.minSamples = std::min(p_.sensing.minSamples, samples);
    const bool fin = samples >= p_.sensing.finalSamples;
    q.targetStdErrDeg = fin ? p_.sensing.targetStdErrDeg : p_.sensing.fineStdErrDeg;
    q.targetStdErrMm = fin ? p_.sensing.targetStdErrMm : p_.sensing.fineStdErrMm;
    q.timeoutS = p_.sensing.timeoutS;
    return q;
}

WorkflowRequest PlacementWorkflow::move(const Vector3d& dp, Pending then) {
    pending_ = then;
    ++counts_.translation;
    WorkflowRequest q;
    q.kind = RequestKind::MoveStage;
    q.dqMm = k_.stageMatrix.lu().solve(dp);
    return q;
}

WorkflowRequest PlacementWorkflow::rotate(const Joint2& d) {
    pending_ = Pending::RotateMotion;
    pendingRotation_ = d;
    tipBeforeRotation_ = tipOf(last_);
    tipStdErrBeforeRotation_ = tipStdErrMm(last_);
    ++counts_.rotation;
    if (phase_ == Phase::Coarse) ++counts_.coarseRotation;
    WorkflowRequest q;
    q.kind = RequestKind::Rotate;
    q.dAlphaDeg = d(0);
    q.dBetaDeg = d(1);
    return q;
}

WorkflowRequest PlacementWorkflow::insert(double dDepthMm, Pending then) {
    pending_ = then;
    pendingDepth_ = dDepthMm;
    ++counts_.insertion;
    WorkflowRequest q;
    q.kind = RequestKind::Insert;
    q.dDepthMm = dDepthMm;
    return q;
}

WorkflowRequest PlacementWorkflow::finish(RunStatus s, std::string why) {
    done_ = true;
    phase_ = Phase::Done;
    pending_ = Pending::None;
    finished_ = WorkflowRequest{};
    finished_.kind = RequestKind::Finished;
    finished_.status = s;
    finished_.converged = converged_;
    finished_.message = std::move(why);
    return finished_;
}

// ---- the stepper --------------------------------------------------------------------------

WorkflowRequest PlacementWorkflow::step(const WorkflowOutcome& o) {
    if (done_) return finished_;
    switch (o.kind) {
        case WorkflowOutcome::Kind::Start:
            if (pending_ != Pending::None) return finish(RunStatus::BadInput, "workflow started twice");
            return read(phaseSamples(), Pending::StartRead);
        case WorkflowOutcome::Kind::Reading: return onReading(o.reading);
        case WorkflowOutcome::Kind::Motion: return onMotion(o.motion, o.motionMessage);
    }
    return finish(RunStatus::BadInput, "unknown outcome");
}

WorkflowRequest PlacementWorkflow::onReading(const TrackerReading& r) {
    if (!r.ok) return finish(RunStatus::TrackerLost, "no OK tracker sample within the timeout");
    ++counts_.readings;
    const bool isFinal = requestedSamples_ >= p_.sensing.finalSamples;
    switch (pending_) {
        case Pending::StartRead:
            last_ = r;
            haveReading_ = true;
            lastReadingFinal_ = isFinal;
            if (phase_ == Phase::Coarse) {
                strategy_->start(x_, evaluate(r));
                return decideAlign();
            }
            return decideApproach();
        case Pending::ReadAfterRotate: {
            const Vector3d tip = tipOf(r);
            excursion_.observe(pendingRotation_, tip - tipBeforeRotation_,
                               std::hypot(tipStdErrMm(r), tipStdErrBeforeRotation_));
            last_ = r;
            lastReadingFinal_ = isFinal;
            if (phase_ == Phase::Coarse) {
                strategy_->observe(x_, evaluate(r));
                return decideAlign();
            }
            if ((tip - plan_.entryMm).norm() > entryTolerance(r)) {
                afterRotate_ = r;
                return move(plan_.entryMm - tip, Pending::CompensateMotion);
            }
            strategy_->observe(x_, evaluate(r));
            return decideAlign();
        }
        case Pending::ReadAfterCompensate:
        case Pending::ReadAfterPreCompensate: {
            // Translation leaves the orientation alone: both readings see the same needle
            // direction, so their rotations are averaged; the position is the new one.
            TrackerReading c = r;
            const TrackerReading& a = pending_ == Pending::ReadAfterCompensate ? afterRotate_ : last_;
            c.sensorToTracker.linear() =
                meanRotation(a.sensorToTracker.linear(), std::max(1, a.samplesUsed),
                             r.sensorToTracker.linear(), std::max(1, r.samplesUsed));
            c.rotationStdErrDeg = combinedStdErr(a.rotationStdErrDeg, r.rotationStdErrDeg);
            c.samplesUsed = a.samplesUsed + r.samplesUsed;
            const bool pre = pending_ == Pending::ReadAfterPreCompensate;
            last_ = c;
            lastReadingFinal_ = isFinal;
            if (pre) {
                strategy_->reevaluate(evaluate(c));
            } else {
                strategy_->observe(x_, evaluate(c));
            }
            return decideAlign();
        }
        case Pending::VerifyRead:
            last_ = r;
            lastReadingFinal_ = true;
            finalMode_ = true;
            strategy_->reevaluate(evaluate(r));
            return decideAlign();
        case Pending::ReadAfterApproach:
            last_ = r;
            lastReadingFinal_ = isFinal;
            if (phase_ != Phase::Coarse) evaluate(r);
            return decideApproach();
        case Pending::ReadAfterFinalMove:
            last_ = r;
            lastReadingFinal_ = isFinal;
            evaluate(r);
            return finalEntryCheck();
        case Pending::ReadAfterInsert: return depthCheck(r);
        default: break;
    }
    return finish(RunStatus::BadInput, "unexpected tracker reading");
}

WorkflowRequest PlacementWorkflow::onMotion(MotionOutcome s, const std::string& why) {
    if (s != MotionOutcome::Completed) {
        if (pending_ == Pending::RotateMotion && s == MotionOutcome::RefusedLimit) {
            // The rotation stage refused (joint limit): the strategy may try another way.
            anyRefusal_ = true;
            if (++refusals_ >= 3) return finish(RunStatus::Limit, why);
            strategy_->refused();
            return decideAlign();
        }
        switch (s) {
            case MotionOutcome::RefusedLimit: return finish(RunStatus::Limit, why);
            case MotionOutcome::RefusedNotEnabled: return finish(RunStatus::NotEnabled, why);
            case MotionOutcome::RefusedFault: return finish(RunStatus::Fault, why);
            case MotionOutcome::Stopped: return finish(RunStatus::Stopped, why);
            case MotionOutcome::Completed: break;
        }
    }
    refusals_ = 0;
    switch (pending_) {
        case Pending::RotateMotion:
            x_ += pendingRotation_;
            return read(phaseSamples(), Pending::ReadAfterRotate);
        case Pending::CompensateMotion: return read(phaseSamples(), Pending::ReadAfterCompensate);
        case Pending::PreCompensateMotion:
            return read(phaseSamples(), Pending::ReadAfterPreCompensate);
        case Pending::ApproachMotion:
            return read(kind_ == WorkflowKind::AlignMove ? p_.sensing.finalSamples : phaseSamples(),
                        Pending::ReadAfterApproach);
        case Pending::FinalMoveMotion:
            return read(p_.sensing.finalSamples, Pending::ReadAfterFinalMove);
        case Pending::InsertMotion:
            depthMm_ += pendingDepth_;
            return read(p_.sensing.fineSamples, Pending::ReadAfterInsert);
        case Pending::CorrectionMotion:
            depthMm_ += pendingDepth_;
            return finish(converged_ ? RunStatus::Ok : RunStatus::NotConverged);
        default: break;
    }
    return finish(RunStatus::BadInput, "unexpected motion outcome");
}

WorkflowRequest PlacementWorkflow::decideAlign() {
    if (counts_.rotation >= p_.maxRotationSteps)
        return finish(RunStatus::NotConverged,
                      "no convergence within " + std::to_string(p_.maxRotationSteps) +
                          " rotation steps");
    const StrategyDecision d = strategy_->decide();
    if (d.done) return alignDone();
    Joint2 delta = d.targetDeg - x_;
    const double len = delta.norm();
    if (!std::isfinite(len)) return finish(RunStatus::NotConverged, "the search diverged");
    if (len > p_.maxStepDeg) delta *= p_.maxStepDeg / len;
    if (phase_ != Phase::Coarse) {
        // Near the patient: the tip's excursion before compensation stays under the bound.
        const double offset = (tipOf(last_) - plan_.entryMm).norm() + 2.0 * tipStdErrMm(last_);
        const Joint2 safe = excursion_.clip(delta, offset);
        const bool starved = p_.excursionBoundMm - offset < 0.25 * p_.excursionBoundMm ||
                             safe.norm() < 1e-3 * delta.norm();
        if (starved) {
            // No room left: bring the tip back onto the entry first.
            const Vector3d err = plan_.entryMm - tipOf(last_);
            if (err.norm() > entryTolerance(last_) && preCompensations_ < 3) {
                ++preCompensations_;
                return move(err, Pending::PreCompensateMotion);
            }
            if (safe.norm() <= 0.0)
                return finish(RunStatus::NotConverged,
                              "the excursion bound leaves no room to rotate at this noise level");
        }
        preCompensations_ = 0;
        delta = safe;
    }
    return rotate(delta);
}

WorkflowRequest PlacementWorkflow::alignDone() {
    if (phase_ == Phase::Coarse && kind_ == WorkflowKind::Hybrid) {
        phase_ = Phase::Approach;
        return decideApproach();
    }
    if (!lastReadingFinal_ && verifyCount_ < 3) {
        ++verifyCount_;
        return read(p_.sensing.finalSamples, Pending::VerifyRead);
    }
    converged_ = true;
    if (phase_ == Phase::Coarse) {  // Align/Move: one Cartesian move to the entry
        phase_ = Phase::Approach;
        return decideApproach();
    }
    phase_ = Phase::Final;
    return finalEntryCheck();
}

WorkflowRequest PlacementWorkflow::decideApproach() {
    const Vector3d err = plan_.entryMm - tipOf(last_);
    if (kind_ == WorkflowKind::AlignMove) {
        if (approachMoves_ == 0) {
            ++approachMoves_;
            return move(err, Pending::ApproachMotion);
        }
        return startInsert();
    }
    if (err.norm() <= entryTolerance(last_) || approachMoves_ >= p_.maxEntryMoves)
        return beginFine();
    ++approachMoves_;
    return move(err, Pending::ApproachMotion);
}

WorkflowRequest PlacementWorkflow::beginFine() {
    const bool hadCoarse = kind_ == WorkflowKind::Hybrid;
    phase_ = Phase::Fine;
    verifyCount_ = 0;
    lastReadingFinal_ = false;
    const Evaluation e = evaluate(last_);
    if (hadCoarse)
        strategy_->beginPhase(x_, e, fineTolerance_, p_.heuristic == HeuristicKind::Cross);
    else
        strategy_->start(x_, e);
    return decideAlign();
}

WorkflowRequest PlacementWorkflow::finalEntryCheck() {
    const Vector3d err = plan_.entryMm - tipOf(last_);
    if (err.norm() > entryTolerance(last_) && finalMoves_ < 2) {
        ++finalMoves_;
        return move(err, Pending::FinalMoveMotion);
    }
    return startInsert();
}

WorkflowRequest PlacementWorkflow::startInsert() {
    alignmentEnded_ = true;
    phase_ = Phase::Insert;
    if (!converged_) return finish(RunStatus::NotConverged, "alignment did not converge");
    const Vector3d u = (last_.sensorToTracker.linear() * (k_.tipInSensorMm - k_.baseInSensorMm)).normalized();
    const double measured = angleBetweenDeg(u, plan_.direction());
    if (measured > p_.acceptAngleDeg) {
        converged_ = false;
        char why[160];
        std::snprintf(why, sizeof why, "the needle is %.2f deg off the path (acceptAngleDeg %.2f)%s",
                      measured, p_.acceptAngleDeg, anyRefusal_ ? " after rotation-stage refusals" : "");
        return finish(anyRefusal_ ? RunStatus::Limit : RunStatus::NotConverged, why);
    }
    if (!p_.insert) return finish(RunStatus::Ok);
    const double depth = (plan_.targetMm - tipOf(last_)).dot(u);
    if (!(depth > 0.0)) return finish(RunStatus::NotConverged, "the target is not ahead of the needle tip");
    return insert(depth, Pending::InsertMotion);
}

WorkflowRequest PlacementWorkflow::depthCheck(const TrackerReading& r) {
    // The sensor rides on the tool holder, not on the needle: the reading shows where the
    // needle's depth-0 tip and axis are now; the commanded depth puts the tip along that axis.
    const Vector3d u = (r.sensorToTracker.linear() * (k_.tipInSensorMm - k_.baseInSensorMm)).normalized();
    const Vector3d expected = tipOf(r) + depthMm_ * u;
    const double remaining = (plan_.targetMm - expected).dot(u);
    const double sigma = std::sqrt(tipStdErrMm(r) * tipStdErrMm(r) + tipStdErrMm(last_) * tipStdErrMm(last_)) /
                         std::sqrt(3.0);
    const double tol = std::max(p_.depthToleranceMm, 3.0 * sigma);
    if (std::abs(remaining) > tol && corrections_ == 0) {
        ++corrections_;
        return insert(remaining, Pending::CorrectionMotion);
    }
    return finish(RunStatus::Ok);
}

WorkflowProgress PlacementWorkflow::progress() const {
    WorkflowProgress g;
    switch (phase_) {
        case Phase::Coarse: g.phase = kind_ == WorkflowKind::AlignMove ? "align" : "coarse"; break;
        case Phase::Approach: g.phase = "approach"; break;
        case Phase::Fine: g.phase = finalMode_ ? "final" : "fine"; break;
        case Phase::Final: g.phase = "final"; break;
        case Phase::Insert: g.phase = "insert"; break;
        case Phase::Done: g.phase = "done"; break;
    }
    g.heuristic = phaseHeuristic();
    g.steps = counts_;
    g.heuristicValue = haveEval_ ? lastEval_.value : std::numeric_limits<double>::quiet_NaN();
    g.haveMeasurement = haveReading_;
    if (haveReading_) {
        g.measuredTipMm = tipOf(last_);
        g.measuredDirection =
            (last_.sensorToTracker.linear() * (k_.tipInSensorMm - k_.baseInSensorMm)).normalized();
    }
    g.alphaCommandedDeg = x_(0);
    g.betaCommandedDeg = x_(1);
    g.depthCommandedMm = depthMm_;
    g.alignmentEnded = alignmentEnded_;
    return g;
}

std::unique_ptr<Workflow> makeWorkflow(const Plan& plan, const ControllerKnowledge& knowledge,
                                       const RunParameters& params) {
    switch (params.workflow) {
        case WorkflowKind::AlignMove:
            return std::make_unique<AlignMoveWorkflow>(plan, knowledge, params);
        case WorkflowKind::VirtualRcm:
            return std::make_unique<VirtualRcmWorkflow>(plan, knowledge, params);
        case WorkflowKind::Hybrid: return std::make_unique<HybridWorkflow>(plan, knowledge, params);
    }
    throw std::invalid_argument("workflow: unknown");
}

}  // namespace vrcm
