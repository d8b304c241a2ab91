// Calibration procedures against the simulator: noise-free recovery of the ground truth on the
// built-in and random geometries, noisy accuracy against the noise model over many seeds, and
// the procedures' behaviour at limits, with dropouts, latency and refused motions.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Dense>

#include "control/search/SearchSafety.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/CalibrationSimulated.h"

using namespace vrcm;

namespace {

Scenario noiseFree(Scenario s) {
    s.tracker.positionRmsMm = 0;
    s.tracker.orientationRmsDeg = 0;
    s.robot.stage.executionError = 0;
    s.robot.rotationStage.executionError = 0;
    return s;
}

// A random robot of the contract's kind: skewed scaled axes, arm and base anywhere, the needle
// off the fulcrum, the sensor on the holder on the base side of the tip.
Scenario randomGeometry(unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    auto vec = [&](double s) { return Vector3d(s * u(rng), s * u(rng), s * u(rng)); };
    auto rot = [&](double maxDeg) { return rotationFromAxisAngleDeg(vec(1) + Vector3d(1e-3, 0, 0), maxDeg * u(rng)); };
    Scenario s = loadScenario("default");
    s.name = "random";
    s.robot.baseToTracker = makePose(rot(180), vec(200));
    for (std::size_t i = 0; i < 3; ++i) {
        Vector3d a = Vector3d::Unit(static_cast<int>(i)) + vec(0.3);
        s.robot.stage.axes[i] = a.normalized();
    }
    s.robot.stage.scale = Vector3d::Ones() + vec(0.2);
    s.robot.stage.startMm = vec(50);
    s.robot.rcmToCarriage = makePose(rot(90), vec(150));
    s.robot.rotationStage.startAlphaDeg = 30 * u(rng);
    s.robot.rotationStage.startBetaDeg = 30 * u(rng);
    s.robot.rotationStage.scale = Eigen::Vector2d(1 + 0.1 * u(rng), 1 + 0.1 * u(rng));
    const Vector3d off = vec(10);
    s.robot.needle.tipMm = off + Vector3d(0, 0, -30 - 30 * std::abs(u(rng)));
    s.robot.needle.baseMm = s.robot.needle.tipMm + Vector3d(0, 0, 100);
    s.robot.sensorToRcm = makePose(rot(180), vec(30));
    return s;
}

}  // namespace

TEST(CalibrationProcedures, NoiseFreeRecoverTheTruthOnBuiltinAndRandomGeometries) {
    std::vector<Scenario> all;
    for (const std::string& n : builtinScenarioNames()) all.push_back(loadScenario(n));
    for (unsigned k = 1; k <= 10; ++k) all.push_back(randomGeometry(k));
    for (const Scenario& raw : all) {
        const Scenario s = noiseFree(raw);
        SimulatedWorld w(s);
        w.connectAndEnable();
        const JointValues start = w.joints();
        const CalibrationRun rep = runSimulatedCalibrations(w);
        ASSERT_TRUE(rep.ok()) << s.name << ": " << rep.status.message();
        const ToolCalibration truth = w.trueTool();
        EXPECT_LT((rep.pivot.fit.tipInSensorMm - truth.tipInSensorMm).norm(), 1e-6) << s.name;
        EXPECT_LT((rep.pivot.fit.pivotPointMm - w.divotPointMm()).norm(), 1e-6) << s.name;
        EXPECT_LT(angleBetweenDeg(rep.spin.fit.axisInSensor, truth.axisInSensor()), 1e-6) << s.name;
        EXPECT_LT((rep.stage.fit.matrix - w.stageMatrix()).norm(), 1e-6) << s.name;
        EXPECT_LT(rep.stage.fit.residualRmsMm, 1e-6) << s.name;
        // The controller's calibration: tip and axis true, base on the axis at the nominal length.
        const ToolCalibration& tool = rep.calibration.tool;
        EXPECT_LT((tool.tipInSensorMm - truth.tipInSensorMm).norm(), 1e-6);
        EXPECT_LT(angleBetweenDeg(tool.axisInSensor(), truth.axisInSensor()), 1e-6);
        EXPECT_NEAR((tool.tipInSensorMm - tool.baseInSensorMm).norm(), kNominalNeedleLengthMm, 1e-9);
        EXPECT_TRUE(rep.calibration.stage.matrix.isApprox(rep.stage.fit.matrix));
        // The stage is back where it started and the tool back on the holder.
        EXPECT_TRUE(rep.stage.returnedToStart);
        EXPECT_LT((w.joints().stageMm - start.stageMm).norm(), 1e-9) << s.name;
        EXPECT_FALSE(w.handHeld());
        EXPECT_GT(rep.simTimeS, 0.0);
    }
}

TEST(CalibrationProcedures, IdealCalibrationsAreTheGroundTruth) {
    SimulatedWorld w(loadScenario("skewed"));
    const CalibrationSet c = idealCalibrations(w);
    EXPECT_TRUE(c.stage.matrix.isApprox(w.stageMatrix()));
    EXPECT_LT((c.tool.tipInTracker(w.sensorToTracker()) - w.tipInTracker()).norm(), 1e-9);
    EXPECT_LT((c.tool.baseInTracker(w.sensorToTracker()) - w.baseInTracker()).norm(), 1e-9);
}

TEST(CalibrationProcedures, NoisyPivotMatchesTheNoiseModel) {
    // fob-2004 over 100 seeds. (1) Residuals: E|e|^2 = rms_pos^2 + (2/3) rms_rot^2 |tip|^2 (a
    // small isotropic rotation w moves the tip by w x tip); the fit and the 3-sigma trimming
    // lower it by a few percent at most. (2) The tip error against the reported first-order
    // standard error: mean of |err|^2 / se^2 is 1 (chi-square, 3 dof, 100 trials: sd 0.08),
    // about 7 % more because trimming the tails shrinks the residuals (measured over 2000 seeds:
    // 1.07); bound 4 sd.
    const Scenario s = loadScenario("table1-set1");
    const double rot = degToRad(s.tracker.orientationRmsDeg);
    double resRatio = 0, errRatio = 0;
    const int trials = 100;
    for (int t = 0; t < trials; ++t) {
        SimulatedWorld w(s, 1000 + static_cast<unsigned>(t));
        w.connectAndEnable();
        const PivotProcedureResult p = simulatePivotCalibration(w);
        ASSERT_TRUE(p.fit.ok()) << p.fit.status.message();
        const double tip = w.trueTool().tipInSensorMm.norm();
        const double expected = s.tracker.positionRmsMm * s.tracker.positionRmsMm + 2.0 / 3.0 * rot * rot * tip * tip;
        resRatio += p.fit.rmsErrorMm * p.fit.rmsErrorMm / expected;
        errRatio += (p.fit.tipInSensorMm - w.trueTool().tipInSensorMm).squaredNorm() /
                    (p.fit.tipStandardErrorMm * p.fit.tipStandardErrorMm);
    }
    EXPECT_NEAR(resRatio / trials, 0.98, 0.05);
    EXPECT_NEAR(errRatio / trials, 1.07, 0.33);
}

TEST(CalibrationProcedures, SweptPivotMeetsItsPredictedUncertaintyAndHalvesTheOldOne) {
    // The station's pivot (400 poses swept over a 20-45 deg cone and rolled about the shaft)
    // against the old one (200 poses uniform in a 30 deg ball), fob-2004, 100 seeds each.
    // (1) Prediction: the tip's first-order covariance for isotropic position noise of per-axis
    // variance s^2 is s^2 (sum_k (R_k - mean R)^T (R_k - mean R))^-1 (the tip block of the
    // normal matrix's inverse: its Schur complement), with s^2 = E|e|^2 / 3 from the noise model
    // (position rms^2 + (2/3) rot^2 |tip|^2, the rotation part treated as isotropic). Over the
    // trials, mean |err|^2 / predicted^2 is 1 (chi-square, 3 dof: sd 0.08 for 100 trials; bound
    // 0.3 leaves room for the rotation noise's anisotropy and the 3-sigma trimming). (2) The
    // predicted tip uncertainty is at most half the old procedure's, and so is the RMS error.
    const Scenario s = loadScenario("default");
    const double rot = degToRad(s.tracker.orientationRmsDeg);
    struct Stats {
        double chi = 0, err2 = 0, pred2 = 0;
    };
    auto run = [&](const CalibrationOptions& o, unsigned seed0) {
        Stats st;
        const int trials = 100;
        for (int t = 0; t < trials; ++t) {
            SimulatedWorld w(s, seed0 + static_cast<unsigned>(t));
            w.connectAndEnable();
            const PivotProcedureResult p = simulatePivotCalibration(w, o);
            EXPECT_TRUE(p.fit.ok()) << p.fit.status.message();
            const Vector3d truth = w.trueTool().tipInSensorMm;
            const double s2 = (s.tracker.positionRmsMm * s.tracker.positionRmsMm +
                               2.0 / 3.0 * rot * rot * truth.squaredNorm()) /
                              3.0;
            // The poses themselves are not returned; the same world re-seeded replays them.
            SimulatedWorld replay(s, seed0 + static_cast<unsigned>(t));
            replay.connectAndEnable();
            replay.beginHandHeldPivot(o.pivotMotion);
            const PoseCollection c = collectPoses(replay.tracker(), o.pivotPoses);
            Matrix3d mean = Matrix3d::Zero();
            for (const Pose& q : c.poses) mean += q.linear();
            mean /= static_cast<double>(c.poses.size());
            Matrix3d info = Matrix3d::Zero();
            for (const Pose& q : c.poses)
                info += (q.linear() - mean).transpose() * (q.linear() - mean);
            const double pred2 = s2 * info.inverse().trace();
            const double err2 = (p.fit.tipInSensorMm - truth).squaredNorm();
            st.chi += err2 / pred2 / trials;
            st.err2 += err2 / trials;
            st.pred2 += pred2 / trials;
        }
        return st;
    };
    CalibrationOptions old;
    old.pivotPoses = 200;
    old.pivotMotion = HandHeldPivotMotion{};
    const Stats now = run(CalibrationOptions{}, 4000), before = run(old, 4000);
    EXPECT_NEAR(now.chi, 1.0, 0.3);
    EXPECT_NEAR(before.chi, 1.0, 0.3);
    EXPECT_LT(std::sqrt(now.pred2), 0.5 * std::sqrt(before.pred2));
    EXPECT_LT(std::sqrt(now.err2), 0.5 * std::sqrt(before.err2));
}

TEST(CalibrationProcedures, NoisySpinMatchesItsReportedError) {
    // Axis error^2 / reported error^2: chi-square with 2 dof per trial, 60 trials: sd 0.13.
    const Scenario s = loadScenario("table1-set2");
    double ratio = 0;
    const int trials = 60;
    for (int t = 0; t < trials; ++t) {
        SimulatedWorld w(s, 2000 + static_cast<unsigned>(t));
        w.connectAndEnable();
        const PivotProcedureResult p = simulatePivotCalibration(w);
        ASSERT_TRUE(p.fit.ok()) << p.fit.status.message();
        const SpinProcedureResult sp = simulateSpinCalibration(w, p.fit.tipInSensorMm);
        ASSERT_TRUE(sp.fit.ok()) << sp.fit.status.message();
        const double e = angleBetweenDeg(sp.fit.axisInSensor, w.trueTool().axisInSensor());
        ratio += e * e / (sp.fit.errorDeg * sp.fit.errorDeg);
    }
    EXPECT_NEAR(ratio / trials, 1.0, 0.45);
}

TEST(CalibrationProcedures, TheStationsSpinHalvesTheHundredPoseOne) {
    // The spin's axis error is the final angle error's floor (docs/controller.md, "Why the
    // default is 1.75"). Its first-order standard error falls as 1/sqrt(poses): the station's
    // 400 poses report half the 100-pose error (the reported error is sigma-based, so its mean
    // ratio is sqrt(100/400) = 0.5 within a few per cent), and the true RMS axis error over 60
    // seeds (2 dof each: its square's relative sd is 0.13) is below 0.65 of the 100-pose one.
    const Scenario s = loadScenario("default");
    const CalibrationOptions station;
    CalibrationOptions hundred = station;
    hundred.spinPoses = 100;
    ASSERT_GE(station.spinPoses, 400);
    double reportedNow = 0, reportedBefore = 0, errNow = 0, errBefore = 0;
    const int trials = 60;
    for (int t = 0; t < trials; ++t) {
        for (const bool before : {true, false}) {
            SimulatedWorld w(s, 5000 + static_cast<unsigned>(t));
            w.connectAndEnable();
            const PivotProcedureResult p = simulatePivotCalibration(w);
            ASSERT_TRUE(p.fit.ok()) << p.fit.status.message();
            const SpinProcedureResult sp =
                simulateSpinCalibration(w, p.fit.tipInSensorMm, before ? hundred : station);
            ASSERT_TRUE(sp.fit.ok()) << sp.fit.status.message();
            const double e = angleBetweenDeg(sp.fit.axisInSensor, w.trueTool().axisInSensor());
            (before ? reportedBefore : reportedNow) += sp.fit.errorDeg / trials;
            (before ? errBefore : errNow) += e * e / trials;
        }
    }
    EXPECT_NEAR(reportedNow / reportedBefore, 0.5, 0.05);
    EXPECT_LT(std::sqrt(errNow), 0.65 * std::sqrt(errBefore));
}

TEST(CalibrationProcedures, NoisyStageMatchesTheLeastSquaresPrediction) {
    // Without execution errors every station's mean position has per-axis variance
    // v = sigma^2 / K (sigma = rms / sqrt(3), K samples); the per-move fit's error is
    // (Q^T Q)^-1 Q^T B eps per tracker axis (B the difference matrix of consecutive stations), so
    // E|dM|_F^2 = 3 v tr((Q^T Q)^-1 Q^T B B^T Q (Q^T Q)^-1) for the moves actually made. chi-square
    // with 9 dof per trial, 40 trials: sd 0.075. The across-the-moves residual meets its own
    // prediction v * acrossNoiseGain (12 moves: 18 components per trial, sd of the mean ratio
    // 0.04).
    Scenario s = loadScenario("skewed");
    s.robot.stage.executionError = 0;
    const StageProcedureOptions opt;
    double ratio = 0, across = 0;
    const int trials = 40;
    for (int t = 0; t < trials; ++t) {
        SimulatedWorld w(s, 3000 + static_cast<unsigned>(t));
        w.connectAndEnable();
        const StageProcedureResult r = simulateStageCalibration(w);
        ASSERT_TRUE(r.fit.ok()) << r.fit.status.message();
        const int K = static_cast<int>(r.moves.size());
        ASSERT_EQ(K, 12);
        Eigen::MatrixXd Q(K, 3), B = Eigen::MatrixXd::Zero(K, K + 1);
        for (int k = 0; k < K; ++k) {
            Q.row(k) = r.moves[static_cast<std::size_t>(k)].commandedMm.transpose();
            B(k, k) = -1;
            B(k, k + 1) = 1;
        }
        const Eigen::Matrix3d N = (Q.transpose() * Q).inverse();
        const double v =
            s.tracker.positionRmsMm * s.tracker.positionRmsMm / 3.0 / opt.samplesPerStation;
        const double pred = 3 * v * (N * Q.transpose() * B * B.transpose() * Q * N).trace();
        ratio += (r.fit.matrix - w.stageMatrix()).squaredNorm() / pred / trials;
        across += r.fit.acrossResidualRmsMm * r.fit.acrossResidualRmsMm /
                  (v * r.fit.acrossNoiseGain) / trials;
    }
    EXPECT_NEAR(ratio, 1.0, 0.35);
    EXPECT_NEAR(across, 1.0, 0.2);
}

TEST(CalibrationProcedures, PerMoveStageFitIsUnbiasedUnderAccumulatingExecutionError) {
    // A noise-free tracker and 2 % open-loop execution error per move and axis: every station
    // carries the errors of all the moves before it. The per-move fit sees each move's own error
    // only, along its own axis: the directions are exact and each axis's scale is off by the mean
    // of its moves' errors, e_i ~ N(0, sigma_e^2 / 4) (4 moves of equal length per axis), so
    // (scale error)^2 / (sigma_e^2 / 4) is chi-square with 1 dof (3 axes x 100 trials: sd of the
    // mean 0.08) and the mean scale error is 0 within 4 standard errors. The station fit of the
    // same measurements (calibrateStageAxes, the procedure before issue 10) regresses the
    // stations on the commanded offsets, whose true values drifted: its errors exceed that model.
    Scenario s = noiseFree(loadScenario("skewed"));
    const double sigmaE = 0.02;
    s.robot.stage.executionError = sigmaE;
    const int trials = 100;
    double chiMoves = 0, chiStations = 0, meanErr = 0, maxDirMoves = 0;
    for (int t = 0; t < trials; ++t) {
        SimulatedWorld w(s, 7000 + static_cast<unsigned>(t));
        w.connectAndEnable();
        const StageProcedureResult r = simulateStageCalibration(w);
        ASSERT_TRUE(r.fit.ok()) << r.fit.status.message();
        const StageAxisCalibrationResult old = calibrateStageAxes(r.stations);
        ASSERT_TRUE(old.ok()) << old.status.message();
        const Matrix3d M = w.stageMatrix();
        for (int i = 0; i < 3; ++i) {
            const double e = r.fit.scale[i] / M.col(i).norm() - 1.0;
            const double eOld = old.scale[i] / M.col(i).norm() - 1.0;
            chiMoves += e * e / (sigmaE * sigmaE / 4.0) / (3.0 * trials);
            chiStations += eOld * eOld / (sigmaE * sigmaE / 4.0) / (3.0 * trials);
            meanErr += e / (3.0 * trials);
            maxDirMoves = std::max(maxDirMoves, angleBetweenDeg(r.fit.matrix.col(i), M.col(i)));
        }
    }
    EXPECT_LT(maxDirMoves, 1e-5);
    EXPECT_NEAR(chiMoves, 1.0, 0.35);
    EXPECT_LT(std::abs(meanErr), 4.0 * sigmaE / 2.0 / std::sqrt(3.0 * trials));
    EXPECT_GT(chiStations, 1.5) << "the station fit's errors within the per-move model";
}

TEST(CalibrationProcedures, StageMeasuresItsExecutionErrorAndBoundsALaterMovesMiss) {
    // The per-move fit's along residuals, net of the jitter's share and of the fit's own degrees
    // of freedom, estimate the execution error e: with a noise-free tracker E e^2 is exact (9
    // degrees per trial, 100 trials: sd of the mean ratio 0.05). Its upper bound (one-sided
    // 95 %) covers the true e in most trials, noise-free and under aurora-6dof's jitter (the
    // binomial sd of 100 trials is 2.2 %). A later 3 mm move in a random direction, commanded
    // through the fitted matrix and executed with a fresh error, misses by
    // |M diag(1 + e) dq - M^ dq|: the estimate moveErrorFraction (the worst direction's) is at
    // least the misses' RMS, and kStartSigmas times the bound covers all but a few of them
    // (measured: none of 2000 in each case; the rule before, twice sqrt 2 times the along
    // residual's RMS, let 4.8-5.7 % of them past).
    std::mt19937_64 rng(77);
    std::normal_distribution<double> g(0, 1);
    for (const char* preset : {"ideal", "aurora-6dof"}) {
        for (double e : {0.005, 0.02}) {
            Scenario s = loadScenario("skewed");
            s.tracker = trackerPreset(preset);
            s.robot.stage.executionError = e;
            const bool exact = std::string(preset) == "ideal";
            const int trials = 100;
            int covered = 0, misses = 0, beyond = 0;
            double ratio = 0.0, miss2 = 0.0, estimate = 0.0;
            for (int t = 0; t < trials; ++t) {
                SimulatedWorld w(s, 9000 + static_cast<unsigned>(t));
                w.connectAndEnable();
                const StageProcedureResult r = simulateStageCalibration(w);
                ASSERT_TRUE(r.fit.ok()) << r.fit.status.message();
                ASSERT_GE(r.fit.executionError, 0.0);
                ASSERT_GE(r.fit.executionErrorUpper, r.fit.executionError);
                ASSERT_GE(r.fit.moveErrorBound, r.fit.moveErrorFraction);
                ratio += r.fit.executionError * r.fit.executionError / (e * e) / trials;
                if (r.fit.executionErrorUpper >= e) ++covered;
                estimate += r.fit.moveErrorFraction / trials;
                const Matrix3d M = w.stageMatrix();
                for (int k = 0; k < 20; ++k) {
                    const Vector3d want = 3.0 * Vector3d(g(rng), g(rng), g(rng)).normalized();
                    const Vector3d dq = r.fit.matrix.inverse() * want;
                    const Vector3d exec(1 + e * g(rng), 1 + e * g(rng), 1 + e * g(rng));
                    const double miss = (M * exec.cwiseProduct(dq) - want).norm() / want.norm();
                    miss2 += miss * miss;
                    ++misses;
                    if (miss > ExcursionEstimator::kStartSigmas * r.fit.moveErrorBound) ++beyond;
                }
            }
            SCOPED_TRACE(std::string(preset) + " e " + std::to_string(e));
            if (exact) {
                EXPECT_NEAR(ratio, 1.0, 0.2);
            }
            EXPECT_GE(covered, 90);
            EXPECT_GE(estimate, std::sqrt(miss2 / misses));
            EXPECT_LE(beyond, misses / 500);
        }
    }
}

TEST(CalibrationProcedures, StageWarnsUnderDistortionNotUnderJitterOrExecutionError) {
    // The stage's residual across its moves: a plain preset (white jitter) with execution errors
    // stays within the jitter's share; a field preset's or a metal source's straight moves read
    // as bent ones and warn. 20 seeds each.
    auto warnings = [](Scenario s) {
        int warned = 0;
        for (unsigned t = 0; t < 20; ++t) {
            SimulatedWorld w(s, 9000 + t);
            w.connectAndEnable();
            const StageProcedureResult r = simulateStageCalibration(w);
            EXPECT_TRUE(r.fit.ok()) << r.fit.status.message();
            if (r.residuals.warned()) ++warned;
        }
        return warned;
    };
    for (const char* preset : {"fob-2004", "aurora-6dof", "polaris-vega"}) {
        Scenario s = loadScenario("table1-set1");  // execution error 0.005
        s.tracker = trackerPreset(preset);
        s.robot.stage.executionError = 0.02;
        EXPECT_LE(warnings(s), 1) << preset;
    }
    Scenario metal = loadScenario("table1-set1");
    metal.tracker = trackerPreset("aurora-6dof");
    MetalSpec
        m;  // 1 mm at 100 mm, 80 mm beside where the sensor starts (the pattern reaches 40 mm)
    m.positionMm = SimulatedWorld(metal).sensorToTracker().translation() + Vector3d(80, 0, 0);
    metal.tracker.metal = m;
    EXPECT_GE(warnings(metal), 18);
}

TEST(CalibrationProcedures, PivotWithoutPivotingIsRefused) {
    SimulatedWorld w(loadScenario("table1-set1"));
    w.connectAndEnable();
    // The tool stays on the robot: the sensor does not rotate.
    const PivotProcedureResult p = runPivotCalibration(w.tracker(), 100);
    EXPECT_FALSE(p.fit.ok());
    EXPECT_NE(p.fit.status.message().find("not enough rotation"), std::string::npos)
        << p.fit.status.message();
}

TEST(CalibrationProcedures, DropoutsAreSkippedNotUsed) {
    Scenario s = noiseFree(loadScenario("table1-set3"));
    s.tracker.dropoutProbability = 0.3;
    SimulatedWorld w(s);
    w.connectAndEnable();
    const CalibrationRun rep = runSimulatedCalibrations(w);
    ASSERT_TRUE(rep.ok()) << rep.status.message();
    EXPECT_GT(rep.pivot.samplesSkipped, 30);
    EXPECT_EQ(rep.pivot.fit.posesUsed, CalibrationOptions{}.pivotPoses);
    EXPECT_LT((rep.pivot.fit.tipInSensorMm - w.trueTool().tipInSensorMm).norm(), 1e-6);
    EXPECT_LT((rep.stage.fit.matrix - w.stageMatrix()).norm(), 1e-6);
}

TEST(CalibrationProcedures, StageUsesOnlySamplesAcquiredAfterEachMotion) {
    // With 80 ms latency, samples delivered right after a motion show the old position; using
    // them would bias M. The fit is exact, so none was used.
    Scenario s = noiseFree(loadScenario("table1-set1"));
    s.tracker.latencyMs = 80;
    SimulatedWorld w(s);
    w.connectAndEnable();
    const StageProcedureResult r = simulateStageCalibration(w);
    ASSERT_TRUE(r.fit.ok()) << r.fit.status.message();
    EXPECT_LT((r.fit.matrix - w.stageMatrix()).norm(), 1e-6);
}

TEST(CalibrationProcedures, TrackerLostEndsTheCollectionWithAReason) {
    SimulatedWorld w(loadScenario("table1-set1"));
    const PivotProcedureResult p = runPivotCalibration(w.tracker(), 50);  // never connected
    EXPECT_FALSE(p.fit.ok());
    EXPECT_NE(p.fit.status.message().find("no tracker sample"), std::string::npos)
        << p.fit.status.message();
    Scenario s = loadScenario("table1-set1");
    s.tracker.dropoutProbability = 1.0;
    SimulatedWorld blind(s);
    blind.connectAndEnable();
    const PivotProcedureResult q = runPivotCalibration(blind.tracker(), 50);
    EXPECT_FALSE(q.fit.ok());
    EXPECT_NE(q.fit.status.message().find("tool not seen"), std::string::npos)
        << q.fit.status.message();
}

TEST(CalibrationProcedures, StageRefusedWhenTheRobotIsNotEnabled) {
    SimulatedWorld w(loadScenario("table1-set1"));
    (void)w.tracker().request(DeviceRequest::Connect);
    (void)w.robot().request(DeviceRequest::Connect);
    const StageProcedureResult r = simulateStageCalibration(w);
    EXPECT_FALSE(r.fit.ok());
    EXPECT_NE(r.fit.status.message().find("not enabled"), std::string::npos)
        << r.fit.status.message();
    EXPECT_EQ(r.fit.status.kind(), ErrorKind::Refused);  // retry once the robot is enabled
    EXPECT_EQ(r.motions, 0);
}

TEST(CalibrationProcedures, StageRespectsLimitsAndReturnsToItsStart) {
    // Start 5 mm below the upper limit of axis 1 and 2 mm above the lower limit of axis 3:
    // +x is retried at 20, 10 and 5 mm; -z cannot be done at 2 mm or more and is dropped.
    Scenario s = noiseFree(loadScenario("default"));
    s.robot.stage.startMm = Vector3d(145, 0, -148);
    SimulatedWorld w(s);
    w.connectAndEnable();
    const StageProcedureResult r = simulateStageCalibration(w);
    ASSERT_TRUE(r.fit.ok()) << r.fit.status.message();
    EXPECT_LT((r.fit.matrix - w.stageMatrix()).norm(), 1e-6);
    bool plusX5 = false, minusZ = false;
    for (const StageStation& st : r.stations) {
        if (std::abs(st.commandedMm.x() - 5.0) < 1e-12) plusX5 = true;
        if (st.commandedMm.z() < 0) minusZ = true;
    }
    EXPECT_TRUE(plusX5);
    EXPECT_FALSE(minusZ);
    EXPECT_TRUE(r.returnedToStart);
    EXPECT_LT((w.joints().stageMm - s.robot.stage.startMm).norm(), 1e-12);
}

TEST(CalibrationProcedures, StageBlockedEverywhereIsRankDeficientAndStillReturns) {
    Scenario s = noiseFree(loadScenario("default"));
    for (Range& l : s.robot.stage.limitsMm) l = Range{-1, 1};
    SimulatedWorld w(s);
    w.connectAndEnable();
    const StageProcedureResult r = simulateStageCalibration(w);
    EXPECT_FALSE(r.fit.ok());
    EXPECT_NE(r.fit.status.message().find("too few stage moves"), std::string::npos)
        << r.fit.status.message();
    EXPECT_TRUE(r.returnedToStart);
    EXPECT_EQ(w.joints().stageMm, Vector3d::Zero());
}
