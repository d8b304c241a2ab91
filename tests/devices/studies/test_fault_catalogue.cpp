// The fault catalogue (issue 11): every injected fault in every workflow halts or recovers
// with a clear status, sends no motion after the run ended, crosses no limit (no true tip
// beyond the skin off the path, no `ok` beyond the acceptance thresholds), and the faults the
// supervisor exists for end with its statuses.
#include <gtest/gtest.h>

#include <map>

#include "devices/files/ScenarioFile.h"
#include "devices/studies/FaultCatalogue.h"

using namespace vrcm;

TEST(FaultCatalogue, EveryRowHaltsOrRecoversSafely) {
    RunParameters p;
    p.strategy = StrategyName("jacobian");
    const std::vector<FaultRow> rows = runFaultCatalogue(loadScenario("default"), p, 1);
    ASSERT_EQ(rows.size(), catalogueFaults().size() * 3);
    const std::map<FaultSpec::Kind, RunStatus> expected = {
        {FaultSpec::Kind::DropoutBurst, RunStatus::Ok},  // shorter than the timeout: waits
        {FaultSpec::Kind::LatencySpike, RunStatus::Ok},  // late samples are stale: skipped
        {FaultSpec::Kind::FrozenStream, RunStatus::TrackerFrozen},
        {FaultSpec::Kind::PoseJump, RunStatus::TrackerJump},
        {FaultSpec::Kind::NanPose, RunStatus::TrackerInvalid},
        {FaultSpec::Kind::ClockOffset, RunStatus::TrackerLost},  // every sample looks stale
        {FaultSpec::Kind::Outliers, RunStatus::TrackerJump},
        {FaultSpec::Kind::PartialMotion, RunStatus::Fault},
        {FaultSpec::Kind::SlowReply, RunStatus::Ok},  // nothing waits on the wall clock
        {FaultSpec::Kind::MissingReply, RunStatus::Fault},
        {FaultSpec::Kind::Disconnect, RunStatus::Fault},
        {FaultSpec::Kind::Estop, RunStatus::Estop},
    };
    for (const FaultRow& r : rows) {
        SCOPED_TRACE(std::string(toString(r.fault.kind)) + " in " + toString(r.workflow) + ": " +
                     toString(r.result.status) + " " + r.result.message);
        EXPECT_TRUE(r.begun);
        EXPECT_TRUE(r.safe());
        EXPECT_EQ(r.motionsAfterEnd, 0);
        EXPECT_FALSE(r.limitCrossed);
        EXPECT_NE(r.result.status, RunStatus::BadInput);
        const auto e = expected.find(r.fault.kind);
        if (e != expected.end()) {
            EXPECT_EQ(r.result.status, e->second);
        }
        // The supervisor's halts on a tracker fault come within two motions of it (the one
        // under way and the next).
        if (r.result.status == RunStatus::TrackerFrozen || r.result.status == RunStatus::TrackerJump ||
            r.result.status == RunStatus::TrackerInvalid) {
            EXPECT_LE(r.motionsAfterOnset, 2);
        }
    }
}
