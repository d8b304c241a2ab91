// The calibration floor of noise-aware sensing (docs/controller.md, "Noise-aware sensing"): a
// reading at the entry stops once its standard errors are a fraction of the floor the
// calibrations set (sensing.floorFraction, floorMm, floorDeg), counting the samples already
// taken at the same pose; the reading after the insertion is the safety check's minSamples.
// The driver averages samples one at a time and stops as devices/RunSession does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "control/sensing/PoseAverage.h"
#include "control/sensing/SampleScatter.h"
#include "control/workflow/PlacementWorkflow.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;
using namespace vrcm::test;

namespace {

struct Read {
    WorkflowRequest request;
    TrackerReading reading;
    std::string phase;
    bool afterInsertion = false;
    bool afterMotion = false;  // a motion came between the previous reading and this one
    RequestKind before = RequestKind::Finished;  // the request before this reading (none: Finished)
    RequestKind next = RequestKind::Finished;    // the request after it
    Vector3d freshTipMm = Vector3d::Zero();      // the tip this reading alone shows
    Vector3d tipAfterMm = Vector3d::Zero();      // the workflow's measured tip once it is in
    double tipStdErrAfterMm = 0.0;               // ... and its standard error
    Vector3d freshAxis = Vector3d::UnitZ();      // the axis this reading alone shows
    Vector3d axisAfter = Vector3d::UnitZ();      // the workflow's measured axis once it is in
    double lastMoveMm = 0.0;                     // the length of the last translation before it
};

struct FloorRun {
    std::vector<Read> reads;
    WorkflowRequest finished;
    int samples = 0;
    double angleErrorDeg = 0.0;
    double entryErrorMm = -1.0;  // the true tip's distance from the entry when the insertion began
    // The true tip's largest distance from the entry after a motion at the entry (the phases
    // after the approach, before the insertion).
    double maxExcursionMm = 0.0;
};

// The session's stop rule: stop after max(2, minSamples) samples once both standard errors are
// at most the targets, else after `samples`.
TrackerReading readLikeTheSession(ModelRobot& w, const WorkflowRequest& q) {
    PoseAverage avg;
    while (avg.count() < q.samples) {
        avg.add(w.noisySample(), 0.01 * avg.count());
        if (avg.count() >= std::max(2, q.minSamples) &&
            avg.positionStdErrMm() <= q.targetStdErrMm &&
            avg.rotationStdErrDeg() <= q.targetStdErrDeg)
            break;
    }
    TrackerReading r;
    r.ok = true;
    r.sensorToTracker = avg.mean();
    r.samplesUsed = avg.count();
    r.positionStdErrMm = avg.positionStdErrMm();
    r.rotationStdErrDeg = avg.rotationStdErrDeg();
    return r;
}

// A reading after an approach move that asks its tip for what tells the move from a stall:
// looser than a reading on its own (Hybrid's approach: sensing.approachFraction times
// fineStdErrMm), but something.
bool stallTested(const Read& r) {
    const SensingParameters s = RunParameters{}.sensing;
    return r.request.targetStdErrMm > s.approachFraction * s.fineStdErrMm + 1e-12 &&
           r.request.targetStdErrMm < 100.0;
}

ModelRobot noisyRobot(unsigned seed) {
    ModelRobot w;
    w.alpha = 12;
    w.beta = -8;
    w.positionRmsMm = 0.5;
    w.orientationRmsDeg = 0.3;
    w.rng.seed(seed);
    return w;
}

Plan planFor(const ModelRobot& w) {
    Plan plan;
    plan.entryMm = w.tipAt(0, 0) + Vector3d(3, -2, 1);
    plan.targetMm = plan.entryMm + 80.0 * w.axisAt(0, 0);
    return plan;
}

// `stageGain`: the stage moves that many times what the controller's (ideal) knowledge says;
// `stallAfter` >= 0: the stage stalls after that many translations (they complete unmoved).
// `approachMm`: the entry that much farther along the needle.
FloorRun drive(ModelRobot& w, const RunParameters& params, double stageGain = 1.0,
               int stallAfter = -1, double approachMm = 0.0) {
    Plan plan = planFor(w);
    plan.entryMm += approachMm * w.axisAt(0, 0);
    plan.targetMm += approachMm * w.axisAt(0, 0);
    PlacementWorkflow wf(plan, w.idealKnowledge(), params);
    w.S *= stageGain;
    FloorRun run;
    bool inserted = false, moved = true;
    int translations = 0;
    double lastMoveMm = 0.0;
    RequestKind before = RequestKind::Finished;
    WorkflowRequest q = wf.step(WorkflowOutcome::start());
    for (int i = 0; i < 10000 && q.kind != RequestKind::Finished; ++i) {
        WorkflowOutcome o;
        const bool read = q.kind == RequestKind::ReadTracker;
        if (read) {
            Read r{q, readLikeTheSession(w, q), wf.progress().phase, inserted, moved, before};
            r.lastMoveMm = lastMoveMm;
            moved = false;
            run.samples += r.reading.samplesUsed;
            run.reads.push_back(r);
            o = WorkflowOutcome::of(r.reading);
        } else {
            moved = true;
            if (q.kind == RequestKind::Insert && !inserted) {
                inserted = true;
                run.entryErrorMm = (w.tip() - plan.entryMm).norm();
            }
            if (q.kind == RequestKind::MoveStage) lastMoveMm = q.dqMm.norm();
            const bool stalled =
                q.kind == RequestKind::MoveStage && stallAfter >= 0 && translations++ >= stallAfter;
            o = stalled ? WorkflowOutcome::of(MotionOutcome::Completed) : answerExactly(w, q);
            const std::string phase = wf.progress().phase;
            if (!inserted && phase != "coarse" && phase != "approach")
                run.maxExcursionMm = std::max(run.maxExcursionMm, (w.tip() - plan.entryMm).norm());
        }
        before = q.kind;
        q = wf.step(o);
        if (read) {
            Read& r = run.reads.back();
            r.next = q.kind;
            const ControllerKnowledge k = w.idealKnowledge();
            r.freshTipMm = r.reading.sensorToTracker * k.tipInSensorMm;
            r.tipAfterMm = wf.progress().measuredTipMm;
            r.tipStdErrAfterMm = wf.progress().measuredTipStdErrMm;
            r.freshAxis =
                (r.reading.sensorToTracker.linear() * (k.tipInSensorMm - k.baseInSensorMm))
                    .normalized();
            r.axisAfter = wf.progress().measuredDirection;
        }
    }
    run.finished = q;
    run.angleErrorDeg = angleBetweenDeg(w.axis(), plan.direction());
    return run;
}

RunParameters withFloor(double fraction, double floorMm, double floorDeg,
                        double moveErrorFraction = -1.0) {
    RunParameters p;
    p.sensing.moveErrorFraction = moveErrorFraction;
    p.workflow = WorkflowKind::Hybrid;
    p.sensing.floorFraction = fraction;
    p.sensing.floorFractionMm =
        -1.0;  // the tip's as the axis's: one fraction (TheTipHasItsOwnFraction)
    p.sensing.floorMm = floorMm;
    p.sensing.floorDeg = floorDeg;
    return p;
}

}  // namespace

TEST(SensingFloor, ReadingsAtTheEntryStopAtTheFractionOfTheFloor) {
    const double f = 0.5, floorMm = 0.4, floorDeg = 0.05;
    ModelRobot w = noisyRobot(3);
    const FloorRun run = drive(w, withFloor(f, floorMm, floorDeg));
    ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
    const SensingParameters s = RunParameters{}.sensing;
    const double finalDeg = f * floorDeg / std::sqrt(2.0 / 3.0);
    int entry = 0, final = 0;
    for (const Read& r : run.reads) {
        const WorkflowRequest& q = r.request;
        if (r.afterInsertion || r.phase == "coarse") continue;
        // At the entry: the tip to max(fineStdErrMm, f floorMm), the axis to the absolute target
        // or the floor's, whichever is looser; a target may only be looser still where earlier
        // readings at the pose already know part of it (never tighter than the floor's).
        EXPECT_GE(q.targetStdErrMm, std::max(s.fineStdErrMm, f * floorMm) - 1e-12) << r.phase;
        if (q.samples >= s.finalSamples) {
            ++final;
            EXPECT_GE(q.targetStdErrDeg, finalDeg - 1e-12);
        } else {
            ++entry;
            EXPECT_GE(q.targetStdErrDeg, std::max(s.fineStdErrDeg, finalDeg) - 1e-12);
        }
        // A reading that stopped before its cap met its targets.
        if (r.reading.samplesUsed < q.samples) {
            EXPECT_LE(r.reading.positionStdErrMm, q.targetStdErrMm);
            EXPECT_LE(r.reading.rotationStdErrDeg, q.targetStdErrDeg);
        }
    }
    EXPECT_GT(entry, 0);
    EXPECT_GT(final, 0);
}

TEST(SensingFloor, TheTipHasItsOwnFraction) {
    // The final readings ask the tip for floorFractionMm of its floor and the axis for
    // floorFraction of its own; floorFractionMm < 0 takes floorFraction. A target is looser
    // than that only by what the pose already knows (1/b^2 = 1/t^2 - 1/known^2): with a floor
    // well below what the readings at the entry know, the tightest is near it.
    const double floorMm = 0.1, floorDeg = 0.05, f = 0.3;
    const double finalDeg = f * floorDeg / std::sqrt(2.0 / 3.0);
    for (const double fMm : {0.45, -1.0}) {
        const double tMm = (fMm < 0.0 ? f : fMm) * floorMm;
        double tightestMm = 1e9, tightestDeg = 1e9;
        for (unsigned seed = 1; seed <= 3; ++seed) {
            ModelRobot w = noisyRobot(seed);
            RunParameters p = withFloor(f, floorMm, floorDeg);
            p.sensing.floorFractionMm = fMm;
            const FloorRun run = drive(w, p);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            for (const Read& r : run.reads) {
                if (r.request.purpose != ReadPurpose::Final) continue;
                tightestMm = std::min(tightestMm, r.request.targetStdErrMm);
                tightestDeg = std::min(tightestDeg, r.request.targetStdErrDeg);
            }
        }
        EXPECT_GE(tightestMm, tMm * (1 - 1e-12)) << "fMm " << fMm;
        EXPECT_LT(tightestMm, 1.2 * tMm) << "fMm " << fMm;
        EXPECT_GE(tightestDeg, finalDeg * (1 - 1e-12)) << "fMm " << fMm;
        EXPECT_LT(tightestDeg, 1.2 * finalDeg) << "fMm " << fMm;
    }
    EXPECT_EQ(RunParameters{}.sensing.floorFractionMm, 2.0);
}

TEST(SensingFloor, AReadingAtAKnownPoseTakesOnlyWhatIsMissing) {
    // A verification at the pose of the reading before it (no motion between) asks for what,
    // combined with that reading, reaches the final targets: 1/b^2 = 1/t^2 - 1/known^2 for the
    // tip; and once it stops early, the two together meet the target. The reading before counts
    // with the standard error it is trusted to: its own, or the floor of the run's pooled
    // scatter for its size where that is larger (control/sensing/SampleScatter.h).
    const double f = 0.3, floorMm = 0.4, floorDeg = 0.05;
    const SensingParameters s = RunParameters{}.sensing;
    const double tMm = std::max(s.targetStdErrMm, f * floorMm);
    int known = 0, early = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        ModelRobot w = noisyRobot(seed);
        const FloorRun run = drive(w, withFloor(f, floorMm, floorDeg));
        ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
        SampleScatter pool;
        for (std::size_t i = 1; i < run.reads.size(); ++i) {
            const Read& r = run.reads[i];
            const Read& before = run.reads[i - 1];
            pool.add(before.reading.samplesUsed, before.reading.positionStdErrMm,
                     before.reading.rotationStdErrDeg);
            if (r.afterMotion || r.afterInsertion || r.request.purpose != ReadPurpose::Final ||
                before.request.purpose == ReadPurpose::Final)
                continue;
            ++known;
            const double e = std::max(before.reading.positionStdErrMm,
                                      pool.positionStdErrMm(before.reading.samplesUsed));
            ASSERT_GE(before.reading.samplesUsed, 2);
            if (e <= tMm || r.next == RequestKind::Rotate) {
                // The tip already known, or a refinement before a step (which moves the tip):
                // nothing more is asked of it.
                EXPECT_GE(r.request.targetStdErrMm, 100.0);
                continue;
            }
            EXPECT_NEAR(r.request.targetStdErrMm,
                        1.0 / std::sqrt(1.0 / (tMm * tMm) - 1.0 / (e * e)), 1e-9 * tMm);
            if (r.reading.samplesUsed < r.request.samples) {
                ++early;
                const double b = r.reading.positionStdErrMm;
                EXPECT_LE(1.0 / std::sqrt(1.0 / (e * e) + 1.0 / (b * b)), tMm * (1 + 1e-9));
            }
        }
    }
    EXPECT_GT(known, 3);
    EXPECT_GT(early, 0);
}

TEST(SensingFloor, ALowerFloorBuysMoreSamplesAndAccuracy) {
    // Seeded: the same 20 robots with the floor and with a quarter of it.
    int more = 0;
    double angleHigh = 0.0, angleLow = 0.0;
    long samplesHigh = 0, samplesLow = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
        ModelRobot a = noisyRobot(seed), b = noisyRobot(seed);
        const FloorRun high = drive(a, withFloor(0.5, 0.4, 0.08));
        const FloorRun low = drive(b, withFloor(0.5, 0.1, 0.02));
        ASSERT_EQ(high.finished.status, RunStatus::Ok) << high.finished.message;
        ASSERT_EQ(low.finished.status, RunStatus::Ok) << low.finished.message;
        if (low.samples > high.samples) ++more;
        samplesHigh += high.samples;
        samplesLow += low.samples;
        angleHigh += high.angleErrorDeg;
        angleLow += low.angleErrorDeg;
    }
    EXPECT_GE(more, 18) << "samples " << samplesHigh << " with the floor, " << samplesLow
                        << " with a quarter";
    EXPECT_GT(samplesLow, 2 * samplesHigh);
    EXPECT_LT(angleLow, angleHigh);
}

TEST(SensingFloor, NoFloorKeepsTheAbsoluteTargets) {
    ModelRobot w = noisyRobot(5);
    const FloorRun run = drive(w, withFloor(0.0, 0.4, 0.05));
    ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
    const SensingParameters s = RunParameters{}.sensing;
    bool sawFinal = false;
    for (const Read& r : run.reads) {
        if (r.afterInsertion || r.phase == "coarse" || r.request.samples < s.finalSamples) continue;
        sawFinal = true;
        // The absolute final targets, or looser only by what the pose already knows.
        EXPECT_GE(r.request.targetStdErrDeg, s.targetStdErrDeg);
    }
    EXPECT_TRUE(sawFinal);
}

TEST(SensingFloor, TheReadingAfterTheInsertionIsTheSafetyChecksMinimum) {
    ModelRobot w = noisyRobot(7);
    const FloorRun run = drive(w, withFloor(0.5, 0.4, 0.05));
    ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
    int after = 0;
    for (const Read& r : run.reads) {
        if (!r.afterInsertion) continue;
        ++after;
        EXPECT_EQ(r.request.samples, RunParameters{}.sensing.minSamples);
        EXPECT_EQ(r.reading.samplesUsed, RunParameters{}.sensing.minSamples);
    }
    EXPECT_EQ(after, 1);
}

TEST(SensingFloor, ParametersAreValidated) {
    RunParameters p;
    EXPECT_TRUE(setParameter(p, "sensing.floorFraction", 0.0));
    EXPECT_TRUE(setParameter(p, "sensing.floorFraction", 10.0));
    EXPECT_TRUE(setParameter(p, "sensing.floorFractionMm", -1.0));
    EXPECT_TRUE(setParameter(p, "sensing.floorFractionMm", 0.0));
    for (double bad : {-1.5, 10.5, std::nan("")})
        EXPECT_FALSE(setParameter(p, "sensing.floorFractionMm", bad)) << bad;
    for (double bad : {-0.1, 10.5, std::nan("")}) {
        const Status s = setParameter(p, "sensing.floorFraction", bad);
        EXPECT_FALSE(s);
        EXPECT_NE(s.message().find("sensing.floorFraction"), std::string::npos) << s.message();
    }
    EXPECT_TRUE(setParameter(p, "sensing.floorMm", -1.0));
    EXPECT_TRUE(setParameter(p, "sensing.floorDeg", 0.02));
    EXPECT_FALSE(setParameter(p, "sensing.floorMm", -2.0));
    EXPECT_FALSE(setParameter(p, "sensing.floorDeg", 91.0));
    RunParameters q;
    q.sensing.floorFraction = -1.0;
    const Status v = validate(q);
    EXPECT_FALSE(v);
    EXPECT_NE(v.message().find("sensing.floorFraction"), std::string::npos) << v.message();
    EXPECT_EQ(RunParameters{}.sensing.floorFraction, 1.75);
    EXPECT_EQ(RunParameters{}.sensing.floorMm, -1.0);
}

TEST(SensingFloor, ARefinementBeforeAStepRefinesTheAxisOnly) {
    // Near the end of a verified alignment the reading a step is taken from is refined first: its
    // axis to the final targets (the step carries its error), its tip not at all (the step moves
    // the tip, and the reading after it measures it again).
    const double f = 0.3, floorMm = 0.4, floorDeg = 0.05;
    int refinements = 0;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        ModelRobot w = noisyRobot(seed);
        const FloorRun run = drive(w, withFloor(f, floorMm, floorDeg));
        ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
        for (const Read& r : run.reads) {
            if (r.request.purpose != ReadPurpose::Final || r.afterMotion ||
                r.next != RequestKind::Rotate)
                continue;
            ++refinements;
            EXPECT_GE(r.request.targetStdErrMm, 100.0) << "seed " << seed;
            EXPECT_LT(r.request.targetStdErrDeg, 1.0) << "seed " << seed;
        }
    }
    EXPECT_GT(refinements, 0);
}

TEST(SensingFloor, TheFinalEntryCheckStartsFromTheReadingBeforeCarriedThroughTheMove) {
    // With a stage known to 1 % of each move, the reading after a correction of the final entry
    // check needs only what the one before, carried through the move, lacks: it asks a looser
    // target than a reading on its own (the final target), in fewer samples, and the seeded
    // robots reach the entry within the final target (the mean 3-D error of a reading to it is
    // 0.92 of it; the check leaves at most one standard error). (A reading on its own there
    // also waits for the pooled scatter, and so reads past its target: no measure of the carry.)
    const double f = 0.3, floorMm = 0.4, floorDeg = 0.05;
    const double finalMm = std::max(RunParameters{}.sensing.targetStdErrMm, f * floorMm);
    double entryCarried = 0.0, entryAlone = 0.0;
    int carriedReads = 0, samplesCarried = 0, samplesAlone = 0;
    const int n = 40;
    for (unsigned seed = 1; seed <= n; ++seed) {
        ModelRobot a = noisyRobot(seed), b = noisyRobot(seed);
        const FloorRun carried = drive(a, withFloor(f, floorMm, floorDeg, 0.01));
        const FloorRun alone = drive(b, withFloor(f, floorMm, floorDeg, -1.0));
        ASSERT_EQ(carried.finished.status, RunStatus::Ok) << carried.finished.message;
        ASSERT_EQ(alone.finished.status, RunStatus::Ok) << alone.finished.message;
        entryCarried += carried.entryErrorMm;
        entryAlone += alone.entryErrorMm;
        samplesCarried += carried.samples;
        samplesAlone += alone.samples;
        for (const Read& r : carried.reads) {
            if (r.before != RequestKind::MoveStage || r.request.purpose != ReadPurpose::Final)
                continue;
            ++carriedReads;
            EXPECT_GT(r.request.targetStdErrMm, finalMm) << "seed " << seed;
        }
        for (const Read& r : alone.reads) {
            if (r.before == RequestKind::MoveStage && r.request.purpose == ReadPurpose::Final) {
                EXPECT_LE(r.request.targetStdErrMm, finalMm + 1e-12) << "seed " << seed;
            }
        }
    }
    EXPECT_GT(carriedReads, 0);
    EXPECT_LT(samplesCarried, samplesAlone);
    EXPECT_LT(entryCarried / n, finalMm)
        << "mean entry error " << entryCarried / n << " mm carried, " << entryAlone / n << " alone";
}

TEST(SensingFloor, AReadingAfterARotationAtTheEntryStartsFromTheTipBefore) {
    // sensing.carryRotations: after a rotation at the entry the tip is known from the reading
    // before it, to that reading's standard error and the most the rotation can move it, so the
    // reading asks its tip for less than a reading on its own (Hybrid's fine alignment:
    // finalFraction times fineStdErrMm) and its axis for as much; the runs take fewer samples and
    // reach the entry as closely (noise-limited: the mean over the seeded robots within a
    // third). The rotations in free space carry nothing.
    const double f = 0.3, floorMm = 0.4, floorDeg = 0.05;
    const SensingParameters s = RunParameters{}.sensing;
    const double alone1 = s.finalFraction * s.fineStdErrMm;
    double entryCarried = 0.0, entryAlone = 0.0;
    int samplesCarried = 0, samplesAlone = 0, relaxed = 0;
    const int n = 30;
    for (unsigned seed = 1; seed <= n; ++seed) {
        RunParameters on = withFloor(f, floorMm, floorDeg), off = on;
        off.sensing.carryRotations = 0;
        ModelRobot a = noisyRobot(seed), b = noisyRobot(seed);
        const FloorRun carried = drive(a, on);
        const FloorRun alone = drive(b, off);
        ASSERT_EQ(carried.finished.status, RunStatus::Ok) << carried.finished.message;
        ASSERT_EQ(alone.finished.status, RunStatus::Ok) << alone.finished.message;
        entryCarried += carried.entryErrorMm;
        entryAlone += alone.entryErrorMm;
        samplesCarried += carried.samples;
        samplesAlone += alone.samples;
        for (const Read& r : carried.reads) {
            if (r.before != RequestKind::Rotate) continue;
            EXPECT_LE(r.request.targetStdErrDeg, s.fineStdErrDeg + 1e-12) << "seed " << seed;
            if (r.phase == "coarse") {
                EXPECT_LE(r.request.targetStdErrMm, s.fineStdErrMm + 1e-12) << "seed " << seed;
            } else if (r.request.targetStdErrMm > alone1) {
                ++relaxed;
            }
        }
        for (const Read& r : alone.reads) {
            if (r.before == RequestKind::Rotate) {
                EXPECT_LE(r.request.targetStdErrMm,
                          (r.phase == "coarse" ? s.fineStdErrMm : alone1) + 1e-12)
                    << "seed " << seed;
            }
        }
    }
    EXPECT_GT(relaxed, n / 2)
        << "readings after a rotation at the entry that asked less of the tip";
    EXPECT_LT(samplesCarried, samplesAlone);
    EXPECT_LT(entryCarried, 1.35 * entryAlone)
        << "mean entry error " << entryCarried / n << " mm carried, " << entryAlone / n << " alone";
}

TEST(SensingFloor, TheApproachsCorrectionCarriesWithTheMoveTestedForAStall) {
    // A stage 4 % longer than known leaves the approach's 50 mm move about 2 mm short of the
    // entry. The reading after the correction starts from the one before carried through it,
    // asking its tip only what tells the move from a stall (looser than a reading on its own:
    // fineStdErrMm); without a known translation error it reads on its own.
    int tested = 0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
        for (double kappa : {0.01, -1.0}) {
            ModelRobot w = noisyRobot(seed);
            const FloorRun run = drive(w, withFloor(1.75, 0.1, 0.02, kappa), 1.04);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            EXPECT_LT(run.entryErrorMm, 0.5) << "seed " << seed << ", kappa " << kappa;
            for (const Read& r : run.reads) {
                if (r.before != RequestKind::MoveStage || r.phase != "approach") continue;
                const bool looser = stallTested(r);
                if (kappa < 0.0) {
                    EXPECT_FALSE(looser) << "seed " << seed;
                }
                if (looser) ++tested;
            }
        }
    }
    EXPECT_GT(tested, 5);
}

TEST(SensingFloor, AStallAfterTheApproachIsSeen) {
    // The stage 4 % longer than known takes the tip 1.6 mm past the entry 40 mm ahead. When the
    // stage then stalls (the approach's correction completes without moving), the reading after
    // the correction sees less than half the move along it and counts alone: the measured tip is
    // that reading's position (with the orientation of both), not a mean with the position the
    // correction was to reach (the stage moving, the test also meets such readings). The final
    // entry check's own small move carries without this test (docs/controller.md).
    int stalls = 0, moves = 0, missed = 0;
    for (unsigned seed = 1; seed <= 12; ++seed) {
        for (int stallAfter : {1, -1}) {
            ModelRobot w = noisyRobot(seed);
            w.positionRmsMm = 2.5;  // fob-2004's: the reading reads to what tells a stall
            const FloorRun run = drive(w, withFloor(1.75, 0.1, 0.02, 0.01), 1.04, stallAfter, 40.0);
            bool first = true;
            for (const Read& r : run.reads) {
                if (r.before != RequestKind::MoveStage || r.phase != "approach") continue;
                const bool tested = stallTested(r);
                const bool correction = !first;
                first = false;
                if (!correction || !tested) continue;
                const double apart = (r.tipAfterMm - r.freshTipMm).norm();
                if (stallAfter >= 0) {
                    ++stalls;
                    if (apart >= 0.25 * r.lastMoveMm) ++missed;
                } else {
                    ++moves;
                }
            }
        }
    }
    EXPECT_GT(stalls, 5);
    EXPECT_GT(moves, 5);
    // Half the move is 2.5 standard errors of the difference along it: one stall in about 160
    // passes unseen (one-sided), so at most one of these.
    EXPECT_LE(missed, 1) << "of " << stalls << " stalls";
}

TEST(SensingFloor, AStageThatDoesNotMoveAsCommandedStillEndsAtTheEntry) {
    // The stage moves 1.5 times what the controller knows while the run claims 1 %: a carried
    // position would put the tip a third of each move off where it is (17 mm after the 50 mm
    // approach). A reading after a move that disagrees with the carried position by more than
    // three standard errors of the difference counts alone, so the run still ends at the entry,
    // within the excursion bound; what stays unseen is at most about three standard errors of the
    // few samples read after the last small move.
    const double f = 0.3, floorMm = 0.4, floorDeg = 0.05;
    for (unsigned seed = 1; seed <= 4; ++seed) {
        ModelRobot a = noisyRobot(seed), b = noisyRobot(seed);
        const FloorRun carried = drive(a, withFloor(f, floorMm, floorDeg, 0.01), 1.5);
        const FloorRun alone = drive(b, withFloor(f, floorMm, floorDeg, -1.0), 1.5);
        ASSERT_EQ(alone.finished.status, RunStatus::Ok) << alone.finished.message;
        ASSERT_EQ(carried.finished.status, RunStatus::Ok) << carried.finished.message;
        ASSERT_GE(carried.entryErrorMm, 0.0);
        EXPECT_LT(carried.entryErrorMm, RunParameters{}.excursionBoundMm)
            << "seed " << seed << ": " << alone.entryErrorMm << " mm without carrying";
    }
}

TEST(SensingFloor, TheTranslationErrorIsValidated) {
    RunParameters p;
    EXPECT_EQ(p.sensing.moveErrorFraction, -1.0);
    EXPECT_TRUE(setParameter(p, "sensing.moveErrorFraction", 0.0));
    EXPECT_TRUE(setParameter(p, "sensing.moveErrorFraction", 1.0));
    EXPECT_EQ(p.sensing.carryRotations, 1);
    EXPECT_TRUE(setParameter(p, "sensing.carryRotations", 0.0));
    EXPECT_FALSE(setParameter(p, "sensing.carryRotations", 2.0));
    EXPECT_TRUE(setParameter(p, "sensing.approachFraction", 1.0));
    EXPECT_TRUE(setParameter(p, "sensing.approachFraction", 10.0));
    for (double bad : {0.99, 10.5}) {
        const Status st = setParameter(p, "sensing.approachFraction", bad);
        EXPECT_FALSE(st);
        EXPECT_NE(st.message().find("sensing.approachFraction"), std::string::npos) << st.message();
    }
    for (double bad : {-1.5, 1.01, std::nan("")}) {
        const Status s = setParameter(p, "sensing.moveErrorFraction", bad);
        EXPECT_FALSE(s);
        EXPECT_NE(s.message().find("sensing.moveErrorFraction"), std::string::npos) << s.message();
    }
}

TEST(SensingFloor, TheApproachAfterACoarseAlignmentAsksTheTipForLess) {
    // sensing.approachFraction: Hybrid's approach (after the coarse alignment in free space)
    // reads the tip after its move to approachFraction times fineStdErrMm; Virtual RCM's
    // approach, before its whole alignment at the entry, to fineStdErrMm. The final entry check
    // reads the tip that decides the entry: the runs reach it as closely (the mean over the
    // seeded robots within a third) in fewer samples.
    const SensingParameters s = RunParameters{}.sensing;
    EXPECT_EQ(s.approachFraction, 2.0);
    double entryLoose = 0.0, entryTight = 0.0;
    int samplesLoose = 0, samplesTight = 0;
    const int n = 20;
    for (unsigned seed = 1; seed <= n; ++seed) {
        for (WorkflowKind kind : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            for (double fraction : {2.0, 1.0}) {
                // Nothing carried: every reading after an approach move asks the phase's own.
                RunParameters p = withFloor(1.75, 0.1, 0.02, -1.0);
                p.workflow = kind;
                p.sensing.approachFraction = fraction;
                ModelRobot w = noisyRobot(seed);
                w.positionRmsMm = 1.5;  // the tip's readings dominate the time
                const FloorRun run = drive(w, p, 1.0, -1, 50.0);
                ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
                const double asked =
                    kind == WorkflowKind::Hybrid ? fraction * s.fineStdErrMm : s.fineStdErrMm;
                int approachReads = 0;
                for (const Read& r : run.reads) {
                    if (r.phase != "approach" || r.before != RequestKind::MoveStage) continue;
                    ++approachReads;
                    EXPECT_NEAR(r.request.targetStdErrMm, asked, 1e-12) << "seed " << seed;
                }
                EXPECT_GT(approachReads, 0) << "seed " << seed;
                if (kind != WorkflowKind::Hybrid) continue;
                (fraction > 1.0 ? entryLoose : entryTight) += run.entryErrorMm;
                (fraction > 1.0 ? samplesLoose : samplesTight) += run.samples;
            }
        }
    }
    EXPECT_LT(samplesLoose, samplesTight);
    EXPECT_LT(entryLoose, 1.35 * entryTight)
        << "mean entry error " << entryLoose / n << " mm loose, " << entryTight / n << " tight";
}

TEST(SensingFloor, OutOfRoomWithALooserTipReadsItAgainFirst) {
    // Hybrid's approach read to ten times fineStdErrMm with fob-2004's jitter leaves the fine
    // phase a tip whose two standard errors take the whole excursion bound. The run reads it to
    // fineStdErrMm at the same pose before it moves or gives up: every run ends at the entry,
    // the true tip within the bound after every motion there, and never "no safe rotation step"
    // (the sample cap was never what stopped that reading).
    const double fine = RunParameters{}.sensing.fineStdErrMm;
    int reread = 0;
    for (unsigned seed = 1; seed <= 12; ++seed) {
        RunParameters p = withFloor(1.75, 0.1, 0.02, 0.01);
        p.sensing.approachFraction = 10.0;
        ModelRobot w = noisyRobot(seed);
        w.positionRmsMm = 2.5;
        const FloorRun run = drive(w, p, 1.0, -1, 50.0);
        ASSERT_EQ(run.finished.status, RunStatus::Ok)
            << "seed " << seed << ": " << run.finished.message;
        EXPECT_LE(run.maxExcursionMm, p.excursionBoundMm) << "seed " << seed;
        for (size_t i = 1; i < run.reads.size(); ++i) {
            const Read& r = run.reads[i];
            if (r.phase == "fine" && !r.afterMotion &&
                run.reads[i - 1].reading.positionStdErrMm > 1.25 * fine &&
                r.request.targetStdErrMm <= fine + 1e-12)
                ++reread;
        }
    }
    EXPECT_GT(reread, 0) << "same-pose readings of a looser tip to fineStdErrMm";
}

TEST(SensingFloor, AMoveAcrossAFieldsChangeCarriesNothing) {
    // With a tracker field (trackerStaticErrorMm, trackerStaticLengthMm), a translation over
    // which the field changes the tip by more than the reading before knew it (min(sqrt 2,
    // 2 d / L) sigma_static: the approach's 50 mm) carries nothing, not even the orientation:
    // the workflow's tip and axis after it are that reading's own. Without a field the
    // free-space reading's tip and axis carry into it.
    for (unsigned seed = 1; seed <= 6; ++seed) {
        for (bool field : {true, false}) {
            RunParameters p = withFloor(1.75, 0.1, 0.02, 0.01);
            if (field) {
                p.trackerStaticErrorMm = 1.0;
                p.trackerStaticLengthMm = 40.0;
            }
            ModelRobot w = noisyRobot(seed);
            const FloorRun run = drive(w, p, 1.0, -1, 50.0);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            const auto first = std::find_if(run.reads.begin(), run.reads.end(), [](const Read& r) {
                return r.phase == "approach" && r.before == RequestKind::MoveStage;
            });
            ASSERT_NE(first, run.reads.end());
            ASSERT_GT(first->lastMoveMm, 40.0);
            const double apart = (first->tipAfterMm - first->freshTipMm).norm();
            const double turned = angleBetweenDeg(first->axisAfter, first->freshAxis);
            if (field) {
                EXPECT_LT(apart, 1e-9) << "seed " << seed;
                EXPECT_LT(turned, 1e-9) << "seed " << seed;
            } else {
                EXPECT_GT(apart, 1e-6) << "seed " << seed;
                EXPECT_GT(turned, 1e-9) << "seed " << seed;
            }
        }
    }
}

namespace {
constexpr double kNoTarget = 100.0;  // a request's standard error this large asks for nothing

// The tests below: the floor rule on, a 1 % translation error, a seeded robot with FOB-like
// tip jitter (1.5 mm), its entry 50 mm along the needle (drive's approachMm).
RunParameters jitteryParams(WorkflowKind kind) {
    RunParameters p = withFloor(1.75, 0.1, 0.02, 0.01);
    p.workflow = kind;
    return p;
}
ModelRobot jitteryRobot(unsigned seed) {
    ModelRobot w = noisyRobot(seed);
    w.positionRmsMm = 1.5;
    return w;
}
}  // namespace

TEST(SensingFloor, TheApproachSteersTheTipAndTheAlignmentReadsTheAxisFirst) {
    // The approach's readings ask the tip only: the axis adds up across its moves and is read to
    // fineStdErrDeg at the same pose once, when the alignment at the entry begins, before its
    // first rotation there (an axis-only reading), and only where the approach left it short.
    const SensingParameters s = RunParameters{}.sensing;
    int steered = 0;
    for (unsigned seed = 1; seed <= 8; ++seed) {
        for (WorkflowKind kind : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            const RunParameters p = jitteryParams(kind);
            ModelRobot w = jitteryRobot(seed);
            const FloorRun run = drive(w, p, 1.0, -1, 50.0);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            int approachReads = 0, axisOnly = 0;
            bool rotatedAtEntry = false;
            for (const Read& r : run.reads) {
                if (r.phase == "approach") {
                    ++approachReads;
                    EXPECT_GT(r.request.targetStdErrDeg, kNoTarget) << "seed " << seed;
                    EXPECT_LT(r.request.targetStdErrMm, kNoTarget) << "seed " << seed;
                    continue;
                }
                if (r.phase == "coarse" || rotatedAtEntry) continue;
                if (r.before == RequestKind::Rotate) {
                    rotatedAtEntry = true;
                    continue;
                }
                // (The strategy's own axis refinement before its last step is a final reading.)
                if (r.request.purpose == ReadPurpose::Entry &&
                    r.request.targetStdErrMm > kNoTarget && r.request.targetStdErrDeg < kNoTarget) {
                    ++axisOnly;
                    EXPECT_FALSE(r.afterMotion) << "seed " << seed << ": at the same pose";
                    // What the approach's samples lack of fineStdErrDeg: looser than it.
                    EXPECT_GE(r.request.targetStdErrDeg, s.fineStdErrDeg) << "seed " << seed;
                }
            }
            EXPECT_GT(approachReads, 0) << "seed " << seed;
            EXPECT_LE(axisOnly, 1) << "seed " << seed;
            steered += axisOnly;
        }
    }
    EXPECT_GT(steered, 0) << "axis-only readings before the first rotation at the entry";
}

TEST(SensingFloor, AStageThatStallsAtTheEntryIsNeverInsertedFarFromIt) {
    // Readings carried untested after moves at the entry (the final check's, the compensation
    // after the last step) may hide a stall below what a reading on its own resolves, never two
    // in a row; longer moves are tested for one. A stage that stops translating at any point of
    // the run (its moves complete unmoved) ends it before the insertion, or inserts with the
    // true tip within the excursion bound of the entry (before the test: 2.13 mm, a final
    // check's 2.1 mm move carried untested).
    int stopped = 0, inserted = 0;
    for (unsigned seed = 1; seed <= 4; ++seed) {
        for (WorkflowKind kind : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            for (int after = 1; after <= 12; ++after) {
                const RunParameters p = jitteryParams(kind);
                ModelRobot w = jitteryRobot(seed);
                const FloorRun run = drive(w, p, 1.0, after, 50.0);
                if (run.entryErrorMm < 0.0) {
                    ++stopped;
                    continue;
                }
                ++inserted;
                EXPECT_LE(run.entryErrorMm, p.excursionBoundMm)
                    << "seed " << seed << " " << workflowLabel(kind) << ", stalls after " << after
                    << " moves: " << toString(run.finished.status) << " " << run.finished.message;
            }
        }
    }
    EXPECT_GT(stopped, 0);
    EXPECT_GT(inserted, 0);
}

TEST(SensingFloor, TheFinalEntryCheckCorrectsWhatItsTipKnows) {
    // The final entry check moves the tip onto the entry once it is off by more than one of its
    // standard errors (its moves are carried: cheap to read): at the insertion the measured tip
    // is within max(entryToleranceMm, its standard error) of the entry, unless the check used
    // its two moves.
    const RunParameters defaults;
    for (unsigned seed = 1; seed <= 10; ++seed) {
        for (WorkflowKind kind : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            const RunParameters p = jitteryParams(kind);
            ModelRobot w = jitteryRobot(seed);
            const Plan plan = [&] {
                Plan q = planFor(w);
                q.entryMm += 50.0 * w.axisAt(0, 0);
                return q;
            }();
            const FloorRun run = drive(w, p, 1.0, -1, 50.0);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            const auto last = std::find_if(run.reads.rbegin(), run.reads.rend(), [](const Read& r) {
                return !r.afterInsertion && r.next == RequestKind::Insert;
            });
            ASSERT_NE(last, run.reads.rend());
            // The final check's moves: those after the alignment's last rotation.
            int moves = 0;
            for (auto it = run.reads.rbegin(); it != run.reads.rend(); ++it) {
                if (it->before == RequestKind::Rotate) break;
                if (it->before == RequestKind::MoveStage) ++moves;
            }
            const double off = (last->tipAfterMm - plan.entryMm).norm();
            if (moves < 2) {
                EXPECT_LE(off, std::max(defaults.entryToleranceMm, last->tipStdErrAfterMm) + 1e-9)
                    << "seed " << seed << " " << workflowLabel(kind);
            }
        }
    }
}

TEST(SensingFloor, TheFinalReadingsAfterTheCoarseAlignmentAskTheFinalFraction) {
    // sensing.finalFraction: after Hybrid's coarse alignment the fine alignment's readings and
    // the final entry check's ask the tip for finalFraction times fineStdErrMm (the final
    // readings' floor rule stopping there too); Virtual RCM's for fineStdErrMm. Nothing carried
    // (carryRotations 0, no translation error known), so every reading after a rotation or a
    // move at the entry asks exactly that.
    const SensingParameters s = RunParameters{}.sensing;
    EXPECT_EQ(s.finalFraction, 1.25);
    for (unsigned seed = 1; seed <= 6; ++seed) {
        for (WorkflowKind kind : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            RunParameters p = withFloor(1.75, 0.5, 0.02, -1.0);
            p.workflow = kind;
            p.sensing.carryRotations = 0;
            ModelRobot w = noisyRobot(seed);
            const FloorRun run = drive(w, p, 1.0, -1, 50.0);
            ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
            const double asked =
                (kind == WorkflowKind::Hybrid ? s.finalFraction : 1.0) * s.fineStdErrMm;
            int checked = 0;
            for (const Read& r : run.reads) {
                if (r.phase == "coarse" || r.phase == "approach" || r.afterInsertion ||
                    !r.afterMotion)
                    continue;
                ++checked;
                EXPECT_NEAR(r.request.targetStdErrMm, asked, 1e-12)
                    << "seed " << seed << " " << workflowLabel(kind) << " " << r.phase;
            }
            EXPECT_GT(checked, 0);
        }
    }
    RunParameters p;
    EXPECT_TRUE(setParameter(p, "sensing.finalFraction", 1.0));
    EXPECT_TRUE(setParameter(p, "sensing.finalFraction", 10.0));
    for (double bad : {0.99, 10.5}) {
        const Status st = setParameter(p, "sensing.finalFraction", bad);
        EXPECT_FALSE(st) << bad;
        EXPECT_NE(st.message().find("sensing.finalFraction"), std::string::npos) << st.message();
    }
}

TEST(SensingFloor, AFinalReadingOfTheTipAloneWaitsForThePooledScatter) {
    // Align/Move's single move is read with a final reading whose tip counts alone (the move is
    // long): it does not stop before the run's pooled scatter allows its targets, however low
    // its first samples' own standard error reads (the insertion is decided on it).
    const SensingParameters s = RunParameters{}.sensing;
    for (unsigned seed = 1; seed <= 6; ++seed) {
        RunParameters p = withFloor(1.75, 0.1, 0.02, 0.01);
        p.workflow = WorkflowKind::AlignMove;
        ModelRobot w = noisyRobot(seed);
        w.positionRmsMm = 2.5;
        const FloorRun run = drive(w, p, 1.0, -1, 50.0);
        ASSERT_EQ(run.finished.status, RunStatus::Ok) << run.finished.message;
        const auto single = std::find_if(run.reads.begin(), run.reads.end(), [](const Read& r) {
            return r.before == RequestKind::MoveStage && r.lastMoveMm > 20.0;
        });
        ASSERT_NE(single, run.reads.end());
        EXPECT_GT(single->request.minSamples, 4 * s.minSamples) << "seed " << seed;
        EXPECT_GE(single->reading.samplesUsed, single->request.minSamples);
    }
}
