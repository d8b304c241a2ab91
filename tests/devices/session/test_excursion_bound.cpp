// The excursion bound at the skin against ground truth (RunResult::maxExcursionFromRestMm: the
// true tip's distance, at the end of every motion of the Virtual RCM phases, from the point of
// the skin it rested on when the motion began, which is what the controller bounds; and
// RunResult::maxExcursionMm, the contract's X from the true entry, where the two coincide) on
// robots where the alpha lever changes with beta (large beta, tip off the fulcrum in every
// direction), with simulated and ideal calibrations and white and field trackers; the reason a
// run gives when no safe step exists; few samples per reading converging with smaller steps.
#include <gtest/gtest.h>

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/studies/Study.h"

using namespace vrcm;

namespace {

// The skewed robot (non-orthogonal scaled stage, rotated arm and sensor) with the rotation
// stage started at a large beta, the tip off the fulcrum sideways, and a plan `tiltDeg` off the
// start axis (entry 30 mm ahead of the tip), tilted about axis × (0, -1, 0): the alignment
// walks beta far enough for alpha's lever to change by more than the safety factor covers (a
// lever pooled over every beta, without the drift term, lets the true excursion reach 3.5 mm
// here).
Scenario largeBeta(double betaDeg, const std::string& preset, double tiltDeg = 40.0) {
    Scenario sc = loadScenario("skewed");
    sc.robot.rotationStage.startBetaDeg = betaDeg;
    sc.robot.rotationStage.startAlphaDeg = -10.0;
    sc.robot.needle.tipMm = Vector3d(7.0, -6.0, -42.0);
    sc.robot.needle.baseMm = Vector3d(-3.0, 4.0, 58.0);
    sc.tracker = trackerPreset(preset);
    SimulatedWorld world(sc, 1);
    const Vector3d tip = world.tipInTracker(), axis = world.axisInTracker();
    const Vector3d perp = axis.cross(Vector3d(0.0, -1.0, 0.0)).normalized();
    sc.plan.entryMm = tip + 30.0 * axis + Vector3d(4.0, -3.0, 2.0);
    sc.plan.targetMm = sc.plan.entryMm + 80.0 * (Eigen::AngleAxisd(degToRad(tiltDeg), perp) * axis);
    return sc;
}

// Runs seeds first .. first + count - 1 with simulated calibrations, each ending ok within the
// bound from rest; the worst excursion from rest over them.
double worstOverSeeds(const Scenario& sc, const RunParameters& p, unsigned long long first,
                      unsigned long long count) {
    double worst = 0.0;
    for (unsigned long long seed = first; seed < first + count; ++seed) {
        const RunResult r = runSimulated(sc, p, CalibrationMode::Simulate, seed).result;
        SCOPED_TRACE("seed " + std::to_string(seed) + ": " + toString(r.status) + " " + r.message);
        EXPECT_EQ(r.status, RunStatus::Ok);
        EXPECT_LE(r.maxExcursionFromRestMm, p.excursionBoundMm);
        worst = std::max(worst, r.maxExcursionFromRestMm);
    }
    return worst;
}

}  // namespace

TEST(ExcursionBound, HoldsOnLargeBetaRobotsForBothCalibrations) {
    int fine = 0;
    for (double beta : {-62.0, 58.0}) {
        for (const char* preset : {"fob-2004", "aurora-6dof", "polaris-vega-field"}) {
            const Scenario sc = largeBeta(beta, preset);
            for (CalibrationMode cal : {CalibrationMode::Simulate, CalibrationMode::Ideal}) {
                for (WorkflowKind w : {WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
                    for (const StrategyName& st : allStrategies()) {
                        RunParameters p;
                        p.workflow = w;
                        p.strategy = st;
                        const RunResult r = runSimulated(sc, p, cal, 3).result;
                        SCOPED_TRACE(std::string(preset) + " beta " + std::to_string(beta) + " " +
                                     toString(w) + " " + toString(st) +
                                     (cal == CalibrationMode::Ideal ? " ideal" : " simulate") +
                                     ": " + toString(r.status) + " " + r.message);
                        EXPECT_LE(r.maxExcursionFromRestMm, p.excursionBoundMm);
                        // The true tool and no field: the tip rests on the entry itself.
                        if (cal == CalibrationMode::Ideal && !sc.tracker.distortion) {
                            EXPECT_NEAR(r.maxExcursionMm, r.maxExcursionFromRestMm, 1e-9);
                        }
                        if (r.maxExcursionFromRestMm > 0.0) ++fine;
                    }
                }
            }
        }
    }
    // The runs did reach the skin (a bound kept by never rotating there would prove nothing).
    EXPECT_GE(fine, 60);
}

// A noise-free tracker: Virtual RCM's sweeps put the tip at the edge of the room on every step,
// and only the stage's execution error (0.5 % per move and axis) and the calibrated matrix's
// error move it past. The move to each sweep's start is allowed kStartSigmas times the stage
// calibration's bound on a move's miss; twice the along residual's sqrt 2 (the rule before,
// 0.3 % on an unlucky fit against 0.55 % true) let a 3-sigma miss take the tip 0.004 mm past
// the bound on a random robot (here a bound of 0.2 % or less takes some seeds past it). Many
// seeds, every one kept, and the runs did work at the edge (worst 1.99 mm).
TEST(ExcursionBound, HoldsWithANoiseFreeTrackerWhereOnlyTheStageErrs) {
    Scenario sc = largeBeta(58.0, "ideal");
    sc.robot.stage.executionError = 0.005;
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    EXPECT_GT(worstOverSeeds(sc, p, 1, 40), 0.9 * p.excursionBoundMm);
}

// No room at all: a static error of unknown extent (0.3 mm, no correlation length: two poses'
// errors independent) takes 2 sqrt(2) 0.3 = 0.85 mm of a 0.5 mm bound whatever the step. The
// run ends not-converged before any rotation at the skin and says why, with the numbers.
TEST(ExcursionBound, NoSafeStepEndsWithTheReason) {
    Scenario sc = largeBeta(40.0, "ideal");
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    p.excursionBoundMm = 0.5;
    p.trackerStaticErrorMm = 0.3;
    p.trackerStaticLengthMm = 0.0;
    const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, 1).result;
    EXPECT_EQ(r.status, RunStatus::NotConverged);
    EXPECT_NE(r.message.find("no safe rotation step exists"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("excursion bound 0.50 mm"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("tracker static error 0.30"), std::string::npos) << r.message;
    EXPECT_EQ(r.steps.rotation, 0);
    EXPECT_LE(r.maxExcursionFromRestMm, p.excursionBoundMm);
}

// A tracker with a static field (fob-2004-field: 2.54 mm RMS, far more than the bound) puts
// the tip's resting point off the entry, but a rotation at the skin suffers only the field's
// change over the step: Virtual RCM and Hybrid converge, and the excursion from the point the
// tip rests on stays within the bound. (The contract's X, from the true entry, includes the
// field's error at the entry, which no tracker-only controller can see: it may exceed the bound
// by about that error.)
TEST(ExcursionBound, AFieldTrackerConvergesWithinTheBound) {
    for (const char* name : {"table1-set1", "table1-set3"}) {
        Scenario sc = loadScenario(name);
        sc.tracker = trackerPreset("fob-2004-field");
        for (WorkflowKind w : {WorkflowKind::VirtualRcm, WorkflowKind::Hybrid}) {
            for (unsigned long long seed : {1ull, 2ull}) {
                RunParameters p;
                p.workflow = w;
                // The bound is what is checked here, not the step count: Virtual RCM/jacobian
                // takes 200-400 rotations on table1-set3 with this tracker (issue 10's open
                // rotation target), near the default cap of 400.
                p.maxRotationSteps = 2000;
                const RunResult r = runSimulated(sc, p, CalibrationMode::Simulate, seed).result;
                SCOPED_TRACE(std::string(name) + " " + toString(w) + " seed " +
                             std::to_string(seed) + ": " + toString(r.status) + " " + r.message);
                EXPECT_EQ(r.status, RunStatus::Ok);
                EXPECT_GT(r.maxExcursionFromRestMm, 0.0);
                EXPECT_LE(r.maxExcursionFromRestMm, p.excursionBoundMm);
            }
        }
    }
}

// Few samples per reading (FOB noise, 30 / 15): the reading's share of the margin leaves little
// room, so the run reads longer and rotates in smaller steps instead of giving up.
TEST(ExcursionBound, FewSamplesConvergeWithSmallerSteps) {
    const Scenario sc = loadScenario("default");
    int ok = 0, trials = 0, rotationsFew = 0, rotationsDefault = 0;
    for (unsigned long long seed = 1; seed <= 6; ++seed) {
        RunParameters p;
        p.workflow = WorkflowKind::VirtualRcm;
        const RunResult d = runSimulated(sc, p, CalibrationMode::Ideal, seed).result;
        p.sensing.samples = 30;
        p.sensing.fineSamples = 15;
        const RunResult r = runSimulated(sc, p, CalibrationMode::Ideal, seed).result;
        ++trials;
        SCOPED_TRACE("seed " + std::to_string(seed) + ": " + toString(r.status) + " " + r.message);
        // Ideal calibration, no field: the two true figures are the same.
        EXPECT_LE(r.maxExcursionMm, p.excursionBoundMm);
        EXPECT_NEAR(r.maxExcursionFromRestMm, r.maxExcursionMm, 1e-9);
        if (r.status == RunStatus::Ok && d.status == RunStatus::Ok) {
            ++ok;
            rotationsFew += r.steps.rotation;
            rotationsDefault += d.steps.rotation;
        }
    }
    EXPECT_EQ(ok, trials);
    EXPECT_GE(rotationsFew, rotationsDefault);
}

// The swept compensation (docs/controller.md, "Safety near the patient"): the tip put half the
// predicted displacement before the entry, so that each rotation sweeps it across, and the
// displacement predicted as a vector. On the large-beta robots, with the fob-2004 tracker and
// without noise, Virtual RCM/jacobian takes longer steps at the skin (fewer rotations over
// the same path) and the true excursion stays within the bound at every motion, as it does
// without the sweep.
TEST(ExcursionBound, SweptCompensationTakesLongerStepsWithinTheBound) {
    for (const char* preset : {"fob-2004", "ideal"}) {
        for (double beta : {-62.0, 58.0}) {
            const Scenario sc = largeBeta(beta, preset);
            RunParameters swept;
            swept.workflow = WorkflowKind::VirtualRcm;
            swept.strategy = StrategyName{"jacobian"};
            RunParameters plain = swept;
            plain.sweptCompensation = 0;
            ASSERT_EQ(swept.sweptCompensation, 1);  // the default
            const RunResult a = runSimulated(sc, swept, CalibrationMode::Simulate, 3).result;
            const RunResult b = runSimulated(sc, plain, CalibrationMode::Simulate, 3).result;
            SCOPED_TRACE(std::string(preset) + " beta " + std::to_string(beta) + ": swept " +
                         toString(a.status) + " " + std::to_string(a.steps.rotation) +
                         " rotations, plain " + toString(b.status) + " " +
                         std::to_string(b.steps.rotation));
            EXPECT_EQ(a.status, RunStatus::Ok) << a.message;
            EXPECT_EQ(b.status, RunStatus::Ok) << b.message;
            EXPECT_GT(a.maxExcursionFromRestMm, 0.0);
            EXPECT_LE(a.maxExcursionFromRestMm, swept.excursionBoundMm);
            EXPECT_LE(b.maxExcursionFromRestMm, plain.excursionBoundMm);
            // Longer steps: at most three quarters of the rotations.
            EXPECT_LT(a.steps.rotation, 0.75 * b.steps.rotation);
        }
    }
}

// A random robot (tests/golden/make_random_scenarios.py, index 5002: non-orthogonal scaled stage,
// start beta 30-60 deg, up to 80 deg misaligned) with the polaris-vega-field tracker, whose
// readings at the skin end after three samples: such a reading estimates its own standard error
// from 6 degrees of freedom, and one in 25 reads it below half the truth. The swept
// compensation puts the tip up to the bound minus three reading standard errors from the entry,
// so a reading that read low once put it there from a position 0.06 mm off (seed 9016 reached
// 2.011 mm from rest before the run's pooled scatter floored each reading,
// control/sensing/SampleScatter.h). Thirty seeds, the bound from rest at every motion.
TEST(ExcursionBound, HoldsWhenAFewSampleReadingReadsItsScatterLow) {
    const Scenario sc = loadScenario(std::string(VRCM_TEST_DIR) +
                                     "/devices/session/data/random-5002-polaris-vega-field.json");
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    p.strategy = StrategyName{"jacobian"};
    // The sweep did take the tip near the bound (a bound kept far away would prove nothing).
    EXPECT_GT(worstOverSeeds(sc, p, 9000, 30), 0.8 * p.excursionBoundMm);
}
