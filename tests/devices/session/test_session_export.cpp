// A session log's exports (devices/session/SessionExport.h): the PLUS sequence metafile has the
// MetaIO header, PLUS's per-frame field names, one frame per tracker sample with its status and
// timestamp, and re-reads to the same poses; the CSV tables have their rows.

// GCC 12 warns -Wmaybe-uninitialized inside <regex>'s own std::function when this file is built
// with -O2 and the sanitizers: a false positive in the library headers, not in this test (the
// station's own code reads its files without <regex>). GCC judges a warning by the pragmas in force
// where the header's code is, so this comes before the first include.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "control/core/Text.h"
#include "devices/DeviceFactory.h"
#include "devices/files/ResultsTable.h"
#include "devices/files/ScenarioFile.h"
#include "devices/files/SequenceFile.h"
#include "devices/session/SessionExport.h"
#include "devices/session/SessionLog.h"
#include "devices/session/Station.h"

using namespace vrcm;

namespace {

std::string tempPath(const std::string& name) { return std::string(VRCM_BINARY_DIR) + "/test-session-export-" + name; }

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

int count(const std::string& text, const std::regex& re) {
    return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

}  // namespace

TEST(SessionExport, TheSequenceMetafileHasPlusFieldsOneFramePerSampleAndReReadsToTheSamePoses) {
    Scenario sc = loadScenario("table1-set1");
    sc.tracker.dropoutProbability = 0.05;  // some frames OUT_OF_VIEW
    const SessionLog log = recorded(sc, "seq.jsonl");
    ASSERT_GT(log.samples.size(), 100u);
    const SequenceFile seq = sessionSequence(log);
    const std::string text = sequenceMetafileText(seq);
    const std::size_t n = log.samples.size();

    // The MetaIO header PLUS and Slicer expect, ElementDataFile last.
    EXPECT_EQ(text.rfind("ObjectType = Image\nNDims = 3\n", 0), 0u);
    EXPECT_NE(text.find("\nDimSize = 0 0 " + std::to_string(n) + "\n"), std::string::npos);
    EXPECT_NE(text.find("\nKinds = domain domain list\n"), std::string::npos);
    EXPECT_NE(text.find("\nElementType = MET_UCHAR\n"), std::string::npos);
    EXPECT_EQ(text.substr(text.size() - 24), "ElementDataFile = LOCAL\n");
    // PLUS's per-frame field names, four-digit frame numbers, every frame complete.
    EXPECT_NE(text.find("\nSeq_Frame0000_NeedleToTrackerTransform = "), std::string::npos);
    EXPECT_NE(text.find("\nSeq_Frame0000_NeedleToTrackerTransformStatus = "), std::string::npos);
    EXPECT_NE(text.find("\nSeq_Frame0000_Timestamp = "), std::string::npos);
    EXPECT_EQ(count(text, std::regex("\nSeq_Frame\\d{4,}_NeedleToTrackerTransform = (\\S+ ){15}\\S+\n")), static_cast<int>(n));
    EXPECT_EQ(count(text, std::regex("\nSeq_Frame\\d{4,}_NeedleToTrackerTransformStatus = (OK|OUT_OF_VIEW)\n")),
              static_cast<int>(n));
    EXPECT_EQ(count(text, std::regex("\nSeq_Frame\\d{4,}_NeedleTipToTrackerTransform = ")), static_cast<int>(n));
    EXPECT_EQ(count(text, std::regex("\nSeq_Frame\\d{4,}_Timestamp = ")), static_cast<int>(n));
    EXPECT_NE(text.find("\nNeedleTipToNeedleTransform = "), std::string::npos);

    // Re-read: the same frames, statuses, times and poses.
    const std::string file = tempPath("seq.igs.mha");
    ASSERT_TRUE(saveSequenceMetafile(file, seq));
    Result<SequenceFile> back = loadSequenceMetafile(file);
    ASSERT_TRUE(back) << back.message();
    ASSERT_EQ(back->frames.size(), n);
    const Pose tipToSensor = needleTipToSensor(log.calibration->tool);
    int out = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const LoggedSample& s = log.samples[i];
        const SequenceFrame& f = back->frames[i];
        ASSERT_EQ(f.transforms.size(), 2u);
        EXPECT_EQ(f.transforms[0].name, "NeedleToTracker");
        EXPECT_EQ(f.transforms[1].name, "NeedleTipToTracker");
        EXPECT_EQ(f.timestampS, s.sample.acquiredAtS);
        EXPECT_EQ(f.transforms[0].status, toString(s.sample.status));
        if (i > 0) {
            EXPECT_GT(f.timestampS, back->frames[i - 1].timestampS);
        }
        if (s.sample.status != ToolStatus::Ok) {
            ++out;
            EXPECT_TRUE(f.transforms[0].pose.isApprox(Pose::Identity(), 0.0));
            continue;
        }
        EXPECT_EQ(f.transforms[0].pose.matrix(), s.sample.sensorToTracker.matrix()) << "frame " << i;
        // The needle tip: the calibrated tip of this sensor pose, moved along the axis by the
        // depth inserted so far (0 before the insertion).
        const Pose tip = s.sample.sensorToTracker * tipToSensor;
        EXPECT_NEAR((f.transforms[1].pose.linear() - tip.linear()).norm(), 0.0, 1e-12);
        const double along = (f.transforms[1].pose.translation() - tip.translation()).dot(tip.linear().col(2));
        EXPECT_NEAR((f.transforms[1].pose.translation() - tip.translation() - along * tip.linear().col(2)).norm(), 0.0, 1e-9);
        EXPECT_GE(along, -1e-9);
    }
    EXPECT_GT(out, 0);
    std::remove(file.c_str());

    // Damaged files are refused naming the problem.
    EXPECT_FALSE(parseSequenceMetafile("NDims = 3\n", "x"));
    std::string cut = text.substr(0, text.size() / 2);
    cut = cut.substr(0, cut.rfind('\n') + 1);
    Result<SequenceFile> c = parseSequenceMetafile(cut, "cut.mha");
    ASSERT_FALSE(c);
    EXPECT_NE(c.message().find("ElementDataFile"), std::string::npos);
}

TEST(SessionExport, StepsAndResultTables) {
    const SessionLog log = recorded(loadScenario("table1-set2"), "csv.jsonl");
    const std::string steps = sessionStepsCsv(log);
    EXPECT_EQ(count(steps, std::regex("\n")), static_cast<int>(log.steps.size()) + 1);
    EXPECT_EQ(steps.rfind("step,t_s,phase,action,", 0), 0u);
    Result<std::string> result = sessionResultCsv(log);
    ASSERT_TRUE(result);
    EXPECT_EQ(result->rfind("run,time,scenario,workflow,strategy,heuristic,calibration,status,converged,", 0), 0u);
    EXPECT_NE(result->find(",table1-set2,hybrid,jacobian,cross,simulate,ok,true,"), std::string::npos) << *result;
    // The planner's last columns too: the seed, the plan, the log itself.
    EXPECT_NE(result->find(",seed,entry_x_mm,entry_y_mm,entry_z_mm,target_x_mm,target_y_mm,target_"
                           "z_mm,session_log\n"),
              std::string::npos)
        << *result;
    EXPECT_NE(result->find("," + std::to_string(log.scenario->seed) + "," +
                           exportFigure(log.plan->entryMm.x()) + ","),
              std::string::npos)
        << *result;
    EXPECT_NE(result->find(log.path), std::string::npos) << *result;
    SessionLog cut = log;
    cut.result.reset();
    EXPECT_FALSE(sessionResultCsv(cut));
}
