// File > Open session's logic (app/planner/logic/SessionReviewLogic.h) without a display: a run
// recorded by the planner plays back as the live views were drawn (the same plot samples, search
// path, trail and insertion, update for update), the cursor moves by time, frame, step and play,
// a bad or newer file is refused with the open session kept, a cut log opens up to its cut, and
// a job that starts closes the review.
#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTemporaryDir>
#include <cmath>
#include <fstream>
#include <sstream>

#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "tests/app/planner/logic/LogicTestSupport.h"

using namespace vrcm;
using vrcm::testing::waitFor;

namespace {

bool sameNumber(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || std::abs(a - b) <= 1e-9;
}

// Two updates show the same thing.
void expectSame(const ProgressUpdate& live, const ProgressUpdate& replay, std::size_t k) {
    ASSERT_EQ(live.sample.has_value(), replay.sample.has_value()) << "update " << k;
    if (live.sample) {
        EXPECT_EQ(live.sample->motions, replay.sample->motions) << "update " << k;
        EXPECT_TRUE(sameNumber(live.sample->heuristic, replay.sample->heuristic)) << "update " << k;
        EXPECT_TRUE(sameNumber(live.sample->angleErrorDeg, replay.sample->angleErrorDeg))
            << "update " << k;
        EXPECT_TRUE(sameNumber(live.sample->tipToEntryMm, replay.sample->tipToEntryMm))
            << "update " << k;
    }
    ASSERT_EQ(live.pathPointDeg.has_value(), replay.pathPointDeg.has_value()) << "update " << k;
    if (live.pathPointDeg) {
        EXPECT_LT((*live.pathPointDeg - *replay.pathPointDeg).norm(), 1e-9) << "update " << k;
    }
    ASSERT_EQ(live.pathStartDeg.has_value(), replay.pathStartDeg.has_value()) << "update " << k;
    if (live.pathStartDeg) {
        EXPECT_LT((*live.pathStartDeg - *replay.pathStartDeg).norm(), 1e-9) << "update " << k;
    }
    ASSERT_EQ(live.trailPointMm.has_value(), replay.trailPointMm.has_value()) << "update " << k;
    if (live.trailPointMm) {
        EXPECT_LT((*live.trailPointMm - *replay.trailPointMm).norm(), 1e-9) << "update " << k;
    }
    ASSERT_EQ(live.insertionDepthMm.has_value(), replay.insertionDepthMm.has_value())
        << "update " << k;
    if (live.insertionDepthMm) {
        EXPECT_TRUE(sameNumber(*live.insertionDepthMm, *replay.insertionDepthMm)) << "update " << k;
    }
}

struct RecordedRun {
    PlannerLogic logic;
    vrcm::testing::LogLines log{logic};
    QTemporaryDir dir;
    std::string path;
    std::vector<ProgressUpdate> live;  // what the live display was given, in order
    RunRecord record;

    explicit RecordedRun(const char* workflow) {
        logic.devices().setPlaybackSpeed(0.0);
        EXPECT_TRUE(logic.openScenario("default").ok());
        logic.run().setSessionsFolder(dir.filePath("sessions").toStdString());
        EXPECT_TRUE(logic.calibration().setIdealSelected(true).ok());
        RunChoice c = logic.run().choice();
        c.workflow = workflow;
        c.confirmInsertion = false;
        logic.run().setChoice(c);
        QSignalSpy finished(&logic.run(), &RunLogic::finished);
        const Status s = logic.run().start();
        EXPECT_TRUE(s.ok()) << s.message();
        path = logic.run().sessionLogPath();
        // The display's part: the updates as they come, and those handed over at the end.
        QObject::connect(&logic.run(), &RunLogic::finished, [this] {
            for (ProgressUpdate& u : logic.run().takeUpdates()) live.push_back(u);
        });
        EXPECT_TRUE(waitFor([&] {
            for (ProgressUpdate& u : logic.run().takeUpdates()) live.push_back(u);
            return finished.count() == 1;
        }));
        if (!finished.isEmpty()) record = finished.first().at(0).value<RunRecord>();
    }
};

}  // namespace

TEST(SessionReview, ARecordedRunPlaysBackAsTheLiveViewsDrewIt) {
    for (const char* workflow : {"hybrid", "virtual-rcm"}) {
        SCOPED_TRACE(workflow);
        RecordedRun rec(workflow);
        ASSERT_EQ(rec.record.result.status, RunStatus::Ok) << rec.record.result.message;
        ASSERT_FALSE(rec.live.empty());
        SessionReviewLogic& review = rec.logic.review();
        QSignalSpy moved(&review, &SessionReviewLogic::cursorMoved);
        ASSERT_TRUE(rec.logic.openSession(rec.path).ok());
        ASSERT_TRUE(review.active());
        EXPECT_TRUE(rec.log.contains("Session " + rec.path + " opened: "));
        const int frames = review.player().frames();
        ASSERT_EQ(static_cast<std::size_t>(frames), rec.live.size())
            << "one frame per step event the view was given";
        EXPECT_EQ(review.player().frame(), -1) << "it opens at the session's start";
        EXPECT_EQ(review.positionText().rfind("Frame 0 of " + std::to_string(frames), 0), 0u)
            << review.positionText();
        EXPECT_TRUE(review.takeUpdates().reset);

        // The end: every update as the live run gave it, the needle where the run left it.
        review.seekTime(review.player().durationS());
        EXPECT_EQ(review.player().frame(), frames - 1);
        SessionReviewLogic::Updates all = review.takeUpdates();
        EXPECT_FALSE(all.reset) << "forward from the start appends";
        ASSERT_EQ(all.updates.size(), rec.live.size());
        for (std::size_t k = 0; k < all.updates.size(); ++k)
            expectSame(rec.live[k], all.updates[k], k);
        const StepEvent& last = review.player().log().steps.back().step;
        ASSERT_TRUE(last.haveTruth);
        ASSERT_TRUE(review.needle().has_value());
        EXPECT_LT((review.needle()->tipMm - last.trueTipMm).norm(), 1e-9);
        EXPECT_NE(review.progress().stepsText().find(
                      std::to_string(rec.record.result.steps.rotation) + " rotation"),
                  std::string::npos)
            << review.progress().stepsText();

        // Back to a frame in the middle: rebuilt from the start, the same prefix.
        const int mid = frames / 2;
        review.seekFrame(mid);
        SessionReviewLogic::Updates back = review.takeUpdates();
        EXPECT_TRUE(back.reset);
        ASSERT_EQ(back.updates.size(), static_cast<std::size_t>(mid + 1));
        for (std::size_t k = 0; k < back.updates.size(); ++k)
            expectSame(rec.live[k], back.updates[k], k);
        EXPECT_DOUBLE_EQ(review.player().timeS(), review.player().frameTimeS(mid));
        // One step forward appends one update; one back rebuilds.
        review.stepForward();
        SessionReviewLogic::Updates one = review.takeUpdates();
        EXPECT_FALSE(one.reset);
        ASSERT_EQ(one.updates.size(), 1u);
        expectSame(rec.live[static_cast<std::size_t>(mid + 1)], one.updates[0], mid + 1);
        review.stepBack();
        EXPECT_EQ(review.player().frame(), mid);
        EXPECT_TRUE(review.takeUpdates().reset);
        EXPECT_GT(moved.count(), 4);

        // Play at a high speed: the cursor runs to the end and stops there.
        QSignalSpy playing(&review, &SessionReviewLogic::playingChanged);
        review.play(1000.0);
        EXPECT_TRUE(review.playing());
        ASSERT_TRUE(waitFor([&] { return !review.playing(); }));
        EXPECT_EQ(review.player().frame(), frames - 1);
        ASSERT_EQ(playing.count(), 2);
        EXPECT_TRUE(playing.at(0).at(0).toBool());
        EXPECT_FALSE(playing.at(1).at(0).toBool());
        // At the end, play starts over from the beginning.
        review.play(1000.0);
        EXPECT_TRUE(review.takeUpdates().reset);
        review.pause();
        EXPECT_FALSE(review.playing());
    }
}

TEST(SessionReview, ABadFileIsRefusedAndTheOpenSessionStays) {
    RecordedRun rec("align-move");
    ASSERT_EQ(rec.record.result.status, RunStatus::Ok);
    SessionReviewLogic& review = rec.logic.review();
    ASSERT_TRUE(rec.logic.openSession(rec.path).ok());
    review.seekFrame(2);
    const int frame = review.player().frame();

    const std::string junk = rec.dir.filePath("junk.jsonl").toStdString();
    std::ofstream(junk) << "this is not a session log\n{}\n";
    const Status bad = rec.logic.openSession(junk);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().kind, ErrorKind::BadInput);
    EXPECT_NE(bad.message().find("junk.jsonl"), std::string::npos) << bad.message();
    EXPECT_TRUE(rec.log.contains("Cannot open the session: "));
    EXPECT_TRUE(review.active());
    EXPECT_EQ(review.path(), rec.path);
    EXPECT_EQ(review.player().frame(), frame);

    // A newer major version is named as such.
    std::ifstream in(rec.path);
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::string from = "\"version\":\"1.";
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << s.substr(0, 200);
    s.replace(at, from.size(), "\"version\":\"9.");
    const std::string newer = rec.dir.filePath("newer.jsonl").toStdString();
    std::ofstream(newer) << s;
    const Status refused = rec.logic.openSession(newer);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("newer"), std::string::npos) << refused.message();
    EXPECT_EQ(review.path(), rec.path);

    // Missing file: Io naming it.
    const Status missing = rec.logic.openSession(rec.dir.filePath("none.jsonl").toStdString());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.message().find("none.jsonl"), std::string::npos) << missing.message();

    // A log a crash cut (its last line half written) opens up to the cut, and says so.
    std::string cut = text.str();
    cut.resize(cut.size() - 40);
    const std::string cutPath = rec.dir.filePath("cut.jsonl").toStdString();
    std::ofstream(cutPath) << cut;
    ASSERT_TRUE(rec.logic.openSession(cutPath).ok());
    EXPECT_TRUE(review.truncated());
    EXPECT_NE(review.descriptionText().find("last line cut"), std::string::npos)
        << review.descriptionText();
    EXPECT_NE(review.descriptionText().find("no result"), std::string::npos)
        << review.descriptionText();
}

TEST(SessionReview, AJobThatStartsClosesTheReviewAndNoneOpensDuringOne) {
    RecordedRun rec("align-move");
    ASSERT_EQ(rec.record.result.status, RunStatus::Ok);
    SessionReviewLogic& review = rec.logic.review();
    ASSERT_TRUE(rec.logic.openSession(rec.path).ok());
    QSignalSpy closed(&review, &SessionReviewLogic::closed);
    QSignalSpy finished(&rec.logic.run(), &RunLogic::finished);
    ASSERT_TRUE(rec.logic.run().start().ok());
    EXPECT_EQ(closed.count(), 1);
    EXPECT_FALSE(review.active());
    EXPECT_TRUE(rec.log.contains("Session review closed (a run or calibration started)"));
    if (rec.logic.jobs().busy()) {
        const Status s = rec.logic.openSession(rec.path);
        EXPECT_FALSE(s.ok());
        EXPECT_EQ(s.error().kind, ErrorKind::Refused);
        EXPECT_FALSE(review.active());
    }
    ASSERT_TRUE(waitFor([&] { return finished.count() == 1; }));
    // A new plan closes it too: the views show the plan being edited.
    ASSERT_TRUE(rec.logic.openSession(rec.path).ok());
    Plan p = rec.logic.planning().plan();
    p.targetMm.x() += 1.0;
    rec.logic.setPlan(p);
    EXPECT_FALSE(review.active());
    EXPECT_TRUE(rec.log.contains("Session review closed (the plan changed)"));
}
