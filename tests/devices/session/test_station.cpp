// The station builder: the one assembly of a run. On the simulator it is exactly the hand-made
// assembly (world, calibrations, session); each calibration source; a refused calibration
// gives the calibration-failed result; devices that offer no truth are used without it, and
// refused where it is needed.
#include <gtest/gtest.h>

#include <cmath>

#include <atomic>
#include <cstdio>
#include <fstream>

#include "devices/DeviceFactory.h"
#include "devices/ForwardingDevices.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/Station.h"
#include "devices/sim/CalibrationSimulated.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/studies/Study.h"
#include "tests/devices/plain_transport.h"

using namespace vrcm;

namespace {

std::unique_ptr<DeviceSet> simDevices(const Scenario& sc, std::optional<unsigned long long> seed) {
    DeviceContext c;
    c.scenario = sc;
    c.seed = seed;
    return makeDevices("sim", "sim", c).value();
}

Plan planOf(const Scenario& s) {
    Plan p;
    p.entryMm = s.plan.entryMm;
    p.targetMm = s.plan.targetMm;
    return p;
}

void expectSameRun(const RunResult& a, const RunResult& b) {
    EXPECT_EQ(a.status, b.status) << a.message << " / " << b.message;
    EXPECT_EQ(a.message, b.message);
    EXPECT_EQ(a.converged, b.converged);
    EXPECT_EQ(a.steps.rotation, b.steps.rotation);
    EXPECT_EQ(a.steps.translation, b.steps.translation);
    EXPECT_EQ(a.steps.insertion, b.steps.insertion);
    EXPECT_EQ(a.steps.samples, b.steps.samples);
    EXPECT_EQ(a.haveTruth, b.haveTruth);
    EXPECT_EQ(a.initialAngleErrorDeg, b.initialAngleErrorDeg);
    EXPECT_EQ(a.initialTargetDisplacementMm, b.initialTargetDisplacementMm);
    EXPECT_EQ(a.finalAngleErrorDeg, b.finalAngleErrorDeg);
    EXPECT_EQ(a.finalEntryErrorMm, b.finalEntryErrorMm);
    EXPECT_EQ(a.finalTargetDisplacementMm, b.finalTargetDisplacementMm);
    EXPECT_EQ(a.simTimeS, b.simTimeS);
}

class CountingRobot : public RobotWrapper {
  public:
    using RobotWrapper::RobotWrapper;
    MotionResult moveStage(const Vector3d& dq) override {
        ++motions;
        return RobotWrapper::moveStage(dq);
    }
    MotionResult rotate(double a, double b) override {
        ++motions;
        return RobotWrapper::rotate(a, b);
    }
    MotionResult insert(double d) override {
        ++motions;
        return RobotWrapper::insert(d);
    }
    std::atomic<int> motions{0};
};

std::string tempPath(const char* name) {
    return (std::string(VRCM_BINARY_DIR) + "/test-station-" + name);
}

}  // namespace

TEST(Station, OnTheSimulatorItIsTheHandMadeAssembly) {
    for (const char* name : {"table1-set1", "skewed"}) {
        const Scenario sc = loadScenario(name);
        for (CalibrationSource::Kind kind : {CalibrationSource::Kind::Simulate, CalibrationSource::Kind::Ideal}) {
            RunParameters p;
            p.workflow = WorkflowKind::Hybrid;
            // By hand: the world, its calibrations, the session.
            SimulatedWorld world(sc, 3);
            world.connectAndEnable();
            CalibrationSet cal;
            double calTime = 0.0;
            CalibrationReport report;
            if (kind == CalibrationSource::Kind::Simulate) {
                const CalibrationRun rep = runSimulatedCalibrations(world);
                ASSERT_TRUE(rep.ok()) << rep.status.message();
                cal = rep.calibration;
                calTime = rep.simTimeS;
                report.procedures = rep;
            } else {
                cal = idealCalibrations(world);
            }
            report.calibration = cal;
            // The parameters as the station resolves them from the calibrations and the model.
            const RunParameters used = resolveRunParameters(p, report, &sc.tracker);
            RunSession byHand(world.tracker(), world.robot(), planOf(sc), cal.tool, cal.stage, used,
                              &world, &world.clock(), sc.name);
            const RunResult expected = byHand.run();

            std::unique_ptr<DeviceSet> devices = simDevices(sc, 3);
            StationSetup setup = StationSetup::forScenario(sc, p);
            setup.calibration.kind = kind;
            setup.seed = 3;
            Result<StationRun> run = runStation(*devices, setup);
            ASSERT_TRUE(run) << run.message();
            expectSameRun(run->result, expected);
            EXPECT_EQ(run->calibration.simTimeS, calTime);
            EXPECT_EQ(run->calibration.calibration.stage.matrix, cal.stage.matrix);
            EXPECT_EQ(run->calibration.procedures.has_value(), kind == CalibrationSource::Kind::Simulate);
            EXPECT_EQ(run->result.scenario, sc.name);
        }
    }
}

// Where the time went (RunResult::time): on the simulator every motion takes robot.step_time_s,
// the readings take the rest (nothing else waits), the reading after the insertion is the
// safety check's minSamples, and the parts sum to the run's simulated time.
TEST(Station, TheTimeBreakdownAccountsForEverySecond) {
    for (const char* name : {"default", "table1-set2"}) {
        const Scenario sc = loadScenario(name);
        for (WorkflowKind wk : {WorkflowKind::Hybrid, WorkflowKind::VirtualRcm}) {
            RunParameters p;
            p.workflow = wk;
            std::unique_ptr<DeviceSet> devices = simDevices(sc, 5);
            StationSetup setup = StationSetup::forScenario(sc, p);
            setup.seed = 5;
            Result<StationRun> run = runStation(*devices, setup);
            ASSERT_TRUE(run) << run.message();
            const RunResult& r = run->result;
            ASSERT_EQ(r.status, RunStatus::Ok) << r.message;
            const TimeBreakdown& t = r.time;
            const double step = sc.robot.stepTimeS;
            EXPECT_NEAR(t.rotationS, r.steps.rotation * step, 1e-9);
            EXPECT_NEAR(t.translationS, r.steps.translation * step, 1e-9);
            EXPECT_NEAR(t.insertionS, r.steps.insertion * step, 1e-9);
            EXPECT_NEAR(t.otherS, 0.0, 1e-9);
            EXPECT_NEAR(t.readingTotalS() + t.motionTotalS() + t.otherS, r.simTimeS, 1e-9);
            int readings = 0, samples = 0;
            for (int k = 0; k < kReadPurposes; ++k) {
                readings += t.readings[k];
                samples += t.samples[k];
                // A sample every 1/rate_hz, the first at the request: a reading of n takes
                // at least (n - 1) / rate_hz.
                EXPECT_GE(t.readingS[k] + 1e-9, (t.samples[k] - t.readings[k]) / sc.tracker.rateHz)
                    << k;
            }
            EXPECT_EQ(readings, r.steps.readings);
            EXPECT_LE(samples, r.steps.samples);
            const int check = static_cast<int>(ReadPurpose::Check);
            // One check after the insertion (a depth correction's own reading is a final one).
            EXPECT_EQ(t.readings[check], 1);
            EXPECT_EQ(t.samples[check], p.sensing.minSamples);
            EXPECT_GT(t.readings[static_cast<int>(ReadPurpose::Final)], 0);
            EXPECT_EQ(t.readings[static_cast<int>(ReadPurpose::Search)] > 0,
                      wk == WorkflowKind::Hybrid);
        }
    }
}

// The "from the devices" parameters resolve from the run's own calibrations: the floor from the
// pivot's tip and the spin's axis standard errors, a translation's relative error and its bound
// from the stage calibration's moves; without procedures (ideal) the floor is 0 and the
// translation error and its bound the stated 5 %. Values asked for stay as asked.
TEST(Station, TheRunsSensingParametersComeFromItsCalibrations) {
    const Scenario sc = loadScenario("default");
    SimulatedWorld world(sc, 2);
    world.connectAndEnable();
    const CalibrationRun rep = runSimulatedCalibrations(world);
    ASSERT_TRUE(rep.ok()) << rep.status.message();
    CalibrationReport report;
    report.procedures = rep;
    report.calibration = rep.calibration;
    const RunParameters used = resolveRunParameters(RunParameters{}, report, &sc.tracker);
    EXPECT_DOUBLE_EQ(used.sensing.floorMm, rep.pivot.fit.tipStandardErrorMm);
    EXPECT_DOUBLE_EQ(used.sensing.floorDeg, rep.spin.fit.errorDeg);
    ASSERT_GT(rep.stage.fit.moves, 0);
    EXPECT_GT(rep.stage.fit.alongRelativeRms, 0.0);
    EXPECT_DOUBLE_EQ(used.sensing.moveErrorFraction, rep.stage.fit.moveErrorFraction);
    EXPECT_DOUBLE_EQ(used.moveErrorBound, rep.stage.fit.moveErrorBound);
    // A few per cent at most for this stage (no execution error, fob-2004's jitter), the bound
    // above the estimate.
    EXPECT_GT(used.sensing.moveErrorFraction, 0.0);
    EXPECT_LT(used.sensing.moveErrorFraction, 0.05);
    EXPECT_GT(used.moveErrorBound, used.sensing.moveErrorFraction);

    CalibrationReport ideal;
    ideal.calibration = idealCalibrations(world);
    const RunParameters fromIdeal = resolveRunParameters(RunParameters{}, ideal, &sc.tracker);
    EXPECT_EQ(fromIdeal.sensing.floorMm, 0.0);
    EXPECT_EQ(fromIdeal.sensing.moveErrorFraction, 0.05);
    EXPECT_EQ(fromIdeal.moveErrorBound, 0.05);

    RunParameters asked;
    asked.sensing.moveErrorFraction = 0.2;
    asked.moveErrorBound = 0.3;
    const RunParameters kept = resolveRunParameters(asked, report, &sc.tracker);
    EXPECT_EQ(kept.sensing.moveErrorFraction, 0.2);
    EXPECT_EQ(kept.moveErrorBound, 0.3);
}

// A tracker field's floor (2.5 mm, 0.5 deg) times sensing.floorFraction 0.3 is 0.76 mm: a final
// tip read only to that leaves two standard errors of 1.5 mm against the 2 mm bound the insertion
// is decided on (Align/Move's single move on table1-set2 then ended not-converged in 1 of 20
// seeds). The final targets stop at the entry's (fineStdErrMm, fineStdErrDeg).
TEST(Station, AFieldTrackersFloorLeavesTheInsertionItsBound) {
    Scenario sc = loadScenario("table1-set2");
    sc.tracker = trackerPreset("fob-2004-field");
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.strategy = StrategyName{"fixed"};
    for (unsigned long long seed = 1; seed <= 20; ++seed) {
        const RunResult r = runSimulated(sc, p, CalibrationMode::Simulate, seed).result;
        EXPECT_EQ(r.status, RunStatus::Ok) << "seed " << seed << ": " << r.message;
    }
}

TEST(Station, ARefusedCalibrationGivesTheCalibrationFailedResult) {
    const Scenario sc = loadScenario("table1-set2");
    std::unique_ptr<DeviceSet> devices = simDevices(sc, 1);
    StationSetup setup = StationSetup::forScenario(sc, RunParameters{});
    setup.calibrationOptions.autoThresholds = false;
    setup.calibrationOptions.pivot.maxRmsErrorMm = 1e-6;  // no tracker is that good
    Result<PreparedRun> prepared = prepareRun(*devices, setup);
    ASSERT_TRUE(prepared) << prepared.message();
    EXPECT_EQ(prepared->session(), nullptr);
    const CalibrationReport& rep = prepared->calibration();
    ASSERT_FALSE(rep.ok());
    EXPECT_EQ(rep.status.kind(), ErrorKind::Refused);
    EXPECT_EQ(rep.status.message().rfind("pivot calibration refused: ", 0), 0u) << rep.status.message();
    ASSERT_TRUE(rep.procedures);
    EXPECT_FALSE(rep.procedures->pivot.fit.ok());
    const RunResult r = prepared->run();
    EXPECT_EQ(r.status, RunStatus::CalibrationFailed);
    EXPECT_EQ(r.message, rep.status.message());
    EXPECT_EQ(r.scenario, sc.name);
    // The untouched needle, from the truth: as it stands at the scenario's start.
    SimulatedWorld fresh(sc, 1);
    ASSERT_TRUE(r.haveTruth);
    EXPECT_EQ(r.initialAngleErrorDeg, angleErrorDeg(fresh.axisInTracker(), planOf(sc)));
    EXPECT_EQ(r.finalAngleErrorDeg, r.initialAngleErrorDeg);
    EXPECT_EQ(r.finalEntryErrorMm, (fresh.tipInTracker() - sc.plan.entryMm).norm());
    EXPECT_EQ(r.finalTargetDisplacementMm, (fresh.tipInTracker() - sc.plan.targetMm).norm());
    EXPECT_EQ(r.steps.rotation, 0);
}

TEST(Station, ACalibrationFileIsUsedAsItReads) {
    const Scenario sc = loadScenario("default");
    SimulatedWorld twin(sc, 2);
    const CalibrationSet ideal = idealCalibrations(twin);
    CalibrationFile f;
    f.tipInSensorMm = ideal.tool.tipInSensorMm;
    f.axisInSensor = ideal.tool.axisInSensor();
    f.stage = ideal.stage;
    f.provenance.method = "ideal (test)";
    const std::string path = tempPath("cal.json");
    ASSERT_TRUE(saveCalibrationFile(path, f));

    RunParameters p;
    StationSetup setup = StationSetup::forScenario(sc, p);
    setup.calibration = CalibrationSource::fromText(path);
    EXPECT_EQ(setup.calibration.kind, CalibrationSource::Kind::File);
    setup.seed = 2;
    std::unique_ptr<DeviceSet> devices = simDevices(sc, 2);
    Result<StationRun> run = runStation(*devices, setup);
    ASSERT_TRUE(run) << run.message();
    ASSERT_TRUE(run->calibration.file);
    EXPECT_EQ(run->calibration.file->provenance.method, "ideal (test)");
    EXPECT_EQ(run->calibration.calibration.tool.tipInSensorMm, ideal.tool.tipInSensorMm);
    EXPECT_EQ(run->calibration.calibration.stage.matrix, ideal.stage.matrix);
    EXPECT_EQ(run->calibration.simTimeS, 0.0);
    // A file with the true calibrations runs as well as the ideal source does.
    EXPECT_EQ(run->result.status, RunStatus::Ok) << run->result.message;
    setup.calibration = CalibrationSource::ideal();
    std::unique_ptr<DeviceSet> again = simDevices(sc, 2);
    const RunResult withIdeal = runStation(*again, setup).value().result;
    EXPECT_NEAR(run->result.finalAngleErrorDeg, withIdeal.finalAngleErrorDeg, 0.05);
    EXPECT_NEAR(run->result.finalTargetDisplacementMm, withIdeal.finalTargetDisplacementMm, 0.1);

    // A file lacking a part, and one that is not there.
    CalibrationFile toolOnly = f;
    toolOnly.stage.reset();
    ASSERT_TRUE(saveCalibrationFile(path, toolOnly));
    setup.calibration = CalibrationSource::file(path);
    std::unique_ptr<DeviceSet> third = simDevices(sc, 2);
    const Result<PreparedRun> missing = prepareRun(*third, setup);
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().kind, ErrorKind::BadInput);
    EXPECT_NE(missing.message().find(path + ": the file holds no stage.matrix"), std::string::npos) << missing.message();
    std::remove(path.c_str());
    const Result<PreparedRun> absent = prepareRun(*third, setup);
    ASSERT_FALSE(absent);
    EXPECT_EQ(absent.error().kind, ErrorKind::Io);
    EXPECT_NE(absent.message().find("cannot open"), std::string::npos) << absent.message();
}

TEST(Station, GivenCalibrationsAndWrappedDevices) {
    const Scenario sc = loadScenario("table1-set1");
    std::unique_ptr<DeviceSet> devices = simDevices(sc, 5);
    CountingRobot robot(devices->robot());
    StationSetup setup = StationSetup::forScenario(sc, RunParameters{});
    SimulatedWorld twin(sc, 5);
    setup.calibration = CalibrationSource::givenSet(idealCalibrations(twin));
    setup.robot = &robot;
    Result<PreparedRun> prepared = prepareRun(*devices, setup);
    ASSERT_TRUE(prepared) << prepared.message();
    ASSERT_NE(prepared->session(), nullptr);
    EXPECT_EQ(prepared->calibration().source.name(), "given");
    const RunResult r = prepared->run();
    EXPECT_EQ(r.status, RunStatus::Ok) << r.message;
    EXPECT_EQ(robot.motions.load(), r.steps.rotation + r.steps.translation + r.steps.insertion);
}

TEST(Station, KeepingTheWorldContinuesIt) {
    const Scenario sc = loadScenario("default");
    std::unique_ptr<DeviceSet> devices = simDevices(sc, 1);
    StationSetup setup = StationSetup::forScenario(sc, RunParameters{});
    setup.calibration = CalibrationSource::ideal();
    const RunResult first = runStation(*devices, setup).value().result;
    ASSERT_EQ(first.status, RunStatus::Ok);
    const double after = devices->clock()->nowS();
    // Reset (the default): the second run is the first one again.
    const RunResult again = runStation(*devices, setup).value().result;
    expectSameRun(again, first);
    // Kept: the world goes on from where the last run left the needle (inserted at the target).
    setup.resetSimulator = false;
    const double before = devices->clock()->nowS();
    EXPECT_GE(before, after);
    const RunResult kept = runStation(*devices, setup).value().result;
    EXPECT_NE(kept.initialAngleErrorDeg, first.initialAngleErrorDeg);
    EXPECT_GT(devices->clock()->nowS(), before);
}

TEST(Station, DevicesWithoutTruthAreUsedWithoutItAndRefusedWhereItIsNeeded) {
    test::registerPlainTransports();
    const Scenario sc = loadScenario("default");
    DeviceContext c;
    c.scenario = sc;
    std::unique_ptr<DeviceSet> plain = makeDevices("plain://t", "plain://r", c).value();
    StationSetup setup = StationSetup::forScenario(sc, RunParameters{});

    setup.calibration = CalibrationSource::ideal();
    Result<PreparedRun> ideal = prepareRun(*plain, setup);
    ASSERT_FALSE(ideal);
    EXPECT_EQ(ideal.error().kind, ErrorKind::BadInput);
    EXPECT_NE(ideal.message().find("ground truth, which these devices (plain devices) do not offer"),
              std::string::npos)
        << ideal.message();

    setup.calibration = CalibrationSource::simulate();
    Result<PreparedRun> simulate = prepareRun(*plain, setup);
    ASSERT_FALSE(simulate);
    EXPECT_NE(simulate.message().find("give a calibration file"), std::string::npos) << simulate.message();

    setup.calibration = CalibrationSource::givenSet(idealCalibrations(SimulatedWorld(sc)));
    setup.requireTruth = true;
    Result<PreparedRun> needed = prepareRun(*plain, setup);
    ASSERT_FALSE(needed);
    EXPECT_NE(needed.message().find("metrics come from a simulator's ground truth"), std::string::npos);

    // Without the requirement: a run like any other, without truth (no metrics).
    setup.requireTruth = false;
    Result<PreparedRun> run = prepareRun(*plain, setup);
    ASSERT_TRUE(run) << run.message();
    EXPECT_EQ(plain->robot().state(), DeviceState::Enabled);
    EXPECT_EQ(plain->tracker().state(), DeviceState::Connected);
    const RunResult r = run->run();
    EXPECT_EQ(r.status, RunStatus::Ok) << r.message;
    EXPECT_FALSE(r.haveTruth);
}

TEST(Station, BadParametersAreRefusedBeforeAnyDeviceIsTouched) {
    const Scenario sc = loadScenario("default");
    std::unique_ptr<DeviceSet> devices = simDevices(sc, 1);
    RunParameters p;
    p.workflow = WorkflowKind::AlignMove;
    p.heuristic = HeuristicKind::Distance;  // Align/Move refuses the distance heuristic
    const Result<PreparedRun> r = prepareRun(*devices, StationSetup::forScenario(sc, p));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    EXPECT_EQ(devices->robot().state(), DeviceState::Disconnected);
}

TEST(CalibrationSource, TextAndNames) {
    EXPECT_EQ(CalibrationSource::fromText("simulate").kind, CalibrationSource::Kind::Simulate);
    EXPECT_EQ(CalibrationSource::fromText("ideal").kind, CalibrationSource::Kind::Ideal);
    const CalibrationSource f = CalibrationSource::fromText("my.json");
    EXPECT_EQ(f.kind, CalibrationSource::Kind::File);
    EXPECT_EQ(f.name(), "my.json");
    EXPECT_EQ(CalibrationSource::simulate().name(), "simulate");
}
