// The session player (devices/session/SessionPlayer.h): seeks, steps and plays through a
// recorded log, and shows the needle of each step.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/SessionLog.h"
#include "devices/session/SessionPlayer.h"
#include "devices/session/Station.h"

using namespace vrcm;

namespace {

std::string tempPath(const std::string& name) { return std::string(VRCM_BINARY_DIR) + "/test-session-player-" + name; }

SessionLog recorded(Scenario sc, const std::string& name, WorkflowKind w = WorkflowKind::Hybrid) {
    const std::string path = tempPath(name);
    DeviceContext ctx;
    ctx.scenario = sc;
    ctx.seed = 11;
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", ctx).value();
    SessionLogContext lc;
    lc.scenario = sc;
    std::unique_ptr<SessionRecorder> rec = SessionRecorder::open(path, lc).value();
    RunParameters p;
    p.workflow = w;
    StationSetup setup = StationSetup::forScenario(sc, p);
    setup.seed = 11;
    setup.observers.push_back(rec.get());
    runStation(*devices, setup).value();
    EXPECT_TRUE(rec->commit());
    SessionLog log = readSessionLog(path).value();
    std::remove(path.c_str());
    return log;
}

}  // namespace

TEST(SessionPlayer, SeeksStepsAndPlaysThroughTheRun) {
    const SessionLog log = recorded(loadScenario("table1-set1"), "player.jsonl", WorkflowKind::VirtualRcm);
    SessionPlayer player(log);
    const int n = player.frames();
    ASSERT_GT(n, 20);
    EXPECT_EQ(player.frame(), -1);
    EXPECT_EQ(player.step(), nullptr);
    EXPECT_TRUE(player.stepsUpTo().empty());
    ASSERT_TRUE(player.needle());
    EXPECT_TRUE(player.needle()->truth);
    EXPECT_TRUE(player.needle()->tipMm.isApprox(log.start->tipMm));

    // Steps, both ways, and their ends.
    EXPECT_FALSE(player.stepBack());
    EXPECT_TRUE(player.stepForward());
    EXPECT_EQ(player.frame(), 0);
    EXPECT_EQ(player.stepsUpTo().size(), 1u);
    player.seekFrame(n + 5);
    EXPECT_EQ(player.frame(), n - 1);
    EXPECT_FALSE(player.stepForward());
    EXPECT_TRUE(player.step()->finished);
    EXPECT_EQ(player.timeS(), player.durationS());

    // The slider: a time picks the last step at or before it.
    const double mid = player.frameTimeS(n / 2);
    player.seekTime(mid);
    EXPECT_EQ(player.frameTimeS(player.frame()), mid);
    EXPECT_TRUE(player.frame() == n - 1 || player.frameTimeS(player.frame() + 1) > mid);
    player.seekTime(-3.0);
    EXPECT_EQ(player.frame(), -1);

    // The needle at a frame is that step's truth, the sensor a pose the tracker reported.
    player.seekFrame(n / 2);
    const StepEvent& e = log.steps[static_cast<std::size_t>(n / 2)].step;
    ASSERT_TRUE(player.needle());
    EXPECT_TRUE(player.needle()->tipMm.isApprox(e.trueTipMm));
    EXPECT_NEAR((player.needle()->tipMm - player.needle()->baseMm).normalized().dot(e.trueDirection), 1.0, 1e-12);
    ASSERT_TRUE(player.needle()->sensorToTracker);
    EXPECT_EQ(player.stepsUpTo().size(), static_cast<std::size_t>(n / 2 + 1));
    EXPECT_EQ(player.stepsUpTo().back().index, e.index);

    // Play: device time follows wall time times the speed, every frame is reached in order, and
    // it pauses at the end.
    player.seekFrame(-1);
    player.play(10.0);
    int changes = 0, last = -1;
    for (int i = 0; i < 100000 && player.playing(); ++i) {
        if (player.advance(0.004)) {
            ++changes;
            EXPECT_GT(player.frame(), last);
            last = player.frame();
        }
    }
    EXPECT_FALSE(player.playing());
    EXPECT_EQ(player.frame(), n - 1);
    EXPECT_GT(changes, n / 4);
    player.pause();
    EXPECT_FALSE(player.advance(1.0));
    // Play again at the end starts over.
    player.play(1.0);
    EXPECT_EQ(player.frame(), -1);
    EXPECT_TRUE(player.advance(player.durationS() / 2));
    EXPECT_NEAR(player.timeS(), player.durationS() / 2, 1e-12);
}
