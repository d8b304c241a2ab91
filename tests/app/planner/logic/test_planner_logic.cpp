// The planner's logic driven as the panels drive it, without a display: a scenario loaded
// (the simulated devices connect), the three calibrations run on the worker, reviewed and
// accepted, a run refused until it may start, then run to its end with its progress and its
// record; the insertion question; E-STOP; devices by URL refused with reasons.
#include <gtest/gtest.h>

#include <QFile>
#include <QFileInfo>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/ScenarioFile.h"
#include "devices/igtl/IgtlWire.h"
#include "devices/session/SessionLog.h"
#include "tests/app/planner/logic/LogicTestSupport.h"

using namespace vrcm;
using vrcm::testing::waitFor;

namespace {

// A planner on a built-in scenario, simulated devices, as fast as possible.
struct Station {
    PlannerLogic logic;
    vrcm::testing::LogLines log{logic};
    explicit Station(const char* scenario = "default") {
        logic.devices().setPlaybackSpeed(0.0);
        EXPECT_TRUE(logic.openScenario(scenario).ok());
    }
    void calibrate(CalibrationKind kind) {
        QSignalSpy done(&logic.calibration(), &CalibrationLogic::finished);
        ASSERT_TRUE(logic.calibration().run(kind).ok());
        ASSERT_TRUE(waitFor([&] { return done.count() == 1; }));
        ASSERT_TRUE(done.first().at(1).toBool()) << toString(kind) << ": " << done.first().at(2).toString().toStdString();
        logic.calibration().accept(kind);
    }
    RunRecord runToEnd() {
        QSignalSpy finished(&logic.run(), &RunLogic::finished);
        const Status s = logic.run().start();
        EXPECT_TRUE(s.ok()) << s.message();
        EXPECT_TRUE(waitFor([&] { return finished.count() == 1; }));
        return finished.isEmpty() ? RunRecord{} : finished.first().at(0).value<RunRecord>();
    }
};

}  // namespace

TEST(PlannerLogic, ScenarioConnectsTheSimulatorAndSetsThePlan) {
    Station st("table1-set1");
    EXPECT_TRUE(st.logic.devices().isConnected());
    EXPECT_NE(st.logic.devices().hub().truth(), nullptr) << "the simulator offers its ground truth";
    EXPECT_NE(st.logic.devices().hub().handHeld(), nullptr) << "and its simulated person";
    EXPECT_EQ(st.logic.planning().plan().entryMm, st.logic.scenario().plan.entryMm);
    EXPECT_TRUE(st.log.contains("Scenario 'table1-set1' loaded."));
    EXPECT_NE(st.logic.scenarioDescriptionHtml().find("<b>table1-set1</b>"), std::string::npos);
    ASSERT_TRUE(st.logic.needle().has_value()) << "the simulator's needle is always known";
    EXPECT_TRUE(st.logic.needle()->rcmPointMm.has_value());
    EXPECT_TRUE(st.logic.stageAxes().trueMatrix.has_value());
    EXPECT_FALSE(st.logic.stageAxes().calibratedMatrix.has_value());

    QSignalSpy planChanged(&st.logic, &PlannerLogic::planChanged);
    Plan p = st.logic.planning().plan();
    p.targetMm += Vector3d(3, 0, 0);
    st.logic.setPlan(p);
    EXPECT_EQ(planChanged.count(), 1);
    EXPECT_EQ(st.logic.scenario().plan.targetMm, p.targetMm);

    EXPECT_FALSE(st.logic.openScenario("no-such-scenario").ok());
    EXPECT_EQ(st.logic.scenario().name, "table1-set1") << "a refused scenario changed the station";
}

TEST(PlannerLogic, CalibrateAcceptAndRunToTheEnd) {
    Station st;
    RunLogic& run = st.logic.run();
    CalibrationLogic& cal = st.logic.calibration();

    // Refused with the reason named until calibrated.
    QSignalSpy refused(&run, &RunLogic::refused);
    Status s = run.start();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("pivot, spin, stage"), std::string::npos) << s.message();
    EXPECT_EQ(refused.count(), 1);
    EXPECT_EQ(run.blockedReason(), cal.missingText());
    EXPECT_TRUE(st.log.contains("Run refused: Not calibrated"));

    // Spin needs a pivot result first.
    s = cal.run(CalibrationKind::Spin);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("pivot calibration first"), std::string::npos);

    QSignalSpy started(&cal, &CalibrationLogic::started);
    st.calibrate(CalibrationKind::Pivot);
    EXPECT_EQ(started.count(), 1);
    EXPECT_TRUE(cal.store().tip.has_value());
    st.calibrate(CalibrationKind::Spin);
    st.calibrate(CalibrationKind::Stage);
    EXPECT_TRUE(cal.ready());
    EXPECT_EQ(run.blockedReason(), "");
    EXPECT_TRUE(st.logic.stageAxes().calibratedMatrix.has_value());

    RunChoice c = run.choice();
    c.confirmInsertion = false;
    run.setChoice(c);
    const RunRecord r = st.runToEnd();
    EXPECT_EQ(r.result.status, RunStatus::Ok) << r.result.message;
    EXPECT_EQ(r.number, 1);
    EXPECT_EQ(r.calibration, "calibrated");
    EXPECT_EQ(r.result.workflow, WorkflowKind::Hybrid);
    EXPECT_EQ(r.result.steps.insertion, 1);
    EXPECT_TRUE(r.result.haveTruth);
    EXPECT_EQ(r.plan.targetMm, st.logic.planning().plan().targetMm);
    ASSERT_EQ(st.logic.results().records().size(), 1u);

    // The progress the display draws: every event, a sample per reading, the search path.
    const std::vector<ProgressUpdate> updates = run.takeUpdates();
    ASSERT_FALSE(updates.empty());
    int samples = 0, path = 0, trail = 0;
    for (const ProgressUpdate& u : updates) {
        samples += u.sample.has_value();
        path += u.pathPointDeg.has_value();
        trail += u.trailPointMm.has_value();
    }
    EXPECT_EQ(run.progress().eventsShown(), int(updates.size()));
    EXPECT_GT(samples, 1);
    EXPECT_EQ(path, r.result.steps.rotation) << "one path point per rotation";
    EXPECT_GT(trail, 1);
    EXPECT_EQ(run.progress().stateText(false), "Finished: ok");
    EXPECT_EQ(run.progress().stepsText(), "steps: " + std::to_string(r.result.steps.rotation) + " rotation · " +
                                              std::to_string(r.result.steps.translation) + " translation · 1 insertion");
    EXPECT_NE(run.progress().captionText().find("Hybrid · jacobian"), std::string::npos);
    EXPECT_TRUE(st.log.contains("Run 1 ok:"));
}

// Issue 16: Align/Move's tip-to-entry plot ended at 50-60 mm, the distance before the approach,
// while the overlay said 0.34 mm: the reading after the approach was counted as inserting.
TEST(PlannerLogic, AlignMoveTipToEntryPlotReachesTheEntry) {
    Station st;
    RunLogic& run = st.logic.run();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    RunChoice c = run.choice();
    c.workflow = "align-move";
    c.confirmInsertion = false;
    run.setChoice(c);
    const RunRecord r = st.runToEnd();
    ASSERT_EQ(r.result.status, RunStatus::Ok) << r.result.message;
    ASSERT_TRUE(r.result.haveTruth);
    double lastDistance = NAN, largest = 0.0;
    for (const ProgressUpdate& u : run.takeUpdates())
        if (u.sample && std::isfinite(u.sample->tipToEntryMm)) {
            lastDistance = u.sample->tipToEntryMm;
            largest = std::max(largest, lastDistance);
        }
    ASSERT_TRUE(std::isfinite(lastDistance)) << "no tip-to-entry sample";
    EXPECT_GT(largest, 10.0) << "the approach is not in the plot";
    // The last point is the approach's result: the entry error, within the run's tolerance.
    EXPECT_NEAR(lastDistance, r.result.finalEntryErrorMm, 1e-6);
    EXPECT_LT(lastDistance, RunParameters{}.excursionBoundMm);
}

TEST(PlannerLogic, CalibrationFilesAndTheIdealChoice) {
    Station st;
    CalibrationLogic& cal = st.logic.calibration();
    QTemporaryDir dir;
    const std::string path = dir.filePath("cal.json").toStdString();
    EXPECT_FALSE(cal.save(path).ok()) << "nothing accepted to save";

    ASSERT_TRUE(cal.setIdealSelected(true).ok());
    EXPECT_TRUE(cal.ready());
    EXPECT_EQ(cal.nameForRun(), "ideal");
    EXPECT_TRUE(st.logic.stageAxes().calibratedMatrix.has_value());
    EXPECT_EQ(cal.sourceForRun().kind, CalibrationSource::Kind::Ideal);

    st.calibrate(CalibrationKind::Pivot);
    st.calibrate(CalibrationKind::Spin);
    st.calibrate(CalibrationKind::Stage);
    ASSERT_TRUE(cal.save(path).ok());

    // A fresh scenario forgets the calibrations; the file brings them back, deselecting ideal.
    ASSERT_TRUE(st.logic.openScenario("default").ok());
    EXPECT_FALSE(cal.store().anyAccepted());
    EXPECT_TRUE(cal.idealSelected()) << "the choice of the ideal calibration stays";
    QSignalSpy loaded(&cal, &CalibrationLogic::loaded);
    ASSERT_TRUE(cal.load(path).ok());
    EXPECT_EQ(loaded.count(), 1);
    EXPECT_FALSE(cal.idealSelected());
    EXPECT_TRUE(cal.ready());
    EXPECT_NE(cal.acceptedHtml(CalibrationKind::Stage).find("(loaded)"), std::string::npos);

    const std::string bad = dir.filePath("bad.json").toStdString();
    std::ofstream(bad) << R"({"tool": {"axis_in_sensor": [0, 0, 0]}})";
    const Status s = cal.load(bad);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("bad.json: tool.axis_in_sensor: zero vector"), std::string::npos) << s.message();
    EXPECT_TRUE(cal.ready()) << "a refused file changed the calibration";
    EXPECT_FALSE(cal.load(dir.filePath("none.json").toStdString()).ok());

    // Without a truth (devices disconnected) there is no ideal calibration.
    ASSERT_TRUE(st.logic.devices().disconnectDevices().ok());
    EXPECT_FALSE(cal.setIdealSelected(true).ok());
    EXPECT_FALSE(st.logic.calibration().run(CalibrationKind::Pivot).ok());
}

// Every run leaves a record (issue 15, "in the planner automatically into a sessions folder
// the user can change"): the session log of docs/session-log.md, complete when the run ends,
// with the operator's answers in it; a folder where no log can be written refuses the run
// before anything moves.
TEST(PlannerLogic, EveryRunLeavesItsSessionLog) {
    Station st;
    RunLogic& run = st.logic.run();
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    const std::string folder = dir.filePath("sessions/today").toStdString();
    run.setSessionsFolder(folder);
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    QSignalSpy asked(&run, &RunLogic::insertionRequested);
    QSignalSpy finished(&run, &RunLogic::finished);
    ASSERT_TRUE(run.start().ok());
    const std::string path = run.sessionLogPath();
    ASSERT_EQ(path.rfind(folder + "/vrcm-planner-", 0), 0u) << path;
    EXPECT_TRUE(QFileInfo::exists(QString::fromStdString(path + ".recording")))
        << "written while the run goes on";
    ASSERT_TRUE(waitFor([&] { return asked.count() == 1 || finished.count() > 0; }));
    run.answerInsertion(true);
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
    const RunRecord r = finished.first().at(0).value<RunRecord>();
    ASSERT_EQ(r.result.status, RunStatus::Ok) << r.result.message;
    EXPECT_EQ(r.sessionLog, path);
    EXPECT_FALSE(QFileInfo::exists(QString::fromStdString(path + ".recording")));
    const Result<SessionLog> log = readSessionLog(path);
    ASSERT_TRUE(log.ok()) << log.message();
    EXPECT_EQ(log->program, "vrcm-planner");
    EXPECT_FALSE(log->truncated);
    ASSERT_TRUE(log->result.has_value());
    EXPECT_EQ(log->result->status, RunStatus::Ok);
    EXPECT_EQ(log->result->steps.rotation, r.result.steps.rotation);
    ASSERT_TRUE(log->plan.has_value());
    EXPECT_LT((log->plan->targetMm - r.plan.targetMm).norm(), 1e-9);
    EXPECT_FALSE(log->motions.empty());
    bool confirmed = false;
    for (const LoggedOperator& o : log->operators)
        confirmed = confirmed || o.action == OperatorAction::InsertionConfirmed;
    EXPECT_TRUE(confirmed) << "the operator's answer is in the log";
    EXPECT_TRUE(st.log.contains("Session log written: " + path));
    EXPECT_FALSE(st.log.contains(" events, 0 KiB)")) << "the size was read after the log closed";

    // A folder that cannot be made (a file stands where it should be): refused, nothing moves.
    QFile blocker(dir.filePath("blocker"));
    ASSERT_TRUE(blocker.open(QIODevice::WriteOnly));
    blocker.close();
    run.setSessionsFolder(dir.filePath("blocker/sessions").toStdString());
    GuardedRobot* robot = st.logic.devices().hub().robot();
    const long long motions = robot->motionsStarted();
    const Status refused = run.start();
    EXPECT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("session log"), std::string::npos) << refused.message();
    EXPECT_FALSE(run.running());
    EXPECT_EQ(run.runsStarted(), 1);
    EXPECT_EQ(robot->motionsStarted(), motions);
}

TEST(PlannerLogic, InsertionWaitsForTheOperator) {
    Station st;
    RunLogic& run = st.logic.run();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    QSignalSpy asked(&run, &RunLogic::insertionRequested);
    QSignalSpy finished(&run, &RunLogic::finished);
    ASSERT_TRUE(run.choice().confirmInsertion) << "asking is the default";
    ASSERT_TRUE(run.start().ok());
    ASSERT_TRUE(waitFor([&] { return asked.count() == 1 || finished.count() > 0; }));
    ASSERT_EQ(finished.count(), 0) << "the run went on without asking";
    EXPECT_NEAR(asked.first().at(0).toDouble(), st.logic.planning().plan().depthMm(), 1e-9);
    EXPECT_TRUE(run.waitingForInsertion());
    // While the question waits nothing has gone in, and nothing says so (issue 16: the status
    // bar said "1 insertion" while it waited).
    QTest::qWait(100);
    run.takeUpdates();  // what the display does on its frame
    ASSERT_TRUE(run.progress().last().has_value());
    EXPECT_EQ(run.progress().last()->steps.insertion, 0);
    EXPECT_EQ(run.progress().depthCommandedMm(), 0.0);
    run.answerInsertion(false);
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
    const RunRecord r = finished.first().at(0).value<RunRecord>();
    EXPECT_NE(r.result.status, RunStatus::Ok);
    EXPECT_NE(r.result.message.find("declined"), std::string::npos) << r.result.message;
    EXPECT_EQ(r.result.steps.insertion, 0) << "a declined insertion was counted";
    run.takeUpdates();
    EXPECT_NE(run.progress().stepsText().find("0 insertion"), std::string::npos)
        << run.progress().stepsText();
    EXPECT_LT(st.logic.devices().hub().truth()->joints().depthMm, 1e-9) << "the needle went in";
    EXPECT_TRUE(st.log.contains("Insertion declined."));
    EXPECT_TRUE(st.log.contains("0 insertion steps"));

    // An E-STOP while the question waits: no insertion either.
    asked.clear();
    finished.clear();
    ASSERT_TRUE(run.start().ok());
    ASSERT_TRUE(waitFor([&] { return asked.count() == 1 || finished.count() > 0; }));
    ASSERT_EQ(finished.count(), 0);
    run.emergencyStop();
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
    const RunRecord e = finished.first().at(0).value<RunRecord>();
    EXPECT_EQ(e.result.status, RunStatus::Estop);
    EXPECT_EQ(e.result.steps.insertion, 0) << "an insertion stopped before it began was counted";
}

TEST(PlannerLogic, EmergencyStopHaltsTheRun) {
    Station st("table1-set3");
    st.logic.devices().setPlaybackSpeed(1.0);  // real time: the run is still going when the E-STOP comes
    RunLogic& run = st.logic.run();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    RunChoice c = run.choice();
    c.strategy = "fixed";
    run.setChoice(c);
    QSignalSpy finished(&run, &RunLogic::finished);
    ASSERT_TRUE(run.start().ok());
    EXPECT_TRUE(run.running());
    EXPECT_FALSE(run.start().ok()) << "a second run while one goes on";
    GuardedRobot* robot = st.logic.devices().hub().robot();
    ASSERT_TRUE(waitFor([&] { return robot->motionsCompleted() >= 3 || finished.count() > 0; }));
    ASSERT_EQ(finished.count(), 0);
    EXPECT_FALSE(st.logic.setScenario(loadScenario("default")).ok()) << "a new scenario during a run";
    run.emergencyStop();
    const long long atPress = run.motionsAtEmergencyStop();
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
    EXPECT_EQ(finished.first().at(0).value<RunRecord>().result.status, RunStatus::Estop);
    EXPECT_LE(robot->motionsCompleted() - atPress, 1);
    EXPECT_TRUE(st.log.contains("E-STOP pressed"));
}

TEST(PlannerLogic, DevicesByUrlAreCheckedAndReported) {
    Station st;
    DevicesLogic& dev = st.logic.devices();
    QSignalSpy failed(&dev, &DevicesLogic::connectFailed);
    QSignalSpy disconnected(&dev, &DevicesLogic::disconnected);
    ASSERT_TRUE(dev.disconnectDevices().ok());
    EXPECT_EQ(disconnected.count(), 1);
    EXPECT_FALSE(dev.isConnected());
    EXPECT_FALSE(dev.trackerStatus().has_value());

    // Refused by the factory before anything is made, naming what is wrong.
    dev.setUrls("sim", "igtl://127.0.0.1:18946");
    EXPECT_FALSE(dev.connectDevices().ok());
    ASSERT_EQ(failed.count(), 1);
    EXPECT_TRUE(failed.last().at(0).toString().contains("'sim' for both")) << failed.last().at(0).toString().toStdString();
    dev.setUrls("igtl://127.0.0.1:notaport", "igtl://127.0.0.1:18946");
    EXPECT_FALSE(dev.connectDevices().ok());
    ASSERT_EQ(failed.count(), 2);
    EXPECT_TRUE(failed.last().at(0).toString().contains("notaport")) << failed.last().at(0).toString().toStdString();

    // Network devices connect on the worker; nobody listens on port 1: refused, naming the device.
    dev.setUrls("igtl://127.0.0.1:1?timeout=2", "igtl://127.0.0.1:1?timeout=2");
    QSignalSpy connecting(&dev, &DevicesLogic::connecting);
    ASSERT_TRUE(dev.connectDevices().ok());
    EXPECT_EQ(connecting.count(), 1);
    EXPECT_TRUE(st.logic.jobs().busy());
    EXPECT_EQ(dev.connectDevices().kind(), ErrorKind::Refused) << "busy";
    ASSERT_TRUE(waitFor([&] { return failed.count() == 3; }));
    EXPECT_TRUE(failed.last().at(0).toString().contains("127.0.0.1:1")) << failed.last().at(0).toString().toStdString();
    EXPECT_FALSE(dev.isConnected());
    // A new scenario does not connect devices that may keep the station waiting.
    ASSERT_TRUE(st.logic.openScenario("default").ok());
    EXPECT_FALSE(dev.isConnected());
    EXPECT_FALSE(st.logic.jobs().busy());

    dev.setUrls("sim", "sim");
    QSignalSpy connected(&dev, &DevicesLogic::connected);
    ASSERT_TRUE(dev.connectDevices().ok());
    EXPECT_EQ(connected.count(), 1) << "the simulator connects at once";
    EXPECT_EQ(dev.robotStatus()->text, "enabled");
    EXPECT_EQ(dev.robotStatus()->level, DeviceStatus::Level::Ok);

    QSignalSpy speed(&dev, &DevicesLogic::speedChanged);
    dev.setPlaybackSpeed(5.0);
    dev.setPlaybackSpeed(5.0);
    EXPECT_EQ(speed.count(), 1);
}

// The planner's Slicer link (issue 12, "Outbound"): what the planner shows reaches a Slicer
// client as from `vrcm run --slicer-link`: the plan's points, the run's steps (the needle at its
// inserted depth after the insertion: at the target, not at the entry), its end, E-STOP.
TEST(PlannerLogic, TheSlicerLinkStreamsThePlanTheRunAndEstop) {
    Station st;
    EXPECT_FALSE(
        st.logic.startSlicerLink("70000").ok());  // a malformed port: refused, nothing runs
    EXPECT_FALSE(st.logic.slicerLinkRunning());
    ASSERT_TRUE(st.logic.startSlicerLink("127.0.0.1:0").ok());
    ASSERT_TRUE(st.logic.slicerLinkRunning());
    TcpConnection c = TcpConnection::connect("127.0.0.1", st.logic.slicerLinkPort(), 2.0);
    std::map<std::string, IgtlMessage> got;
    // Reads what arrived, turning the event loop (the run's progress is taken by it).
    const auto readUntil = [&](const std::function<bool()>& done) {
        return waitFor(
            [&] {
                (void)st.logic.run().takeUpdates();  // as the display's timer does
                IgtlMessage m;
                while (readIgtl(c, 0.01, 1.0, 1u << 20, m) == IgtlRead::Message)
                    got[m.type + "/" + m.deviceName] = m;
                return done();
            },
            60000);
    };
    ASSERT_TRUE(readUntil([&] { return got.count("POINT/Entry") && got.count("POINT/Target"); }));
    const Plan plan = st.logic.planning().plan();
    EXPECT_LT((pointsOf(got["POINT/Entry"]).at(0).positionMm - plan.entryMm).norm(), 1e-4);
    EXPECT_LT((pointsOf(got["POINT/Target"]).at(0).positionMm - plan.targetMm).norm(), 1e-4);

    // A refusal the station shows reaches Slicer as an error status naming it.
    EXPECT_FALSE(st.logic.run().start().ok());  // nothing calibrated
    ASSERT_TRUE(readUntil([&] {
        return got.count("STATUS/RunStatus") &&
               statusOf(got["STATUS/RunStatus"]).errorName == "refused";
    }));
    EXPECT_NE(statusOf(got["STATUS/RunStatus"]).code, 1);
    EXPECT_NE(statusOf(got["STATUS/RunStatus"]).text.find("calibrat"), std::string::npos)
        << statusOf(got["STATUS/RunStatus"]).text;

    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    RunChoice choice = st.logic.run().choice();
    choice.confirmInsertion = false;
    st.logic.run().setChoice(choice);
    const RunRecord r = st.runToEnd();
    ASSERT_EQ(r.result.status, RunStatus::Ok) << r.result.message;
    ASSERT_TRUE(readUntil([&] {
        return got.count("STATUS/RunStatus") &&
               statusOf(got["STATUS/RunStatus"]).errorName == "done";
    }));
    ASSERT_TRUE(got.count("TRANSFORM/NeedleToTracker"));
    EXPECT_LT((transformOf(got["TRANSFORM/NeedleToTracker"]).translation() - plan.targetMm).norm(),
              3.0)
        << "the needle is shown at its inserted depth";
    EXPECT_EQ(got["TRANSFORM/NeedleToTracker"].headerVersion, 2);

    st.logic.run().emergencyStop();
    ASSERT_TRUE(readUntil([&] { return statusOf(got["STATUS/RunStatus"]).errorName == "estop"; }));
    EXPECT_NE(statusOf(got["STATUS/RunStatus"]).code, 1);
    st.logic.stopSlicerLink();
    EXPECT_FALSE(st.logic.slicerLinkRunning());
}

// Between runs the Slicer link shows the needle where the view draws it (issue 12, "Outbound":
// everything the planner shows; before, nothing came until a run started).
TEST(PlannerLogic, TheSlicerLinkStreamsTheNeedleBetweenRuns) {
    Station st;
    ASSERT_TRUE(st.logic.startSlicerLink("127.0.0.1:0").ok());
    TcpConnection c = TcpConnection::connect("127.0.0.1", st.logic.slicerLinkPort(), 2.0);
    std::optional<IgtlMessage> needle;
    ASSERT_TRUE(waitFor(
        [&] {
            st.logic.devices().refreshTruth();  // as the display's timer does
            IgtlMessage m;
            while (readIgtl(c, 0.01, 1.0, 1u << 20, m) == IgtlRead::Message)
                if (m.type == "TRANSFORM" && m.deviceName == "NeedleToTracker") needle = m;
            return needle.has_value();
        },
        20000))
        << "no needle without a run";
    EXPECT_EQ(st.logic.run().runsStarted(), 0);
    const GroundTruth* truth = st.logic.devices().hub().truth();
    ASSERT_TRUE(truth);
    const Pose p = transformOf(*needle);
    EXPECT_LT((p.translation() - truth->tipInTracker()).norm(), 1e-3);
    EXPECT_LT(angleBetweenDeg(p.linear().col(2), truth->axisInTracker()), 0.01);
    st.logic.stopSlicerLink();
}

// Resume restarts the pacing from now (issue 16, defect 1: after a 17 s pause a real-time run
// finished within 0.11 s of Resume, the paused time played back at full speed). The check is
// one-sided: simulated time since Resume never runs ahead of the wall clock (speed 1); a loaded
// machine can only make it lag.
TEST(PlannerLogic, ResumeDoesNotReplayThePausedTime) {
    Station st("table1-set3");
    st.logic.devices().setPlaybackSpeed(1.0);
    RunLogic& run = st.logic.run();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    QSignalSpy finished(&run, &RunLogic::finished);
    ASSERT_TRUE(run.start().ok());
    GuardedRobot* robot = st.logic.devices().hub().robot();
    ASSERT_TRUE(waitFor([&] { return robot->motionsCompleted() >= 2 || finished.count() > 0; }));
    ASSERT_EQ(finished.count(), 0);
    run.pause();
    vrcm::testing::spin(3000);  // longer than any one step
    const Clock* clock = st.logic.devices().hub().devices()->clock();
    ASSERT_NE(clock, nullptr);
    const double simAtResume = clock->nowS();
    QElapsedTimer wall;
    wall.start();
    run.resume();
    vrcm::testing::spin(1500);
    const double simAdvance = clock->nowS() - simAtResume;
    const double wallAdvance = wall.elapsed() / 1000.0;
    EXPECT_LE(simAdvance, wallAdvance + 0.25) << "the pause was played back";
    run.stop();
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
}

// Issue 16 defect 5: a scenario whose plan is out of reach loaded without a word (refused only
// at Run), and the last run's progress (the view's overlay and counts) outlived its plan.
TEST(PlannerLogic, APlanOutOfReachIsSaidAtLoadAndANewPlanForgetsTheLastRun) {
    Station st;
    RunLogic& run = st.logic.run();
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    RunChoice c = run.choice();
    c.confirmInsertion = false;
    run.setChoice(c);
    ASSERT_EQ(st.runToEnd().result.status, RunStatus::Ok);
    ASSERT_TRUE(waitFor([&] { return !run.running(); }));
    (void)run.takeUpdates();
    ASSERT_GT(run.progress().eventsShown(), 0);

    // The same plan again is no change: the run's progress stays.
    QSignalSpy cleared(&run, &RunLogic::progressCleared);
    const Plan before = st.logic.planning().plan();
    st.logic.setPlan(before);
    EXPECT_EQ(cleared.count(), 0);
    EXPECT_GT(run.progress().eventsShown(), 0);
    // Another plan: forgotten, and said (the display clears what it drew).
    Plan moved = before;
    moved.targetMm += Vector3d(2, 0, 0);
    st.logic.setPlan(moved);
    EXPECT_EQ(cleared.count(), 1);
    EXPECT_EQ(run.progress().eventsShown(), 0);
    EXPECT_EQ(run.progress().stepsText(), "");

    // A scenario whose target is 989 mm from the entry, out of the patient: loaded (it is the
    // scenario's), and said at once in the log; the Workflow's reason names it too.
    Scenario far = loadScenario("default");
    far.name = "far";
    far.plan.targetMm =
        far.plan.entryMm + 989.0 * (far.plan.entryMm - far.plan.targetMm).normalized();
    Plan farPlan;
    farPlan.entryMm = far.plan.entryMm;
    farPlan.targetMm = far.plan.targetMm;
    QTemporaryDir dir;
    const std::string path = dir.filePath("far.json").toStdString();
    std::ofstream(path) << scenarioToJson(far);
    ASSERT_TRUE(st.logic.openScenario(path).ok());
    const std::string why = st.logic.planning().reachProblem(farPlan);
    ASSERT_FALSE(why.empty());
    EXPECT_TRUE(st.log.contains("The scenario's plan is out of reach: " + why));
    EXPECT_EQ(cleared.count(), 2) << "a new scenario forgets the last run too";
    EXPECT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    EXPECT_EQ(run.blockedReason(), "Plan out of reach (Planning): " + why);
    EXPECT_FALSE(run.start().ok());
}
