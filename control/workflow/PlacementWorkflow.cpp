#include "control/workflow/PlacementWorkflow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>

#include "control/core/Text.h"
#include "control/search/StrategyRegistry.h"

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

// Budgets of the retries the workflow allows itself.
constexpr int kMaxVerifications = 3;  // final-size readings confirming one alignment
constexpr int kMaxRecentrings = 3;    // moves back onto the entry in a row when out of room
// A move to sweep the tip across the entry is made when it lengthens the step by this factor.
constexpr double kSweepGain = 1.25;
constexpr int kMaxRefusals = 3;       // refused rotations in a row before the run ends: limit
constexpr int kMaxDepthCorrections = 1;
// A step within this many standard errors of the reading it comes from carries more than a tenth
// of noise: it is taken from a reading refined to the calibration floor (refinesBeforeStep).
constexpr double kRefineWithinSigmas = 10.0;
// A carried position's move is told from a stall by this many standard errors (the threshold
// halfway: half of them each way).
constexpr double kStallSigmas = 5.0;
// A tip standard error this many times what a reading at the entry asks counts as read looser:
// out of room, the tip is then read to the entry's precision at the same pose first.
constexpr double kLooserThanEntry = 1.25;
// The final entry check moves the tip onto the entry once it is off by more than this many of
// its standard errors (elsewhere two): its move is small and carried, so the reading after it
// costs a few samples, and an offset the size of the tip's own uncertainty left uncorrected
// counts in the entry's error as much as that uncertainty does.
constexpr double kFinalEntrySigmas = 1.0;
// Everywhere else a tip counts as on the entry within this many of its standard errors.
constexpr double kEntrySigmas = 2.0;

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

// A translation leaves the orientation alone: the readings before and after it see the same
// needle direction, so their rotations are averaged; the position is the new one.
TrackerReading mergedAfterTranslation(const TrackerReading& before, const TrackerReading& r) {
    TrackerReading c = r;
    c.sensorToTracker.linear() =
        meanRotation(before.sensorToTracker.linear(), std::max(1, before.samplesUsed),
                     r.sensorToTracker.linear(), std::max(1, r.samplesUsed));
    c.rotationStdErrDeg = combinedStdErr(before.rotationStdErrDeg, r.rotationStdErrDeg);
    c.samplesUsed = before.samplesUsed + r.samplesUsed;
    return c;
}

// Two readings at the same pose (no motion between them): one reading of all their samples.
// The positions by their inverse variances (a position carried through a rotation knows more
// than its samples: withCarriedTip), by their samples where a standard error is not known.
TrackerReading mergedSamePose(const TrackerReading& before, const TrackerReading& r) {
    TrackerReading c = mergedAfterTranslation(before, r);
    const double a = before.positionStdErrMm, b = r.positionStdErrMm;
    const bool known = a > 0.0 && b > 0.0 && std::isfinite(a) && std::isfinite(b);
    const double wa = known ? 1.0 / (a * a) : std::max(1, before.samplesUsed);
    const double wb = known ? 1.0 / (b * b) : std::max(1, r.samplesUsed);
    c.sensorToTracker.translation() =
        (wa * before.sensorToTracker.translation() + wb * r.sensorToTracker.translation()) /
        (wa + wb);
    c.positionStdErrMm = combinedStdErr(a, b);
    return c;
}

// A reading carried through a commanded translation `dp` (tracker frame) whose result errs by
// `fraction` of its length (1 sigma, 3-D): the orientation is unchanged, the position moves by dp
// and gains that error.
TrackerReading carriedThrough(const TrackerReading& before, const Vector3d& dp, double fraction) {
    TrackerReading c = before;
    c.sensorToTracker.translation() += dp;
    c.positionStdErrMm = std::hypot(before.positionStdErrMm, fraction * dp.norm());
    return c;
}

// A carried estimate of a point (pa, 3-D standard error a) and a new one (pb, b) merged by
// their inverse variances into *p, *se. False, and nothing merged, when a standard error is
// unusable or the two disagree beyond three standard errors of their difference: the motion
// between them was not what the carried one assumed, and only the new one counts.
bool mergedPoint(const Vector3d& pa, double a, const Vector3d& pb, double b, Vector3d* p,
                 double* se) {
    if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b)) return false;
    if ((pa - pb).norm() > 3.0 * std::hypot(a, b)) return false;
    const double wa = 1.0 / (a * a), wb = 1.0 / (b * b);
    *p = (wa * pa + wb * pb) / (wa + wb);
    *se = combinedStdErr(a, b);
    return true;
}

// A new reading `r` after a translation, merged with the reading before carried through it
// (`predicted`): the rotations by their samples, the positions by mergedPoint (a disagreement
// means the stage did not move as commanded). (A reading's standard errors are already the
// ones it is trusted to: PlacementWorkflow::trusted.)
TrackerReading mergedWithCarried(const TrackerReading& predicted, const TrackerReading& r) {
    TrackerReading c = mergedAfterTranslation(predicted, r);
    c.positionStdErrMm = r.positionStdErrMm;
    Vector3d p;
    double se = 0.0;
    if (mergedPoint(predicted.sensorToTracker.translation(), predicted.positionStdErrMm,
                    r.sensorToTracker.translation(), r.positionStdErrMm, &p, &se)) {
        c.sensorToTracker.translation() = p;
        c.positionStdErrMm = se;
    }
    return c;
}

// A standard error nothing more is needed for (the targets' range ends at 10).
constexpr double kAnyStdErr = 1e3;

// What a new reading must reach so that, combined with what is known (standard error `known`
// from `knownSamples` samples), the whole reaches `target`: 1/b^2 = 1/target^2 - 1/known^2.
double stillNeeded(double target, double known, int knownSamples) {
    if (knownSamples < 2) return target;  // one sample knows no scatter
    if (known <= target) return kAnyStdErr;
    return 1.0 / std::sqrt(1.0 / (target * target) - 1.0 / (known * known));
}

WorkflowInput beginVerdict(const WorkflowPhase& phase) {
    switch (phase.kind) {
        case WorkflowPhase::Kind::Align: return WorkflowInput::BeginAlign;
        case WorkflowPhase::Kind::Entry: return WorkflowInput::BeginEntry;
        case WorkflowPhase::Kind::Insert: return WorkflowInput::BeginInsert;
    }
    return WorkflowInput::BeginInsert;
}

}  // namespace

void PlacementWorkflow::perform(WorkflowAction action) {
    using A = WorkflowAction;
    switch (action) {
        case A::RequestFirstReading: return requestFirstReading();
        case A::TakeFirstReading: return takeFirstReading();
        case A::BeginAlignment: return beginAlignment();
        case A::CommandRotation: return commandRotation();
        case A::ReadAfterRotation: return readAfterRotation();
        case A::TakeRotationReading: return takeRotationReading();
        case A::TakeRotationRefusal: return takeRotationRefusal();
        case A::CommandCompensation: return commandCompensation();
        case A::ReadAfterCompensation: return readAfterCompensation();
        case A::TakeCompensationReading: return takeCompensationReading();
        case A::CommandRecentring: return commandRecentring();
        case A::ReadAfterRecentring: return readAfterRecentring();
        case A::TakeRecentringReading: return takeRecentringReading();
        case A::RequestVerification: return requestVerification();
        case A::TakeVerification: return takeVerification();
        case A::AdvancePhase: return advancePhase();
        case A::CheckEntry: return checkEntry();
        case A::CommandEntryMove: return commandEntryMove();
        case A::ReadAfterEntryMove: return readAfterEntryMove();
        case A::TakeEntryReading: return takeEntryReading();
        case A::CheckPath: return checkPath();
        case A::CommandInsertion: return commandInsertion();
        case A::ReadAfterInsertion: return readAfterInsertion();
        case A::CheckDepth: return checkDepth();
        case A::CommandDepthCorrection: return commandDepthCorrection();
        case A::FinishAfterCorrection: return finishAfterCorrection();
        case A::FinishAsDecided: return finishAsDecided();
        case A::FinishTrackerLost: return finishTrackerLost();
        case A::FinishOnMotion: return finishOnMotion();
    }
}

PlacementWorkflow::PlacementWorkflow(const Plan& plan, const ControllerKnowledge& knowledge,
                                     const RunParameters& params)
    : plan_(plan),
      k_(knowledge),
      p_(params),
      excursion_(params.excursionBoundMm, params.maxLeverMm, params.excursionSafetyFactor) {
    validate(p_).orThrow();
    if (!((plan.targetMm - plan.entryMm).norm() > 0.0) || !plan.entryMm.allFinite() ||
        !plan.targetMm.allFinite())
        throw Failure(ErrorKind::BadInput, "plan: entry and target must be distinct finite points");
    if (!((k_.tipInSensorMm - k_.baseInSensorMm).norm() > 0.0))
        throw Failure(ErrorKind::BadInput, "calibration: needle tip and base coincide");
    if (!(std::abs(k_.stageMatrix.determinant()) > 1e-12) || !k_.stageMatrix.allFinite())
        throw Failure(ErrorKind::BadInput, "calibration: the stage matrix is singular");
    // The strategy's own tolerance rule (its registration) sets the verified alignment's.
    const double tolerance = strategyToleranceDeg(p_);
    phases_ = workflowPhases(p_.workflow, p_, tolerance);
    // The strategy starts with the tolerance of the first alignment phase.
    double first = tolerance;
    for (const WorkflowPhase& ph : phases_) {
        if (ph.kind == WorkflowPhase::Kind::Align) {
            first = ph.toleranceDeg;
            break;
        }
    }
    strategy_ = makeStrategy(p_, first);
    lastEval_.value = std::numeric_limits<double>::quiet_NaN();
}

// ---- the machine --------------------------------------------------------------------------

WorkflowRequest PlacementWorkflow::step(const WorkflowOutcome& o) {
    if (state_ == WorkflowState::Done) return finished_;
    WorkflowInput in = WorkflowInput::Start;
    switch (o.kind) {
        case WorkflowOutcome::Kind::Start: in = WorkflowInput::Start; break;
        case WorkflowOutcome::Kind::Reading:
            in = o.reading.ok ? WorkflowInput::Reading : WorkflowInput::ReadingLost;
            break;
        case WorkflowOutcome::Kind::Motion:
            in = o.motion == MotionOutcome::Completed      ? WorkflowInput::MotionDone
                 : o.motion == MotionOutcome::RefusedLimit ? WorkflowInput::MotionRefused
                                                           : WorkflowInput::MotionHalted;
            break;
    }
    const WorkflowAnswer a = answer(state_, in);
    if (!a.accepted) {
        finish(RunStatus::BadInput, a.refusal);
        return finished_;
    }
    // Take what the input carries.
    if (in == WorkflowInput::Reading) {
        ++counts_.readings;
        reading_ = trusted(o.reading);
    }
    if (o.kind == WorkflowOutcome::Kind::Motion) {
        motion_ = o.motion;
        motionMessage_ = o.motionMessage;
        if (in == WorkflowInput::MotionDone) refusals_ = 0;
        // An insertion counts once the robot was asked to make it (completed, refused or
        // stopped, as the contract counts motions); one the operator declined, or a stop
        // answered while the question waited, never reached the robot and is no insertion
        // step (issue 16: "1 insertion" after a decline).
        if (insertionPending_ && o.motionStarted) ++counts_.insertion;
        insertionPending_ = false;
    }
    run(in);
    return state_ == WorkflowState::Done ? finished_ : request_;
}

void PlacementWorkflow::run(WorkflowInput input) {
    issued_ = false;
    verdicts_.clear();
    for (;;) {
        const WorkflowAnswer a = answer(state_, input);
        if (!a.accepted) {
            finish(RunStatus::BadInput, "internal: " + a.refusal);
            return;
        }
        state_ = a.transition.next;
        perform(a.transition.action);
        if (state_ == WorkflowState::Done) return;
        if (verdicts_.empty()) break;
        input = verdicts_.front();
        verdicts_.erase(verdicts_.begin());
    }
    if (!issued_ || isDecision(state_))
        finish(RunStatus::BadInput, std::string("internal: state '") + toString(state_) +
                                        "' was entered without a request or a verdict");
}

void PlacementWorkflow::push(WorkflowInput verdict) { verdicts_.push_back(verdict); }

void PlacementWorkflow::end(RunStatus status, std::string why) {
    endStatus_ = status;
    endMessage_ = std::move(why);
    push(WorkflowInput::End);
}

// ---- helpers ------------------------------------------------------------------------------

int PlacementWorkflow::phaseSamples() const {
    if (verifying_) return p_.sensing.finalSamples;
    return phase().freeSpace ? p_.sensing.samples
                             : std::max(p_.sensing.fineSamples, fineSamplesNow_);
}

TrackerReading PlacementWorkflow::trusted(TrackerReading r) {
    scatter_.add(r.samplesUsed, r.positionStdErrMm, r.rotationStdErrDeg);
    r.positionStdErrMm = std::max(r.positionStdErrMm, scatter_.positionStdErrMm(r.samplesUsed));
    r.rotationStdErrDeg = std::max(r.rotationStdErrDeg, scatter_.rotationStdErrDeg(r.samplesUsed));
    return r;
}

ExcursionMargin PlacementWorkflow::excursionMargin(const TrackerReading& r) const {
    ExcursionMargin m;
    m.readingMm = tipStdErrMm(r);
    m.toolMm = std::max(0.0, p_.toolTipUncertaintyMm);
    m.staticMm = std::max(0.0, p_.trackerStaticErrorMm);
    m.staticLengthMm = std::max(0.0, p_.trackerStaticLengthMm);
    m.leverMm = k_.tipInSensorMm.norm();
    m.boundMm = p_.excursionBoundMm;
    m.safety = p_.excursionSafetyFactor;
    return m;
}

HeuristicKind PlacementWorkflow::phaseHeuristic() const {
    // Away from the patient only the spatially invariant cross product is usable.
    if (state_ != WorkflowState::Done && phase().freeSpace) return HeuristicKind::Cross;
    return p_.heuristic;
}

Vector3d PlacementWorkflow::tipOf(const TrackerReading& r) const {
    return r.sensorToTracker * k_.tipInSensorMm;
}

Vector3d PlacementWorkflow::axisOf(const TrackerReading& r) const {
    return (r.sensorToTracker.linear() * (k_.tipInSensorMm - k_.baseInSensorMm)).normalized();
}

double PlacementWorkflow::tipStdErrMm(const TrackerReading& r) const {
    const double lever = (r.sensorToTracker.linear() * k_.tipInSensorMm).norm();
    const double rot = degToRad(r.rotationStdErrDeg) * lever * std::sqrt(2.0 / 3.0);
    return std::sqrt(r.positionStdErrMm * r.positionStdErrMm + rot * rot);
}

double PlacementWorkflow::entryStdErrMm() const {
    return p_.sensing.fineStdErrMm * phase().tipFraction;
}

double PlacementWorkflow::entryTolerance(const TrackerReading& r, double sigmas) const {
    return std::max(p_.entryToleranceMm, sigmas * tipStdErrMm(r));
}

double PlacementWorkflow::entryUpperBoundMm(const TrackerReading& r) const {
    return (tipOf(r) - plan_.entryMm).norm() + 2.0 * tipStdErrMm(r);
}

Evaluation PlacementWorkflow::evaluate(const TrackerReading& r) {
    lastEval_ = evaluateHeuristic(phaseHeuristic(), r.sensorToTracker, plan_, k_,
                                  r.positionStdErrMm, r.rotationStdErrDeg);
    haveEval_ = true;
    return lastEval_;
}

ReadPurpose PlacementWorkflow::phaseRole() const {
    return phase().freeSpace ? ReadPurpose::Search : ReadPurpose::Entry;
}

void PlacementWorkflow::read(int samples, ReadPurpose role, const TrackerReading* known,
                             bool knownPosition, double capMm, bool axisOnly) {
    const SensingParameters& s = p_.sensing;
    requestedFinal_ = role == ReadPurpose::Final;
    WorkflowRequest q;
    q.kind = RequestKind::ReadTracker;
    if (role == ReadPurpose::Check) samples = std::min(samples, s.minSamples);
    q.samples = samples;
    q.minSamples = std::min(s.minSamples, samples);
    const bool fin = role == ReadPurpose::Final;
    double deg = fin ? s.targetStdErrDeg : s.fineStdErrDeg;
    // The approach's readings steer the tip onto the entry; the axis they see across their
    // moves adds up (mergedAfterTranslation) and is read to fineStdErrDeg when the alignment at
    // the entry begins (beginAlignment, Refine::Steer), not after every correction.
    if (role == ReadPurpose::Entry && phase().kind == WorkflowPhase::Kind::Entry &&
        !phase().finalReadings)
        deg = kAnyStdErr;
    double mm = fin                          ? s.targetStdErrMm
                : role == ReadPurpose::Entry ? entryStdErrMm()
                                             : s.fineStdErrMm;
    if (fin && floorRule()) {
        // The calibration floor relaxes the final readings only, the axis's standard error
        // being sqrt(2/3) of the rotation's (the two of its three components that tilt the
        // axis). The readings at the entry steer: the excursion bound and the compensation act
        // on the tip's motion, the search on the axis's change from step to step, and a static
        // error (the tool's calibration, the spin's, the tracker's field) leaves both alone, so
        // no floor excuses them from fineStdErrMm and fineStdErrDeg (a fob-2004-field floor of
        // 0.5 deg let them stop at 0.18 deg and Virtual RCM ran out of its 400 rotations).
        // The tip has its own fraction (sensing.floorFractionMm). Never looser than the phase's
        // readings at the entry (entryStdErrMm): the tip's two standard errors count against the
        // excursion bound when the insertion is decided (checkPath), and a field's floor of 2.5 mm
        // would leave none of it.
        if (s.floorDeg > 0.0)
            deg = std::max(deg, std::min(s.fineStdErrDeg,
                                         s.floorFraction * s.floorDeg / std::sqrt(2.0 / 3.0)));
        const double tipFraction = s.floorFractionMm < 0.0 ? s.floorFraction : s.floorFractionMm;
        if (s.floorMm > 0.0) mm = std::max(mm, std::min(entryStdErrMm(), tipFraction * s.floorMm));
    }
    if (known) {
        deg = stillNeeded(deg, known->rotationStdErrDeg, known->samplesUsed);
        if (knownPosition) mm = stillNeeded(mm, known->positionStdErrMm, known->samplesUsed);
    }
    mm = std::min(mm, capMm);
    if (axisOnly) mm = kAnyStdErr;
    q.targetStdErrDeg = deg;
    q.targetStdErrMm = mm;
    // At the skin the excursion margin is a few of the reading's standard errors: no early stop
    // there before the run's pooled scatter allows the targets (a reading that stops on its
    // own standard error reading low is trusted no better than the pool: trusted()). So does
    // a final reading at the entry whose tip is read on its own (Align/Move's single move, a
    // final check's move across a field's change): the insertion is decided on that tip's two
    // standard errors (checkPath), and three fob-2004 samples once read 0.20 mm where the pool
    // allows 0.85. Carried and same-pose final readings keep their own stop.
    const bool tipAlone = !known || !knownPosition;
    if (role == ReadPurpose::Entry ||
        (role == ReadPurpose::Final && phase().kind == WorkflowPhase::Kind::Entry && tipAlone))
        q.minSamples = std::max(q.minSamples, scatter_.samplesFor(mm, deg, samples));
    q.timeoutS = s.timeoutS;
    q.purpose = role;
    request_ = q;
    issued_ = true;
}

void PlacementWorkflow::readAfterTranslation(int samples, ReadPurpose role,
                                             const TrackerReading& before) {
    // Carrying hides a move that did not happen (a stalled stepper) when the move is below what
    // the few samples then read resolve. Without a stall test (below) only the final entry
    // check's moves carry, and at the entry the alignment's compensation or recentring after a
    // step taken from a refined reading (the last correction, made once: no rotation is expected
    // after it), and never from a reading that was carried itself (lastCarried_, which a
    // rotation's reading that merged the carried tip keeps): an unseen stall there leaves the
    // tip where the rotation or the alignment left it (the error that move was to remove), and
    // never accumulates. The safety supervisor checks a rotation against the reading before it
    // as it arrived: carried untested after every compensation, the few samples of those
    // readings hid a rotation that did not happen
    // (SafetySession.ARobotThatStopsMovingHaltsWithMotionMismatch). Every other move carries
    // only with the stall test (below).
    // And only a move small against what is known: a long one (Align/Move's single move, 50-70
    // mm) crosses more of a tracker field's variation than the stage calibration's moves saw.
    // Across a move over which the field changes the tip by more than the reading before knew
    // it, not even the orientation carries: the reading after it is read, and counts, alone (the
    // approach's reading would otherwise average its axis with the free-space one 50 mm away,
    // through another part of the field, and the first rotation at the entry would be decided
    // on that).
    acrossField_ =
        excursionMargin(before).fieldChangeMm(lastMoveMm_.norm()) > before.positionStdErrMm;
    const bool alignAtEntry = phase().kind == WorkflowPhase::Kind::Align && !phase().freeSpace;
    const bool small = !acrossField_ && p_.sensing.moveErrorFraction >= 0.0 &&
                       (phase().kind == WorkflowPhase::Kind::Entry || alignAtEntry) &&
                       !lastCarried_ &&
                       p_.sensing.moveErrorFraction * lastMoveMm_.norm() <= before.positionStdErrMm;
    // A move at the entry carries with the move tested for a stall where the new reading can
    // tell the tip that moved from the tip that stayed, |dp| apart, at kStallSigmas standard
    // errors of the difference along the move (the 3-D standard errors a and b:
    // sqrt((a^2 + b^2) / 3) <= |dp| / kStallSigmas), for less than a reading on its own
    // (entryStdErrMm: a move of a few standard errors), and where what is carried is worth it
    // (a quarter of what a reading on its own reads, or more: not the approach's first reading
    // from the free-space one of few samples, which would keep the correction after it from
    // carrying). A stall then leaves a fresh reading that counts alone (mergedAfterMove). A move
    // too short for that carries untested only where said above: a stall it hides is below
    // what a reading on its own would have told (a final check's 2 mm move against a stage
    // that had stopped went unseen, and the tip was inserted 2.1 mm from the entry).
    stallTest_ = false;
    carryPosition_ = false;
    double capMm = kAnyStdErr;
    if (small) {
        const double a =
            std::hypot(before.positionStdErrMm, p_.sensing.moveErrorFraction * lastMoveMm_.norm());
        const double d = lastMoveMm_.norm() / kStallSigmas;
        const double b = std::sqrt(std::max(0.0, 3.0 * d * d - a * a));
        const double alone = entryStdErrMm();
        if (b > alone && a <= 2.0 * alone && before.samplesUsed >= 2) {
            carryPosition_ = stallTest_ = true;
            capMm = b;
        } else {
            carryPosition_ = phase().finalReadings || (alignAtEntry && stepFromFinal_);
        }
    }
    beforeMove_ =
        carryPosition_ ? carriedThrough(before, lastMoveMm_, p_.sensing.moveErrorFraction) : before;
    read(samples, role, acrossField_ ? nullptr : &beforeMove_, carryPosition_, capMm);
}

TrackerReading PlacementWorkflow::mergedAfterMove() {
    // A move tested for a stall hides none.
    lastCarried_ = carryPosition_ && !stallTest_;
    if (acrossField_) return reading_;
    if (!carryPosition_) return mergedAfterTranslation(beforeMove_, reading_);
    if (stallTest_) {
        // Less than half the move seen along it: the stage stalled (or slipped back).
        const Vector3d along = lastMoveMm_.normalized();
        const double seen =
            (reading_.sensorToTracker.translation() - beforeMove_.sensorToTracker.translation())
                .dot(along);
        if (seen < -0.5 * lastMoveMm_.norm()) {
            lastCarried_ = false;
            return mergedAfterTranslation(beforeMove_, reading_);
        }
    }
    return mergedWithCarried(beforeMove_, reading_);
}

void PlacementWorkflow::move(const Vector3d& dp) {
    lastMoveMm_ = dp;
    ++counts_.translation;
    WorkflowRequest q;
    q.kind = RequestKind::MoveStage;
    q.dqMm = k_.stageMatrix.lu().solve(dp);
    request_ = q;
    issued_ = true;
}

void PlacementWorkflow::finish(RunStatus s, std::string why) {
    state_ = WorkflowState::Done;
    verdicts_.clear();
    finished_ = WorkflowRequest{};
    finished_.kind = RequestKind::Finished;
    finished_.status = s;
    finished_.converged = converged_;
    finished_.message = std::move(why);
}

// ---- actions: start and alignment ---------------------------------------------------------

void PlacementWorkflow::requestFirstReading() { read(phaseSamples(), phaseRole()); }

void PlacementWorkflow::takeFirstReading() {
    last_ = reading_;
    lastCarried_ = false;
    haveReading_ = true;
    lastFinal_ = readingIsFinal();
    push(beginVerdict(phase()));
}

void PlacementWorkflow::beginAlignment() {
    // At the entry the first step is decided on the axis: the approach read its tip only (read),
    // so what the axis still lacks of a reading at the entry is read first, at the same pose.
    if (!phase().freeSpace && !steered_ && last_.rotationStdErrDeg > p_.sensing.fineStdErrDeg) {
        steered_ = true;
        refine_ = Refine::Steer;
        return push(WorkflowInput::Verify);
    }
    const Evaluation e = evaluate(last_);
    if (searchStarted_)
        strategy_->beginPhase(x_, e, phase().toleranceDeg, phaseHeuristic() == searchHeuristic_);
    else
        strategy_->start(x_, e);
    searchStarted_ = true;
    searchHeuristic_ = phaseHeuristic();
    decideAlignment();
}

void PlacementWorkflow::decideAlignment() {
    if (counts_.rotation >= p_.maxRotationSteps)
        return end(RunStatus::NotConverged, "no convergence within " +
                                                std::to_string(p_.maxRotationSteps) +
                                                " rotation steps");
    const StrategyDecision d = strategy_->decide();
    if (d.done) {
        if (!phase().verified) return push(WorkflowInput::PhaseDone);
        // A pose reached by a step taken from a refined reading needs no refinement of its own:
        // the step's error is that reading's, and this one shows nothing worth correcting.
        if (!lastFinal_ && verifications_ < kMaxVerifications) {
            // The axis's error is then the refined reading's that commanded the step: only the tip
            // (the entry, the insertion depth) is refined here.
            return verify(floorRule() && (stepFromFinal_ || axisRefined_) ? Refine::Tip
                                                                          : Refine::Both);
        }
        converged_ = true;
        return push(WorkflowInput::PhaseDone);
    }
    if (d.finalReadingFirst && phase().verified && !lastFinal_ && !axisRefined_ &&
        verifications_ < kMaxVerifications) {
        // The strategy decides its next step on a refined reading: the axis (the step moves
        // the tip; if it decides there is no step, the tip is refined then).
        return verify(floorRule() ? Refine::Axis : Refine::Both);
    }
    Joint2 delta = d.targetDeg - x_;
    const double len = delta.norm();
    if (!std::isfinite(len)) return end(RunStatus::NotConverged, "the search diverged");
    if (refinesBeforeStep()) {
        // Near the end a step may be the last: it carries the error of the reading it is taken
        // from, so that reading's axis is refined to the floor first (docs/controller.md). Its
        // tip is not: the step moves the tip, and the reading after it measures it again.
        return verify(Refine::Axis);
    }
    // maxStepDeg caps each joint's motion in one command (the safety supervisor's limit).
    const double largest = delta.cwiseAbs().maxCoeff();
    if (largest > p_.maxStepDeg) delta *= p_.maxStepDeg / largest;
    if (!phase().freeSpace) {
        // Near the patient: the tip's excursion before compensation stays under the bound,
        // with the margin for what the readings cannot resolve (docs/controller.md).
        const ExcursionMargin margin = excursionMargin(last_);
        const Vector3d offEntry = tipOf(last_) - plan_.entryMm;
        const double distance = offEntry.norm();
        const double offset = distance + margin.offsetMm();
        Joint2 safe = excursion_.clip(delta, x_(1), offset, margin.perDegMm());
        if (p_.sweptCompensation != 0) {
            // The displacement predicted as a vector bounds the path too (either bound holds).
            const Matrix3d R = last_.sensorToTracker.linear();
            const Joint2 swept =
                excursion_.sweptClip(delta, x_(1), R, last_.rotationStdErrDeg, offEntry,
                                     margin.offsetMm(), margin.perDegMm());
            if (swept.norm() > safe.norm()) safe = swept;
            if (sweepsAcross() && !aimedThisDecision_ && safe.norm() < delta.norm()) {
                // Put the tip where the rotation sweeps it across the entry when that
                // lengthens the step by a quarter or more (a move and a reading).
                Joint2 aimed = Joint2::Zero();
                const Vector3d aim = excursion_.sweptStart(
                    delta, x_(1), R, last_.rotationStdErrDeg, offEntry, margin.offsetMm(),
                    margin.perDegMm(), moveErrorBound(), margin.readingMm, &aimed);
                if (aimed.norm() > kSweepGain * safe.norm()) {
                    aimedThisDecision_ = true;
                    aimMm_ = aim;
                    pendingMove_ = plan_.entryMm + aim - tipOf(last_);
                    return push(WorkflowInput::Recentre);
                }
            }
        }
        const bool starved =
            p_.excursionBoundMm - ((offEntry - aimMm_).norm() + margin.offsetMm()) <
                0.25 * p_.excursionBoundMm ||
            safe.norm() < 1e-3 * delta.norm();
        if (starved) {
            // Little room left: bring the tip back onto the entry, and read longer from now on
            // (the reading's share of the margin shrinks), before rotating on.
            const Vector3d err = plan_.entryMm - tipOf(last_);
            // What no reading, however long, can shrink.
            const bool hopeless = margin.floorMm() >= p_.excursionBoundMm;
            const bool longer = !hopeless && phaseSamples() < p_.sensing.finalSamples;
            const bool off = err.norm() > entryTolerance(last_, kEntrySigmas);
            // A tip known less well than a reading at the entry asks (an earlier phase read it
            // looser: Hybrid's approach, sensing.approachFraction): read it to that at this pose
            // first, whatever the sample cap. A move back onto the entry computed from it would
            // carry its error (and could itself take the tip past the bound).
            if (!hopeless && recentrings_ < kMaxRecentrings &&
                last_.positionStdErrMm > kLooserThanEntry * entryStdErrMm()) {
                ++recentrings_;
                refine_ = Refine::Room;
                return push(WorkflowInput::Verify);
            }
            if (!hopeless && (off || longer) && (recentrings_ < kMaxRecentrings || longer)) {
                ++recentrings_;
                if (longer) fineSamplesNow_ = std::min(p_.sensing.finalSamples, 2 * phaseSamples());
                pendingMove_ = err;
                aimMm_ = Vector3d::Zero();
                return push(WorkflowInput::Recentre);
            }
            if (safe.norm() <= 0.0 || hopeless)
                return end(
                    RunStatus::NotConverged,
                    format(
                        "no safe rotation step exists: the excursion bound %.2f mm is taken up by "
                        "the tip's measured distance from the entry %.2f mm and the margin %s, "
                        "with %d-sample readings at the skin",
                        p_.excursionBoundMm, distance, margin.describe().c_str(), phaseSamples()));
        }
        recentrings_ = 0;
        desiredRotation_ = delta;
        rotationShortened_ = safe.norm() < delta.norm();
        delta = safe;
    }
    pendingRotation_ = delta;
    push(WorkflowInput::Rotate);
}

bool PlacementWorkflow::floorRule() const {
    return p_.sensing.floorFraction > 0.0 &&
           (p_.sensing.floorDeg > 0.0 || p_.sensing.floorMm > 0.0);
}

bool PlacementWorkflow::refinesBeforeStep() const {
    if (!floorRule() || !phase().verified || lastFinal_ || axisRefined_ ||
        verifications_ >= kMaxVerifications || !haveEval_)
        return false;
    return lastEval_.angleDeg < kRefineWithinSigmas * lastEval_.angleSigmaDeg;
}

double PlacementWorkflow::moveErrorBound() const {
    // A translation's relative error, bounded (RunParameters::moveErrorBound); left unresolved
    // (a workflow assembled without the station), the station's own default for "unknown".
    return p_.moveErrorBound >= 0.0 ? p_.moveErrorBound
                                    : SensingParameters::kUnknownMoveErrorFraction;
}

bool PlacementWorkflow::sweepsAcross() const {
    // Only the cross heuristic leaves the tip's position out of the evaluation: with the
    // distance heuristic the readings between rotations are taken with the tip on the entry.
    return p_.sweptCompensation != 0 && phaseHeuristic() == HeuristicKind::Cross;
}

void PlacementWorkflow::commandRotation() {
    aimedThisDecision_ = false;
    stepFromFinal_ = lastFinal_ || axisRefined_;
    axisRefined_ = false;
    tipBeforeRotation_ = tipOf(last_);
    tipStdErrBeforeRotation_ = tipStdErrMm(last_);
    rotationBeforeRotation_ = last_.sensorToTracker.linear();
    rotationStdErrBeforeRotation_ = last_.rotationStdErrDeg;
    ++counts_.rotation;
    if (phase().freeSpace) ++counts_.coarseRotation;
    WorkflowRequest q;
    q.kind = RequestKind::Rotate;
    q.dAlphaDeg = pendingRotation_(0);
    q.dBetaDeg = pendingRotation_(1);
    request_ = q;
    issued_ = true;
}

void PlacementWorkflow::readAfterRotation() {
    const double betaBefore = x_(1);
    x_ += pendingRotation_;
    // At the entry a small rotation moves the tip by little: the reading after it starts from
    // the tip before, known to that reading's standard error and, added in quadrature as if it
    // were one more, the most the excursion estimator lets this rotation move the tip (the
    // lever's upper bound and the static errors' change, SearchSafety.h). A stalled or partial
    // rotation moves the tip less, so no unseen motion hides in the carried tip, and the axis,
    // which the rotation turns, is read afresh. In free space the tip is not needed.
    carryTip_ = false;
    if (p_.sensing.carryRotations != 0 && !phase().freeSpace && last_.samplesUsed >= 2) {
        const double moved = excursion_.predictedExcursionMm(pendingRotation_, betaBefore,
                                                             excursionMargin(last_).perDegMm());
        carriedTipStdErrMm_ = std::hypot(tipStdErrBeforeRotation_, moved);
        carryTip_ = std::isfinite(carriedTipStdErrMm_) && carriedTipStdErrMm_ > 0.0;
    }
    if (!carryTip_) return read(phaseSamples(), phaseRole());
    TrackerReading known;
    known.positionStdErrMm = carriedTipStdErrMm_;
    known.rotationStdErrDeg = std::numeric_limits<double>::infinity();  // nothing known
    known.samplesUsed = last_.samplesUsed;
    read(phaseSamples(), phaseRole(), &known, true);
}

TrackerReading PlacementWorkflow::withCarriedTip(const TrackerReading& r, bool* carried) const {
    // A disagreement here means the rotation did something its bound does not allow (a
    // collision, a slipped holder).
    *carried = false;
    const double b = tipStdErrMm(r);
    const Vector3d tip = tipOf(r);
    Vector3d merged;
    double both = 0.0;
    if (!mergedPoint(tipBeforeRotation_, carriedTipStdErrMm_, tip, b, &merged, &both)) return r;
    *carried = true;
    TrackerReading c = r;
    // Moving the sensor's position moves the tip by as much (the orientation is r's).
    c.sensorToTracker.translation() += merged - tip;
    // tipStdErrMm(c) is the combined one: the orientation's share of it is r's.
    const double orientationShare = b * b - r.positionStdErrMm * r.positionStdErrMm;
    c.positionStdErrMm = std::sqrt(std::max(0.0, both * both - orientationShare));
    return c;
}

void PlacementWorkflow::noteExcursion(const TrackerReading& r) {
    if (phase().kind != WorkflowPhase::Kind::Align || phase().freeSpace) return;
    maxEstimatedExcursionMm_ =
        std::max(maxEstimatedExcursionMm_, (tipOf(r) - plan_.entryMm).norm());
}

void PlacementWorkflow::takeRotationReading() {
    // The excursion estimator learns from the new reading alone: the carried tip would pull the
    // displacement it sees towards zero.
    const TrackerReading& fresh = reading_;
    const Vector3d tipFresh = tipOf(fresh);
    noteExcursion(fresh);
    const double turned = radToDeg(
        Eigen::AngleAxisd(fresh.sensorToTracker.linear() * rotationBeforeRotation_.transpose())
            .angle());
    const double sigma = std::hypot(tipStdErrMm(fresh), tipStdErrBeforeRotation_);
    excursion_.observe(pendingRotation_, x_(1) - pendingRotation_(1), tipFresh - tipBeforeRotation_,
                       sigma, turned,
                       std::hypot(fresh.rotationStdErrDeg, rotationStdErrBeforeRotation_));
    if (p_.sweptCompensation != 0 && !phase().freeSpace)
        excursion_.observeVector(pendingRotation_, x_(1) - pendingRotation_(1),
                                 rotationBeforeRotation_, tipFresh - tipBeforeRotation_, sigma);
    bool carried = false;
    const TrackerReading r = carryTip_ ? withCarriedTip(fresh, &carried) : fresh;
    const Vector3d tip = tipOf(r);
    last_ = r;
    // A tip carried through a rotation hides no motion of the rotation's (its uncertainty allows
    // for any the rotation can make), but keeps what the tip before it may hide (lastCarried_):
    // only a reading that counts on its own clears that.
    lastCarried_ = lastCarried_ && carried;
    lastFinal_ = readingIsFinal();
    if (!phase().freeSpace) {
        // Swept: after a step the bound shortened, the compensation puts the tip where the
        // same step again would sweep it across the entry (the search mostly goes on the way it
        // went; if it turns, the step rule sees where the tip is).
        Vector3d aim = Vector3d::Zero();
        if (sweepsAcross() && rotationShortened_) {
            const ExcursionMargin margin = excursionMargin(r);
            aim = excursion_.sweptStart(desiredRotation_, x_(1), r.sensorToTracker.linear(),
                                        r.rotationStdErrDeg, tip - plan_.entryMm, margin.offsetMm(),
                                        margin.perDegMm(), moveErrorBound(), margin.readingMm);
        }
        aimMm_ = aim;
        compensationTargetMm_ = plan_.entryMm + aim;
        if ((tip - compensationTargetMm_).norm() > entryTolerance(r, kEntrySigmas)) {
            afterRotation_ = r;
            return push(WorkflowInput::Compensate);
        }
    }
    strategy_->observe(x_, evaluate(r));
    decideAlignment();
}

void PlacementWorkflow::takeRotationRefusal() {
    // The rotation stage refused (joint limit): the strategy may try another way.
    anyRefusal_ = true;
    if (++refusals_ >= kMaxRefusals) return end(RunStatus::Limit, motionMessage_);
    strategy_->refused();
    decideAlignment();
}

void PlacementWorkflow::commandCompensation() {
    move(compensationTargetMm_ - tipOf(afterRotation_));
}

void PlacementWorkflow::readAfterCompensation() {
    readAfterTranslation(phaseSamples(), phaseRole(), afterRotation_);
}

void PlacementWorkflow::takeCompensationReading() {
    // The estimate is the whole one: this reading with the one before carried through the move
    // (a reading of few samples on its own scatters by more than the excursion).
    last_ = mergedAfterMove();
    noteExcursion(last_);
    lastFinal_ = readingIsFinal();
    strategy_->observe(x_, evaluate(last_));
    decideAlignment();
}

void PlacementWorkflow::commandRecentring() { move(pendingMove_); }

void PlacementWorkflow::readAfterRecentring() {
    readAfterTranslation(phaseSamples(), phaseRole(), last_);
}

void PlacementWorkflow::takeRecentringReading() {
    // The estimate is the whole one: this reading with the one before carried through the move
    // (a reading of few samples on its own scatters by more than the excursion).
    last_ = mergedAfterMove();
    noteExcursion(last_);
    lastFinal_ = readingIsFinal();
    strategy_->reevaluate(evaluate(last_));
    decideAlignment();
}

void PlacementWorkflow::verify(Refine what) {
    ++verifications_;
    refine_ = what;
    push(WorkflowInput::Verify);
}

// The samples already taken at this pose count: the verification adds what they lack.
void PlacementWorkflow::requestVerification() {
    if (refine_ == Refine::Room) return read(phaseSamples(), ReadPurpose::Entry, &last_, true);
    if (refine_ == Refine::Steer)
        return read(phaseSamples(), ReadPurpose::Entry, &last_, true, kAnyStdErr, true);
    read(p_.sensing.finalSamples, ReadPurpose::Final, &last_, true);
    if (refine_ == Refine::Tip) request_.targetStdErrDeg = kAnyStdErr;
    if (refine_ == Refine::Axis) request_.targetStdErrMm = kAnyStdErr;
}

void PlacementWorkflow::takeVerification() {
    last_ = mergedSamePose(last_, reading_);
    // Not a verification: the axis read for the alignment's first step, which begins now.
    if (refine_ == Refine::Steer) return beginAlignment();
    if (refine_ == Refine::Room) {
        // Not a verification: the tip read to the entry's precision, for the excursion's room.
        strategy_->reevaluate(evaluate(last_));
        return decideAlignment();
    }
    // An axis-only refinement leaves the tip as it was: not final.
    lastFinal_ = refine_ != Refine::Axis;
    if (refine_ == Refine::Axis) axisRefined_ = true;
    verifying_ = true;
    strategy_->reevaluate(evaluate(last_));
    decideAlignment();
}

// ---- actions: phases and the entry --------------------------------------------------------

void PlacementWorkflow::advancePhase() {
    ++phaseIndex_;
    fineSamplesNow_ = 0;
    verifying_ = false;
    lastFinal_ = false;
    stepFromFinal_ = false;
    axisRefined_ = false;
    verifications_ = 0;
    entryMoves_ = 0;
    reapproaching_ = false;
    steered_ = false;
    push(beginVerdict(phase()));
}

void PlacementWorkflow::checkEntry() {
    const Vector3d err = plan_.entryMm - tipOf(last_);
    const bool off = err.norm() > entryTolerance(last_, phase().finalReadings ? kFinalEntrySigmas
                                                                              : kEntrySigmas);
    bool again = false;
    if (entryMoves_ < phase().maxMoves) {
        again = phase().alwaysMove || off;
    } else if (entryMoves_ < phase().maxMoves + phase().reapproachMoves && off &&
               (reapproaching_ || entryUpperBoundMm(last_) > p_.excursionBoundMm)) {
        // The planned moves missed the entry's acceptance threshold: approach again.
        reapproaching_ = true;
        again = true;
    }
    if (again) {
        pendingMove_ = err;
        return push(WorkflowInput::MoveToEntry);
    }
    push(WorkflowInput::PhaseDone);
}

void PlacementWorkflow::commandEntryMove() {
    ++entryMoves_;
    move(pendingMove_);
}

void PlacementWorkflow::readAfterEntryMove() {
    // A translation: the orientation is the one already read.
    if (phase().finalReadings) {
        readAfterTranslation(p_.sensing.finalSamples, ReadPurpose::Final, last_);
        // The entry and the depth are decided here; the axis was decided by the alignment
        // before, and a translation leaves it as it was.
        if (floorRule()) request_.targetStdErrDeg = kAnyStdErr;
    } else
        readAfterTranslation(phaseSamples(), phaseRole(), last_);
}

void PlacementWorkflow::takeEntryReading() {
    last_ = mergedAfterMove();
    lastFinal_ = readingIsFinal();
    evaluate(last_);
    checkEntry();
}

// ---- actions: insertion and the end -------------------------------------------------------

void PlacementWorkflow::checkPath() {
    alignmentEnded_ = true;
    if (!converged_) return end(RunStatus::NotConverged, "alignment did not converge");
    const Vector3d u = axisOf(last_);
    const double measured = angleBetweenDeg(u, plan_.direction());
    if (measured > p_.acceptAngleDeg) {
        converged_ = false;
        return end(anyRefusal_ ? RunStatus::Limit : RunStatus::NotConverged,
                   format("the needle is %.2f deg off the path (acceptAngleDeg %.2f)%s", measured,
                          p_.acceptAngleDeg, anyRefusal_ ? " after rotation-stage refusals" : ""));
    }
    // The needle enters the skin where the tip is: not farther from the entry than the bound
    // the tip is held to at the skin (the measured distance plus two standard errors).
    const double off = entryUpperBoundMm(last_);
    if (off > p_.excursionBoundMm) {
        converged_ = false;
        return end(RunStatus::NotConverged,
                   format("the tip is %.2f mm from the entry (%.2f mm with two standard errors; "
                          "excursionBoundMm %.2f)",
                          (tipOf(last_) - plan_.entryMm).norm(), off, p_.excursionBoundMm));
    }
    if (!p_.insert) return end(RunStatus::Ok);
    const double depth = (plan_.targetMm - tipOf(last_)).dot(u);
    if (!(depth > 0.0))
        return end(RunStatus::NotConverged, "the target is not ahead of the needle tip");
    pendingDepth_ = depth;
    push(WorkflowInput::Insert);
}

void PlacementWorkflow::commandInsertion() {
    insertionPending_ = true;
    WorkflowRequest q;
    q.kind = RequestKind::Insert;
    q.dDepthMm = pendingDepth_;
    request_ = q;
    issued_ = true;
}

void PlacementWorkflow::readAfterInsertion() {
    depthMm_ += pendingDepth_;
    // The sensor rides on the holder, which the insertion does not move: this reading cannot
    // see the depth. It is the safety supervisor's check that the holder stood still during
    // the insertion (and the depth check's that the needle's line did not move), so it takes
    // the fewest samples that check needs: minSamples.
    read(p_.sensing.fineSamples, ReadPurpose::Check);
}

void PlacementWorkflow::checkDepth() {
    // The sensor rides on the tool holder, not on the needle: the reading shows where the
    // needle's depth-0 tip and axis are now; the commanded depth puts the tip along that axis.
    const TrackerReading& r = reading_;
    const Vector3d u = axisOf(r);
    const Vector3d expected = tipOf(r) + depthMm_ * u;
    const double remaining = (plan_.targetMm - expected).dot(u);
    const double sigma = std::sqrt(tipStdErrMm(r) * tipStdErrMm(r) + tipStdErrMm(last_) * tipStdErrMm(last_)) /
                         std::sqrt(3.0);
    const double tol = std::max(p_.depthToleranceMm, 3.0 * sigma);
    if (std::abs(remaining) > tol && corrections_ < kMaxDepthCorrections) {
        ++corrections_;
        pendingDepth_ = remaining;
        return push(WorkflowInput::CorrectDepth);
    }
    end(RunStatus::Ok);
}

void PlacementWorkflow::commandDepthCorrection() { commandInsertion(); }

void PlacementWorkflow::finishAfterCorrection() {
    depthMm_ += pendingDepth_;
    finish(converged_ ? RunStatus::Ok : RunStatus::NotConverged);
}

void PlacementWorkflow::finishAsDecided() { finish(endStatus_, endMessage_); }

void PlacementWorkflow::finishTrackerLost() {
    finish(RunStatus::TrackerLost, "no OK tracker sample within the timeout");
}

void PlacementWorkflow::finishOnMotion() {
    switch (motion_) {
        case MotionOutcome::RefusedLimit: return finish(RunStatus::Limit, motionMessage_);
        case MotionOutcome::RefusedNotEnabled: return finish(RunStatus::NotEnabled, motionMessage_);
        case MotionOutcome::RefusedFault: return finish(RunStatus::Fault, motionMessage_);
        case MotionOutcome::Stopped: return finish(RunStatus::Stopped, motionMessage_);
        case MotionOutcome::Completed: break;
    }
    finish(RunStatus::BadInput, "internal: a completed motion ended the run");
}

// ---- progress -----------------------------------------------------------------------------

WorkflowProgress PlacementWorkflow::progress() const {
    WorkflowProgress g;
    g.phase = state_ == WorkflowState::Done ? "done"
              : verifying_                  ? phase().verifyingName
                                            : phase().name;
    g.heuristic = phaseHeuristic();
    g.steps = counts_;
    g.heuristicValue = haveEval_ ? lastEval_.value : std::numeric_limits<double>::quiet_NaN();
    g.haveMeasurement = haveReading_;
    if (haveReading_) {
        g.measuredTipMm = tipOf(last_);
        g.measuredDirection = axisOf(last_);
        g.measuredTipStdErrMm = tipStdErrMm(last_);
    }
    g.alphaCommandedDeg = x_(0);
    g.betaCommandedDeg = x_(1);
    g.depthCommandedMm = depthMm_;
    g.alignmentEnded = alignmentEnded_;
    g.holdingEntry = state_ != WorkflowState::Done && phase().kind == WorkflowPhase::Kind::Align &&
                     !phase().freeSpace;
    g.maxEstimatedExcursionMm = maxEstimatedExcursionMm_;
    return g;
}

std::unique_ptr<Workflow> makeWorkflow(const Plan& plan, const ControllerKnowledge& knowledge,
                                       const RunParameters& params) {
    return std::make_unique<PlacementWorkflow>(plan, knowledge, params);
}

}  // namespace vrcm
