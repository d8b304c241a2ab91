// The planner as a ProstateBRP robot (app/planner/logic/PlannerBrp.h, docs/brp.md "In the
// planner"): the navigation peer written from the protocol page (tests/devices/brp/
// BrpNavigationPeer.h) drives the station's logic over a socket, on its own thread, while this
// thread turns the event loop and takes the run's progress as the display does. Checked: the
// target becomes the station's plan and its run (the Workflow panel's choice, in the results
// and the log), CURRENT_POSITION streams and ends on the plan's line; START_UP names missing
// calibrations and connects devices; EMERGENCY from the navigation software E-STOPs the
// station and holds until START_UP; the station's own E-STOP holds the endpoint too.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <atomic>
#include <functional>
#include <thread>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerBrp.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/ResultsLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "tests/app/planner/logic/LogicTestSupport.h"
#include "tests/devices/brp/BrpNavigationPeer.h"

using namespace vrcm;
using namespace vrcm::brptest;
using vrcm::testing::waitFor;

namespace {

struct BrpStationUnderTest {
    PlannerLogic logic;
    vrcm::testing::LogLines log{logic};

    BrpStationUnderTest() {
        logic.devices().setPlaybackSpeed(0.0);
        EXPECT_TRUE(logic.openScenario("default").ok());
        RunChoice choice;  // what BRP robots do: align, the needle goes in by hand
        choice.workflow = "virtual-rcm";
        choice.insert = false;
        choice.confirmInsertion = false;
        logic.run().setChoice(choice);
        EXPECT_FALSE(logic.startBrpEndpoint("70000").ok());  // malformed: refused, nothing runs
        EXPECT_EQ(logic.brpPort(), 0);
        const Status s = logic.startBrpEndpoint("127.0.0.1:0");
        EXPECT_TRUE(s.ok()) << s.message();
    }
    const Scenario& scenario() const { return logic.scenario(); }

    // The navigation script on its own thread; here the event loop turns and the run's updates
    // are taken (as the display's timer takes them, unless takeUpdates is false: a display
    // that lags) until it ends.
    void navigate(const std::function<void(Navigation&)>& script,
                  const std::function<void()>& meanwhile = {}, bool takeUpdates = true) {
        std::atomic<bool> done{false};
        std::thread nav([&] {
            Navigation n(logic.brpPort());
            script(n);
            done = true;
        });
        const bool ended = waitFor([&] {
            if (takeUpdates) (void)logic.run().takeUpdates();
            logic.devices().refreshTruth();
            if (meanwhile) meanwhile();
            return done.load();
        });
        if (!ended) logic.stopBrpEndpoint();  // ends the script's waits
        nav.join();
        EXPECT_TRUE(ended) << "the navigation script did not end";
    }
};

void startUpOk(Navigation& nav) {
    nav.command("0001", "START_UP");
    nav.expectStatus(nav.next(30.0), "START_UP", 1);
}

// MOVE_TO_TARGET's CURRENT_POSITION messages until its STATUS (returned), then the last one.
IgtlStatus moveToTarget(Navigation& nav, int& positions, IgtlMessage& last) {
    nav.command("0009", "MOVE_TO_TARGET");
    for (;;) {
        const IgtlMessage m = nav.next(120.0);
        if (m.type != "TRANSFORM") {
            EXPECT_EQ(m.deviceName, "MOVE_TO_TARGET");
            const IgtlStatus s = m.type == "STATUS" ? statusOf(m) : IgtlStatus{};
            const IgtlMessage after = nav.next(kStatusLimitS);
            EXPECT_EQ(after.deviceName, "CURRENT_POSITION");
            if (after.type == "TRANSFORM") last = after;
            return s;
        }
        EXPECT_EQ(m.deviceName, "CURRENT_POSITION");
        last = m;
        ++positions;
    }
}

}  // namespace

TEST(PlannerBrp, NavigationTargetBecomesTheStationsPlanAndRun) {
    BrpStationUnderTest st;
    const Scenario original = st.scenario();
    // A plan the navigation software will replace: the scenario's, moved.
    const Plan scenarioPlan{original.plan.entryMm, original.plan.targetMm};
    Plan other = scenarioPlan;
    other.targetMm += Vector3d(3.0, -2.0, 0.0);
    other.entryMm += Vector3d(3.0, -2.0, 0.0);
    st.logic.setPlan(other);

    // START_UP without calibrations: refused, naming what is missing; nothing moves.
    st.navigate([&](Navigation& nav) {
        nav.command("0001", "START_UP");
        const IgtlStatus s = nav.expectStatus(nav.next(30.0), "START_UP", 10);
        EXPECT_NE(s.text.find("not calibrated"), std::string::npos) << s.text;
        EXPECT_NE(s.text.find("Calibration panel"), std::string::npos) << s.text;
    });
    EXPECT_EQ(st.logic.run().runsStarted(), 0);
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());

    int positions = 0;
    IgtlMessage last;
    IgtlStatus done;
    IgtlMessage asked;
    st.navigate([&](Navigation& nav) {
        upToTarget(nav, original, 30.0);
        done = moveToTarget(nav, positions, last);
        nav.send(makeGetTransform("CURRENT_POSITION"));
        asked = nav.next(kStatusLimitS);
    });
    EXPECT_EQ(done.code, 1) << done.errorName << ": " << done.text;
    EXPECT_GT(positions, 3);
    // The target (image frame) came back to the tracker frame as the station's plan: the
    // scenario's, entry the plan's depth back along the path.
    const Plan& plan = st.logic.planning().plan();
    EXPECT_LT((plan.targetMm - scenarioPlan.targetMm).norm(), 1e-3);
    EXPECT_LT((plan.entryMm - scenarioPlan.entryMm).norm(), 1e-3);
    EXPECT_LT((st.logic.scenario().plan.targetMm - scenarioPlan.targetMm).norm(), 1e-3);
    // The run is the station's: counted, in the results with the plan, in the log.
    EXPECT_EQ(st.logic.run().runsStarted(), 1);
    ASSERT_EQ(st.logic.results().records().size(), 1u);
    const RunRecord& r = st.logic.results().records().front();
    EXPECT_EQ(r.result.status, RunStatus::Ok) << r.result.message;
    EXPECT_EQ(r.result.workflow, WorkflowKind::VirtualRcm);
    EXPECT_LT((r.plan.targetMm - scenarioPlan.targetMm).norm(), 1e-3);
    EXPECT_TRUE(st.log.contains("BRP MOVE_TO_TARGET")) << "the log says where the plan came from";
    // The last CURRENT_POSITION: the needle on the plan's line at the entry (aligned, not
    // inserted), in the image frame; GET_TRANS answers the same pose.
    ASSERT_EQ(last.type, "TRANSFORM");
    const Pose needle = registration().inverse() * transformOf(last);
    const Vector3d u = scenarioPlan.direction();
    EXPECT_LT((needle.translation() - scenarioPlan.entryMm).norm(), 1.0);
    EXPECT_LT(angleBetweenDeg(needle.linear().col(2), u), RunParameters{}.acceptAngleDeg);
    const GroundTruth* truth = st.logic.devices().hub().truth();
    ASSERT_TRUE(truth);
    EXPECT_LT(angleBetweenDeg(truth->axisInTracker(), u), RunParameters{}.acceptAngleDeg);
    EXPECT_EQ(asked.deviceName, "CURRENT_POSITION");
    EXPECT_EQ(asked.type, "TRANSFORM");
}

TEST(PlannerBrp, EmergencyFromNavigationStopsTheStationsRunAndHolds) {
    BrpStationUnderTest st;
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    QSignalSpy estops(&st.logic.run(), &RunLogic::emergencyStopped);
    std::optional<JointValues> atEstop;
    IgtlStatus afterwards;
    st.navigate(
        [&](Navigation& nav) {
            startUpOk(nav);
            registerAndTarget(nav, st.scenario());
            nav.command("0007", "MOVE_TO_TARGET");
            for (int positions = 0; positions < 3;) {  // the motion is under way
                const IgtlMessage m = nav.next(60.0);
                ASSERT_EQ(m.deviceName, "CURRENT_POSITION") << "the motion ended before EMERGENCY";
                ++positions;
            }
            nav.send(makeString("CMD_0008", "EMERGENCY"));
            for (;;) {  // ACK, CURRENT_STATUS, then the EMERGENCY status once the motion ended
                const IgtlMessage m = nav.next(kStatusLimitS);
                if (m.type == "STATUS" && m.deviceName == "EMERGENCY") {
                    nav.expectStatus(m, "EMERGENCY", 1);
                    break;
                }
            }
            nav.command("0009", "MOVE_TO_TARGET");  // held: not until START_UP
            afterwards = nav.expectStatus(nav.next(kStatusLimitS), "MOVE_TO_TARGET", 13);
        },
        [&] {
            // Real-time pace once the run has begun, so that the motion lasts to be interrupted.
            if (st.logic.run().running() && st.logic.devices().playbackSpeed() == 0.0)
                st.logic.devices().setPlaybackSpeed(1.0);
        });
    EXPECT_EQ(estops.count(), 1) << "the station's E-STOP was pressed";
    ASSERT_EQ(st.logic.results().records().size(), 1u);
    EXPECT_EQ(st.logic.results().records().front().result.status, RunStatus::Estop);
    EXPECT_TRUE(st.log.contains("BRP EMERGENCY"));
    EXPECT_FALSE(st.logic.run().running());
    EXPECT_EQ(st.logic.run().runsStarted(), 1) << "no run after EMERGENCY";
}

TEST(PlannerBrp, TheStationsEstopHoldsTheEndpointUntilStartUp) {
    BrpStationUnderTest st;
    ASSERT_TRUE(st.logic.calibration().setIdealSelected(true).ok());
    st.navigate([&](Navigation& nav) {
        startUpOk(nav);
        registerAndTarget(nav, st.scenario());
    });
    st.logic.run().emergencyStop();  // the operator's E-STOP, no run under way
    IgtlStatus held;
    int positions = 0;
    IgtlMessage last;
    IgtlStatus placed;
    st.navigate(
        [&](Navigation& nav) {
            nav.command("0007", "MOVE_TO_TARGET");
            held = statusOf(nav.next(kStatusLimitS));
            (void)nav.next(kStatusLimitS);  // its CURRENT_POSITION
            startUpOk(nav);                 // START_UP releases it
            registerAndTarget(nav, st.scenario());
            placed = moveToTarget(nav, positions, last);
        },
        {}, false);
    EXPECT_EQ(held.code, 3) << "PANICK_MODE: " << held.text;  // the run never started
    EXPECT_EQ(placed.code, 1) << placed.text;
    EXPECT_EQ(st.logic.run().runsStarted(), 1);
    // No display took the run's updates: its steps still reached the navigation, before its end.
    EXPECT_GT(positions, 3);
}

TEST(PlannerBrp, StartUpConnectsTheDevicesPanelsDevices) {
    BrpStationUnderTest st;
    ASSERT_TRUE(st.logic.devices().disconnectDevices().ok());
    ASSERT_FALSE(st.logic.devices().isConnected());
    st.navigate([&](Navigation& nav) {
        nav.command("0001", "START_UP");
        // Connected now, but nothing calibrated (the ideal calibration needs the truth the
        // connection brings; the operator chooses it): the status says so.
        const IgtlStatus s = nav.expectStatus(nav.next(30.0), "START_UP", 10);
        EXPECT_NE(s.text.find("not calibrated"), std::string::npos) << s.text;
    });
    EXPECT_TRUE(st.logic.devices().isConnected());
    EXPECT_TRUE(st.log.contains("BRP START_UP: connecting"));
}
