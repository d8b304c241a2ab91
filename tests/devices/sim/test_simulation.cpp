// Simulation: a world that reset() replaces behind faces that stay, with its lifecycle states
// and pacing carried over; a reset world is exactly a fresh one.
#include <gtest/gtest.h>

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"
#include "devices/sim/Simulation.h"

using namespace vrcm;

TEST(Simulation, ResetGivesAFreshWorldBehindTheSameFaces) {
    const Scenario sc = loadScenario("table1-set2");
    Simulation sim(sc, 7);
    Tracker& tracker = sim.tracker();
    Robot& robot = sim.robot();
    ASSERT_TRUE(tracker.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(robot.request(DeviceRequest::Connect).ok());
    ASSERT_TRUE(robot.request(DeviceRequest::Enable).ok());
    ASSERT_TRUE(robot.rotate(3.0, -2.0).ok());
    ASSERT_TRUE(tracker.nextSample(1.0));
    EXPECT_GT(sim.nowS(), 0.0);
    const std::shared_ptr<SimulatedWorld> before = sim.world();

    ASSERT_TRUE(sim.reset(9));
    EXPECT_NE(sim.world(), before);
    EXPECT_EQ(sim.info().seed, 9u);
    EXPECT_EQ(sim.nowS(), 0.0);
    // The same faces, in the states they were in.
    EXPECT_EQ(&sim.tracker(), &tracker);
    EXPECT_EQ(tracker.state(), DeviceState::Connected);
    EXPECT_EQ(robot.state(), DeviceState::Enabled);
    // Exactly a fresh world of that seed: same truth, same first samples, same motions.
    SimulatedWorld fresh(sc, 9);
    fresh.connectAndEnable();
    EXPECT_EQ(sim.tipInTracker(), fresh.tipInTracker());
    EXPECT_EQ(sim.joints().alphaDeg, sc.robot.rotationStage.startAlphaDeg);
    for (int i = 0; i < 3; ++i) {
        const auto a = tracker.nextSample(1.0);
        const auto b = fresh.tracker().nextSample(1.0);
        ASSERT_TRUE(a && b);
        EXPECT_TRUE(a->sensorToTracker.isApprox(b->sensorToTracker, 0.0));
        EXPECT_EQ(a->acquiredAtS, b->acquiredAtS);
    }
    ASSERT_TRUE(robot.moveStage(Vector3d(2, 1, 0)).ok());
    ASSERT_TRUE(fresh.robot().moveStage(Vector3d(2, 1, 0)).ok());
    EXPECT_EQ(sim.tipInTracker(), fresh.tipInTracker());
    EXPECT_EQ(sim.nowS(), fresh.clock().nowS());

    // Without a seed: the scenario's own.
    ASSERT_TRUE(sim.reset(std::nullopt));
    EXPECT_EQ(sim.info().seed, sc.seed);
}

TEST(Simulation, StopAndFaultCarryOverAndThePersonIsTheWorlds) {
    Simulation sim(loadScenario("default"));
    (void)sim.tracker().request(DeviceRequest::Connect);
    (void)sim.robot().request(DeviceRequest::Connect);
    (void)sim.robot().request(DeviceRequest::Enable);
    sim.robot().stop();
    EXPECT_EQ(sim.robot().state(), DeviceState::Connected);
    ASSERT_TRUE(sim.reset(3));
    EXPECT_EQ(sim.robot().state(), DeviceState::Connected);  // stopped stays stopped
    (void)sim.robot().request(DeviceRequest::Fault);
    ASSERT_TRUE(sim.reset(3));
    EXPECT_EQ(sim.robot().state(), DeviceState::Fault);

    // The hand-held motions are the present world's.
    sim.beginHandHeldPivot(HandHeldPivotMotion{});
    EXPECT_TRUE(sim.world()->handHeld());
    sim.endHandHeld();
    EXPECT_FALSE(sim.world()->handHeld());
}

TEST(Simulation, PlaybackSpeedAppliesToEveryLaterWorld) {
    Simulation sim(loadScenario("default"));
    EXPECT_FALSE(sim.world()->clock().realTimePacing());
    ASSERT_TRUE(sim.setPlaybackSpeed(50.0));
    EXPECT_TRUE(sim.world()->clock().realTimePacing());
    ASSERT_TRUE(sim.reset(2));
    EXPECT_TRUE(sim.world()->clock().realTimePacing());
    ASSERT_TRUE(sim.setPlaybackSpeed(0.0));
    EXPECT_FALSE(sim.world()->clock().realTimePacing());
    const Status bad = sim.setPlaybackSpeed(-1.0);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.kind(), ErrorKind::BadInput);
}
