// The scripted mode: its state machine's table (every listed pair taken, everything else
// ignored, Done final) and whole scripts on the simulator without a display: calibrate and
// run, ideal, a calibration file, and the refusals with their exit codes.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTemporaryDir>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/ScriptedMode.h"
#include "tests/app/planner/logic/LogicTestSupport.h"

using namespace vrcm;
using vrcm::testing::waitFor;
using S = ScriptedRun::State;
using I = ScriptedRun::Input;

namespace {

const S kStates[] = {S::Idle, S::Connecting, S::Preparing, S::CalibratingPivot, S::CalibratingSpin,
                     S::CalibratingStage, S::Running, S::Done};
const I kInputs[] = {I::Start, I::Refused, I::DevicesConnected, I::DevicesFailed, I::CalibrationsToRun,
                     I::CalibrationsReady, I::CalibrationSucceeded, I::CalibrationRefused, I::JobFailed,
                     I::RunFinished};

// Drives a fresh machine to `s` along the table's happy path.
ScriptedRun machineIn(S s) {
    ScriptedRun m;
    const std::pair<S, I> path[] = {{S::Connecting, I::Start},
                                    {S::Preparing, I::DevicesConnected},
                                    {S::CalibratingPivot, I::CalibrationsToRun},
                                    {S::CalibratingSpin, I::CalibrationSucceeded},
                                    {S::CalibratingStage, I::CalibrationSucceeded},
                                    {S::Running, I::CalibrationSucceeded},
                                    {S::Done, I::RunFinished}};
    for (const auto& [next, input] : path) {
        if (m.state() == s) break;
        EXPECT_TRUE(m.apply(input).has_value());
        EXPECT_EQ(m.state(), next);
    }
    EXPECT_EQ(m.state(), s);
    return m;
}

struct Script {
    PlannerLogic logic;
    ScriptedMode mode{logic};
    QSignalSpy finished{&mode, &ScriptedMode::finished};
    std::vector<QString> modules;
    explicit Script(bool loadScenario = true) {
        QObject::connect(&mode, &ScriptedMode::showModuleRequested, [this](const QString& m) { modules.push_back(m); });
        if (loadScenario) {
            EXPECT_TRUE(logic.openScenario("table1-set1").ok());
        }
    }
    int run(const ScriptedOptions& o) {
        mode.start(o);
        EXPECT_TRUE(waitFor([&] { return finished.count() == 1; }));
        return finished.isEmpty() ? -1 : finished.first().at(0).toInt();
    }
    QString why() const { return finished.isEmpty() ? QString() : finished.first().at(2).toString(); }
};

}  // namespace

TEST(ScriptedRun, TheTableIsTheWholeBehaviour) {
    std::set<std::pair<S, I>> listed;
    for (const ScriptedRun::Transition& t : ScriptedRun::table()) {
        EXPECT_TRUE(listed.insert({t.from, t.input}).second)
            << "two rows for " << ScriptedRun::toString(t.from) << " + " << ScriptedRun::toString(t.input);
        EXPECT_NE(t.from, S::Done) << "Done is final";
        if (t.action == ScriptedRun::Action::Fail) {
            EXPECT_EQ(t.to, S::Done);
            EXPECT_TRUE(t.exitCode == 1 || t.exitCode == 2);
        }
    }
    for (S s : kStates)
        for (I i : kInputs) {
            ScriptedRun m = machineIn(s);
            const std::optional<ScriptedRun::Transition> t = m.apply(i);
            EXPECT_EQ(t.has_value(), listed.count({s, i}) == 1) << ScriptedRun::toString(s) << " + " << ScriptedRun::toString(i);
            EXPECT_EQ(m.state(), t ? t->to : s) << "an ignored input changed the state";
        }
    // Every state but Done can end the script on a failure or a finished run.
    for (S s : kStates) {
        if (s == S::Done) continue;
        bool ends = false;
        for (const ScriptedRun::Transition& t : ScriptedRun::table()) ends = ends || (t.from == s && t.to == S::Done);
        EXPECT_TRUE(ends) << ScriptedRun::toString(s) << " has no way to the end";
    }
}

TEST(ScriptedRun, DocsShowTheTableAsTheCodeHasIt) {
    // docs/state-machines.md holds the generated table between markers; VRCM_UPDATE_DOCS=1
    // rewrites it.
    const std::string path = std::string(VRCM_RESOURCE_DIR) + "/../docs/state-machines.md";
    std::ifstream in(path);
    std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(doc.empty()) << path;
    const std::string begin =
        "<!-- generated: scripted mode table (tests/app/planner/logic/test_scripted_mode.cpp) -->\n";
    const std::string end = "<!-- end of generated: scripted mode table -->\n";
    const std::size_t a = doc.find(begin), b = doc.find(end);
    ASSERT_TRUE(a != std::string::npos && b != std::string::npos && b > a) << path << ": markers missing";
    const std::string now = doc.substr(a + begin.size(), b - a - begin.size());
    const std::string table = ScriptedRun::markdown();
    if (std::getenv("VRCM_UPDATE_DOCS")) {
        doc.replace(a + begin.size(), now.size(), table);
        std::ofstream(path) << doc;
        return;
    }
    EXPECT_EQ(now, table) << path << " is out of date: run test_planner_logic with VRCM_UPDATE_DOCS=1";
    for (const ScriptedRun::Transition& t : ScriptedRun::table())
        EXPECT_NE(table.find(std::string("| ") + ScriptedRun::toString(t.from) + " | " + ScriptedRun::toString(t.input)),
                  std::string::npos);
}

TEST(ScriptedMode, CalibratesAcceptsAndRuns) {
    Script sc;
    ScriptedOptions o;
    o.workflow = "align-move";
    o.strategy = "fixed";
    EXPECT_EQ(sc.run(o), 0) << sc.why().toStdString();
    EXPECT_TRUE(sc.finished.first().at(1).toBool()) << "the run went to its end";
    EXPECT_EQ(sc.mode.state(), S::Done);
    const std::vector<QString> expected = {"Calibration", "Calibration", "Calibration", "Workflow", "Results"};
    EXPECT_EQ(sc.modules, expected);
    ASSERT_EQ(sc.logic.results().records().size(), 1u);
    const RunRecord& r = sc.logic.results().records()[0];
    EXPECT_EQ(r.result.workflow, WorkflowKind::AlignMove);
    EXPECT_EQ(r.result.strategy, StrategyName("fixed"));
    EXPECT_EQ(r.calibration, "calibrated");
    EXPECT_EQ(r.result.steps.insertion, 1) << "a script does not ask before inserting";
    const CalibrationStore& cal = sc.logic.calibration().store();
    EXPECT_TRUE(cal.tip && cal.axis && cal.stage) << "all three accepted";
    EXPECT_EQ(sc.logic.run().choice().workflow, "align-move");
    EXPECT_FALSE(sc.logic.run().choice().confirmInsertion);
    EXPECT_EQ(sc.logic.devices().playbackSpeed(), 0.0);

    // Later inputs change nothing.
    sc.logic.run().emergencyStop();
    vrcm::testing::spin();
    EXPECT_EQ(sc.finished.count(), 1);
}

TEST(ScriptedMode, IdealAndCalibrationFile) {
    {
        Script sc;
        ScriptedOptions o;
        o.calibration = "ideal";
        o.module = "Workflow";
        EXPECT_EQ(sc.run(o), 0) << sc.why().toStdString();
        EXPECT_EQ(sc.modules, (std::vector<QString>{"Workflow", "Workflow"}));
        EXPECT_EQ(sc.logic.results().records()[0].calibration, "ideal");
    }
    QTemporaryDir dir;
    const std::string path = dir.filePath("cal.json").toStdString();
    {
        CalibrationFile truth;
        PlannerLogic probe;
        ASSERT_TRUE(probe.openScenario("table1-set1").ok());
        const GroundTruth* t = probe.devices().hub().truth();
        truth.tipInSensorMm = t->trueTool().tipInSensorMm;
        truth.axisInSensor = t->trueTool().axisInSensor();
        truth.stage = StageCalibration{t->stageMatrix()};
        ASSERT_TRUE(saveCalibrationFile(path, truth).ok());
    }
    Script sc;
    ScriptedOptions o;
    o.calibration = path;
    EXPECT_EQ(sc.run(o), 0) << sc.why().toStdString();
    EXPECT_EQ(sc.logic.results().records()[0].calibration, "calibrated");
    EXPECT_EQ(sc.logic.results().records()[0].result.status, RunStatus::Ok);
}

TEST(ScriptedMode, RefusalsEndWithTheirExitCodes) {
    {
        Script sc;
        ScriptedOptions o;
        o.strategy = "sideways";
        EXPECT_EQ(sc.run(o), 2);
        EXPECT_EQ(sc.why().toStdString(), "--strategy: unknown strategy 'sideways' (fixed, adaptive, jacobian)");
        EXPECT_FALSE(sc.finished.first().at(1).toBool());
        EXPECT_TRUE(sc.modules.empty());
        EXPECT_FALSE(sc.logic.jobs().busy()) << "nothing started";
    }
    {
        Script sc;
        ScriptedOptions o;
        o.workflow = "align-move";
        o.heuristic = "distance";  // Align/Move refuses the distance heuristic: the run is refused
        EXPECT_EQ(sc.run(o), 2);
        EXPECT_TRUE(sc.why().contains("distance")) << sc.why().toStdString();
    }
    {
        Script sc;
        ScriptedOptions o;
        o.calibration = "/no/such/calibration.json";
        EXPECT_EQ(sc.run(o), 2);
        EXPECT_TRUE(sc.why().startsWith("--calibration: /no/such/calibration.json")) << sc.why().toStdString();
    }
    {
        Script sc(false);  // no scenario: nothing to connect
        EXPECT_EQ(sc.run(ScriptedOptions{}), 2);
        EXPECT_TRUE(sc.why().contains("needs a scenario")) << sc.why().toStdString();
    }
}
