// The session log (devices/session/SessionLog.h) and its replay (SessionReplay.h): recorded
// through the station builder as every caller records, read back, and replayed decision by
// decision against the controller for every workflow and strategy, noise-free and with seeded
// noise; a modified log is caught at the event that was changed; a truncated log (plain and
// gzip) is read up to the cut; a newer major version is refused, a newer minor one read; the
// file appears only when the run is over; what-if re-runs reproduce the recorded run.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "devices/DeviceFactory.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/SessionLog.h"
#include "devices/session/SessionReplay.h"
#include "devices/session/Station.h"

using namespace vrcm;
namespace fs = std::filesystem;

namespace {

std::string tempPath(const std::string& name) { return std::string(VRCM_BINARY_DIR) + "/test-session-log-" + name; }

std::string readAll(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

void writeAll(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

std::string joined(const std::vector<std::string>& ls) {
    std::string s;
    for (const std::string& l : ls) s += l + "\n";
    return s;
}

Scenario noiseFree(Scenario s) {
    s.tracker.preset = "ideal";
    s.tracker.positionRmsMm = 0.0;
    s.tracker.orientationRmsDeg = 0.0;
    return s;
}

struct Recorded {
    RunResult result;
    std::string path;
};

// One run through the station builder with a recorder, as `vrcm run --record` does it.
Recorded recordRun(const Scenario& sc, const RunParameters& p, const std::string& path, unsigned long long seed,
                   CalibrationSource calibration = CalibrationSource::simulate(),
                   const std::function<void(PreparedRun&, const StepEvent&)>& onEvent = {}) {
    DeviceContext ctx;
    ctx.scenario = sc;
    ctx.seed = seed;
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", ctx).value();
    SessionLogContext lc;
    lc.program = "test";
    lc.version = "0";
    lc.scenario = sc;
    std::remove(path.c_str());  // one a failed earlier run left
    std::unique_ptr<SessionRecorder> rec = SessionRecorder::open(path, lc).value();
    StationSetup setup = StationSetup::forScenario(sc, p);
    setup.calibration = calibration;
    setup.seed = seed;
    setup.observers.push_back(rec.get());
    PreparedRun run = prepareRun(*devices, setup).value();
    EXPECT_TRUE(fs::exists(rec->recordingPath()));
    EXPECT_FALSE(fs::exists(path));
    Recorded out;
    out.result = run.run([&](const StepEvent& e) {
        if (onEvent) onEvent(run, e);
    });
    devices->disconnect();
    EXPECT_TRUE(rec->commit()) << rec->status().message();
    EXPECT_FALSE(fs::exists(rec->recordingPath()));
    out.path = path;
    return out;
}

}  // namespace

TEST(SessionLog, RecordThenReplayReproducesEveryDecisionForEveryWorkflowAndStrategy) {
    const Scenario noisy = loadScenario("table1-set1");  // fob-2004: 2.54 mm, 0.5 deg RMS
    int runs = 0;
    for (const Scenario& sc : {noiseFree(noisy), noisy}) {
        for (WorkflowKind w : allWorkflows()) {
            for (const auto& s : allStrategies()) {
                RunParameters p;
                p.workflow = w;
                p.strategy = s;
                const std::string path = tempPath(std::to_string(runs++) + ".jsonl");
                const Recorded rec = recordRun(sc, p, path, 7);
                SCOPED_TRACE(std::string(toString(w)) + " " + toString(s) + " " + sc.tracker.preset);
                Result<SessionLog> log = readSessionLog(path);
                ASSERT_TRUE(log) << log.message();
                EXPECT_FALSE(log->truncated);
                EXPECT_EQ(log->major, kSessionLogMajor);
                // What the log holds is what the run did.
                ASSERT_TRUE(log->result);
                EXPECT_EQ(log->result->status, rec.result.status);
                EXPECT_EQ(log->result->steps.rotation, rec.result.steps.rotation);
                EXPECT_EQ(log->result->finalAngleErrorDeg, rec.result.finalAngleErrorDeg);
                EXPECT_EQ(static_cast<int>(log->samples.size()), rec.result.steps.samples);
                EXPECT_EQ(static_cast<int>(log->readings.size()), rec.result.steps.readings);
                int motions = 0;
                for (const LoggedMotion& m : log->motions) motions += m.motion.command.kind != RequestKind::ReadTracker;
                EXPECT_EQ(motions, rec.result.steps.rotation + rec.result.steps.translation + rec.result.steps.insertion);
                ASSERT_TRUE(log->calibration);
                EXPECT_TRUE(log->calibration->pivotRmsErrorMm.has_value());
                EXPECT_FALSE(log->calibration->createdUtc.empty());
                ASSERT_TRUE(log->scenario);
                EXPECT_EQ(log->scenario->name, sc.name);
                ASSERT_FALSE(log->steps.empty());
                EXPECT_TRUE(log->steps.back().step.finished);
                EXPECT_TRUE(log->steps.back().haveJoints);
                // Today's controller decides every recorded command the same.
                Result<ReplayReport> rep = replayDecisions(*log);
                ASSERT_TRUE(rep) << rep.message();
                EXPECT_TRUE(rep->identical()) << describeRequest(rep->divergence->expected) << " vs "
                                              << describeRequest(rep->divergence->actual) << " at event "
                                              << rep->divergence->event;
                EXPECT_GT(rep->decisions, 3);
                EXPECT_EQ(rep->checked, rep->decisions);
                std::remove(path.c_str());
            }
        }
    }
}

TEST(SessionLog, AModifiedLogIsCaughtAtTheRightEvent) {
    const Scenario sc = loadScenario("table1-set2");
    RunParameters p;  // hybrid, jacobian
    const std::string path = tempPath("modified.jsonl");
    recordRun(sc, p, path, 3);
    const SessionLog original = readSessionLog(path).value();
    ASSERT_TRUE(replayDecisions(original)->identical());
    const std::vector<std::string> ls = lines(readAll(path));

    // A reading from the second half moved by 0.5 mm, one the workflow translates on (a rotation
    // follows the needle's direction, a verification reads again): the decision after it diverges.
    const LoggedReading* moved = nullptr;
    int nextDecision = -1;
    for (std::size_t i = original.readings.size() / 2; i < original.readings.size() && !moved; ++i)
        for (const LoggedDecision& d : original.decisions)
            if (d.event > original.readings[i].event) {
                if (d.request.kind == RequestKind::MoveStage) {
                    moved = &original.readings[i];
                    nextDecision = d.event;
                }
                break;
            }
    ASSERT_NE(moved, nullptr);
    const LoggedReading& r = *moved;
    ASSERT_GT(nextDecision, r.event);
    {
        std::vector<std::string> changed = ls;
        nlohmann::json j = nlohmann::json::parse(changed[static_cast<std::size_t>(r.event)]);
        j["pose"][3] = j["pose"][3].get<double>() + 0.5;
        changed[static_cast<std::size_t>(r.event)] = j.dump();
        writeAll(path, joined(changed));
        Result<ReplayReport> rep = replayDecisions(readSessionLog(path).value());
        ASSERT_TRUE(rep) << rep.message();
        ASSERT_FALSE(rep->identical());
        EXPECT_EQ(rep->divergence->event, nextDecision);
        EXPECT_EQ(rep->divergence->phase, original.decisions[static_cast<std::size_t>(rep->divergence->decision)].phase);
    }
    // A recorded rotation command changed: caught at exactly that decision, with both commands.
    const LoggedDecision* rot = nullptr;
    for (const LoggedDecision& d : original.decisions)
        if (d.request.kind == RequestKind::Rotate && d.number > 3) {
            rot = &d;
            break;
        }
    ASSERT_NE(rot, nullptr);
    {
        std::vector<std::string> changed = ls;
        nlohmann::json j = nlohmann::json::parse(changed[static_cast<std::size_t>(rot->event)]);
        j["request"]["d_alpha_deg"] = j["request"]["d_alpha_deg"].get<double>() + 1e-3;
        changed[static_cast<std::size_t>(rot->event)] = j.dump();
        writeAll(path, joined(changed));
        Result<ReplayReport> rep = replayDecisions(readSessionLog(path).value());
        ASSERT_TRUE(rep) << rep.message();
        ASSERT_FALSE(rep->identical());
        EXPECT_EQ(rep->divergence->event, rot->event);
        EXPECT_EQ(rep->divergence->decision, rot->number);
        EXPECT_EQ(rep->divergence->field, "d_alpha_deg");
        EXPECT_EQ(rep->divergence->actual.dAlphaDeg, rot->request.dAlphaDeg);
        EXPECT_EQ(rep->checked, rot->number);
    }
    // A tolerance larger than the change lets it pass (the comparison is relative + absolute).
    {
        Result<ReplayReport> rep = replayDecisions(readSessionLog(path).value(), 1e-2);
        ASSERT_TRUE(rep);
        EXPECT_TRUE(rep->identical());
    }
    std::remove(path.c_str());
}

TEST(SessionLog, ATruncatedLogIsReadUpToTheTruncation) {
    const Scenario sc = loadScenario("table1-set1");
    RunParameters p;
    p.workflow = WorkflowKind::VirtualRcm;
    for (const std::string name : {"cut.jsonl", "cut.jsonl.gz"}) {
        const std::string path = tempPath(name);
        recordRun(sc, p, path, 5);
        const SessionLog whole = readSessionLog(path).value();
        ASSERT_GT(whole.decisions.size(), 10u);
        std::string bytes = readAll(path);
        if (name.size() > 3 && name.substr(name.size() - 3) == ".gz") {
            // A crash: the compressed stream stops in the middle, without its trailer.
            bytes.resize(bytes.size() * 2 / 3);
            writeAll(path, bytes);
            Result<SessionLog> cut = readSessionLog(path);
            ASSERT_TRUE(cut) << cut.message();
            EXPECT_TRUE(cut->truncated);
            EXPECT_LT(cut->lines, whole.lines);
            EXPECT_GT(cut->lines, whole.lines / 3);
            Result<ReplayReport> rep = replayDecisions(*cut);
            ASSERT_TRUE(rep) << rep.message();
            EXPECT_TRUE(rep->identical());
            EXPECT_TRUE(rep->truncated);
            EXPECT_EQ(rep->checked, static_cast<int>(cut->decisions.size()));
            EXPECT_FALSE(cut->result);
        } else {
            // Cut in the middle of a line, as a power loss leaves it.
            const std::vector<std::string> ls = lines(bytes);
            const std::size_t keep = ls.size() / 2;
            std::string text;
            for (std::size_t i = 0; i < keep; ++i) text += ls[i] + "\n";
            text += ls[keep].substr(0, ls[keep].size() / 2);
            writeAll(path, text);
            Result<SessionLog> cut = readSessionLog(path);
            ASSERT_TRUE(cut) << cut.message();
            EXPECT_TRUE(cut->truncated);
            EXPECT_EQ(cut->order.size(), keep);
            EXPECT_EQ(cut->lines, static_cast<int>(keep + 1));
            int decisions = 0;
            for (const LoggedDecision& d : whole.decisions) decisions += d.event < static_cast<int>(keep);
            EXPECT_EQ(static_cast<int>(cut->decisions.size()), decisions);
            Result<ReplayReport> rep = replayDecisions(*cut);
            ASSERT_TRUE(rep);
            EXPECT_TRUE(rep->identical());
            EXPECT_EQ(rep->checked, decisions);
            // The same cut line in the middle of the file is not a truncation but damage.
            std::vector<std::string> damaged = ls;
            damaged[keep] = ls[keep].substr(0, ls[keep].size() / 2);
            writeAll(path, joined(damaged));
            Result<SessionLog> bad = readSessionLog(path);
            ASSERT_FALSE(bad);
            EXPECT_EQ(bad.error().kind, ErrorKind::BadInput);
            EXPECT_NE(bad.message().find(path + ":" + std::to_string(keep + 1) + ":"), std::string::npos) << bad.message();
        }
        std::remove(path.c_str());
    }
}

TEST(SessionLog, VersionsAndForeignFiles) {
    const Scenario sc = loadScenario("default");
    const std::string path = tempPath("versions.jsonl");
    recordRun(sc, RunParameters{}, path, 1, CalibrationSource::ideal());
    std::vector<std::string> ls = lines(readAll(path));
    nlohmann::json header = nlohmann::json::parse(ls[0]);
    EXPECT_EQ(header["schema"], "vrcm-session-log");
    EXPECT_EQ(header["version"], "1.1");

    // A newer major version: refused, saying so.
    header["version"] = "2.0";
    std::vector<std::string> newer = ls;
    newer[0] = header.dump();
    writeAll(path, joined(newer));
    Result<SessionLog> refused = readSessionLog(path);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.message().find("version 2.0 is newer than this vrcm reads (1.x)"), std::string::npos)
        << refused.message();

    // A newer minor version with an event type and a field this reader does not know: read.
    header["version"] = "1.4";
    newer[0] = header.dump();
    nlohmann::json extra = {{"type", "safety.violation"}, {"seq", 0}, {"t", 1.5}, {"rule", "excursion"}};
    std::vector<std::string> withExtra(newer.begin(), newer.begin() + 5);
    extra["seq"] = 5;
    withExtra.push_back(extra.dump());
    for (std::size_t i = 5; i < newer.size(); ++i) {
        nlohmann::json j = nlohmann::json::parse(newer[i]);
        j["seq"] = i + 1;
        j["added_in_1_4"] = true;
        withExtra.push_back(j.dump());
    }
    writeAll(path, joined(withExtra));
    Result<SessionLog> read = readSessionLog(path);
    ASSERT_TRUE(read) << read.message();
    EXPECT_EQ(read->minor, 4);
    ASSERT_EQ(read->others.size(), 1u);
    EXPECT_EQ(read->others[0].type, "safety.violation");
    EXPECT_EQ(read->others[0].event, 5);
    EXPECT_TRUE(replayDecisions(*read)->identical());

    // Not a session log at all; a line missing.
    writeAll(path, "{\"name\": \"table1-set1\"}\n");
    Result<SessionLog> foreign = readSessionLog(path);
    ASSERT_FALSE(foreign);
    EXPECT_NE(foreign.message().find("not a session log"), std::string::npos);
    std::vector<std::string> missing = ls;
    missing.erase(missing.begin() + 7);
    writeAll(path, joined(missing));
    Result<SessionLog> gap = readSessionLog(path);
    ASSERT_FALSE(gap);
    EXPECT_NE(gap.message().find(":8: 'seq' is not 7"), std::string::npos) << gap.message();
    Result<SessionLog> none = readSessionLog(tempPath("does-not-exist.jsonl"));
    ASSERT_FALSE(none);
    EXPECT_EQ(none.error().kind, ErrorKind::Io);
    std::remove(path.c_str());
}

TEST(SessionLog, OperatorActionsAndExtensionEventsAreRecorded) {
    const Scenario sc = loadScenario("table1-set1");
    const std::string path = tempPath("operator.jsonl");
    RunParameters p;
    int steps = 0;
    const Recorded rec = recordRun(sc, p, path, 2, CalibrationSource::ideal(), [&](PreparedRun& run, const StepEvent&) {
        if (++steps == 6) {
            run.session()->noteOperator(OperatorAction::Pause);
            run.session()->publish("supervisor.note", R"({"value_mm": 1.25, "rule": "demo"})");
            run.session()->noteOperator(OperatorAction::Resume);
        }
        if (steps == 12) run.requestStop();
    });
    EXPECT_EQ(rec.result.status, RunStatus::Stopped);
    const SessionLog log = readSessionLog(path).value();
    ASSERT_EQ(log.operators.size(), 3u);
    EXPECT_EQ(log.operators[0].action, OperatorAction::Pause);
    EXPECT_EQ(log.operators[1].action, OperatorAction::Resume);
    EXPECT_EQ(log.operators[2].action, OperatorAction::Stop);
    ASSERT_EQ(log.others.size(), 1u);
    const nlohmann::json note = nlohmann::json::parse(log.others[0].json);
    EXPECT_EQ(note["type"], "supervisor.note");
    EXPECT_EQ(note["value_mm"], 1.25);
    ASSERT_TRUE(log.result);
    EXPECT_EQ(log.result->status, RunStatus::Stopped);
    // The decisions before the stop are all the controller's.
    Result<ReplayReport> rep = replayDecisions(log);
    ASSERT_TRUE(rep);
    EXPECT_TRUE(rep->identical());
    EXPECT_GT(rep->checked, 3);
    std::remove(path.c_str());
}

TEST(SessionLog, ARefusedCalibrationIsRecordedAndAnAbandonedLogLeavesNothing) {
    const Scenario sc = loadScenario("table1-set2");
    const std::string path = tempPath("refused.jsonl");
    DeviceContext ctx;
    ctx.scenario = sc;
    std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", ctx).value();
    std::unique_ptr<SessionRecorder> rec = SessionRecorder::open(path, SessionLogContext{}).value();
    StationSetup setup = StationSetup::forScenario(sc, RunParameters{});
    setup.calibrationOptions.autoThresholds = false;
    setup.calibrationOptions.pivot.maxRmsErrorMm = 1e-6;
    setup.observers.push_back(rec.get());
    const StationRun run = runStation(*devices, setup).value();
    EXPECT_EQ(run.result.status, RunStatus::CalibrationFailed);
    ASSERT_TRUE(rec->commit());
    const SessionLog log = readSessionLog(path).value();
    ASSERT_TRUE(log.calibration);
    EXPECT_FALSE(log.calibration->ok);
    EXPECT_NE(log.calibration->reason.find("pivot"), std::string::npos);
    ASSERT_TRUE(log.result);
    EXPECT_EQ(log.result->status, RunStatus::CalibrationFailed);
    EXPECT_TRUE(log.decisions.empty());
    EXPECT_TRUE(replayDecisions(log)->identical());
    std::remove(path.c_str());

    std::unique_ptr<SessionRecorder> gone = SessionRecorder::open(path, SessionLogContext{}).value();
    EXPECT_TRUE(fs::exists(gone->recordingPath()));
    gone->abandon();
    EXPECT_FALSE(fs::exists(gone->recordingPath()));
    EXPECT_FALSE(fs::exists(path));
    Result<std::unique_ptr<SessionRecorder>> nowhere = SessionRecorder::open("/nonexistent-dir/x.jsonl", {});
    ASSERT_FALSE(nowhere);
    EXPECT_EQ(nowhere.error().kind, ErrorKind::Io);
}

TEST(SessionLog, CompressedLogsHoldTheSameEvents) {
    const Scenario sc = loadScenario("table1-set1");
    RunParameters p;
    recordRun(sc, p, tempPath("plain.jsonl"), 4);
    recordRun(sc, p, tempPath("packed.jsonl.gz"), 4);
    const SessionLog a = readSessionLog(tempPath("plain.jsonl")).value();
    const SessionLog b = readSessionLog(tempPath("packed.jsonl.gz")).value();
    EXPECT_FALSE(b.truncated);
    ASSERT_EQ(a.order.size(), b.order.size());
    ASSERT_EQ(a.readings.size(), b.readings.size());
    for (std::size_t i = 0; i < a.readings.size(); ++i)
        EXPECT_TRUE(a.readings[i].reading.sensorToTracker.isApprox(b.readings[i].reading.sensorToTracker, 0.0));
    const auto size = [](const std::string& f) { return fs::file_size(tempPath(f)); };
    EXPECT_LT(size("packed.jsonl.gz") * 2, size("plain.jsonl"));
    std::remove(tempPath("plain.jsonl").c_str());
    std::remove(tempPath("packed.jsonl.gz").c_str());
}

TEST(SessionLog, WhatIfReRunsTheRecordedSimulatedRun) {
    const Scenario sc = loadScenario("table1-set2");
    RunParameters p;
    const std::string path = tempPath("whatif.jsonl");
    const Recorded rec = recordRun(sc, p, path, 9);
    const SessionLog log = readSessionLog(path).value();
    Result<WhatIfReport> w = whatIf(log, {{"strategy", "fixed"}, {"sensing.samples", "16"}});
    ASSERT_TRUE(w) << w.message();
    // The re-run with the recorded settings is the recorded run.
    EXPECT_EQ(w->rerun.status, rec.result.status);
    EXPECT_EQ(w->rerun.steps.rotation, rec.result.steps.rotation);
    EXPECT_NEAR(w->rerun.finalAngleErrorDeg, rec.result.finalAngleErrorDeg, 1e-9);
    EXPECT_NEAR(w->rerun.finalTargetDisplacementMm, rec.result.finalTargetDisplacementMm, 1e-9);
    EXPECT_TRUE(w->notes.empty()) << w->notes.front();
    // The what-if is the other strategy, with its own number of steps.
    EXPECT_EQ(w->whatIf.strategy, *strategyFromString("fixed"));
    EXPECT_EQ(w->whatIfParams.sensing.samples, 16);
    EXPECT_NE(w->whatIf.steps.rotation, rec.result.steps.rotation);
    EXPECT_EQ(w->seed, 9u);
    // Unknown keys and values are refused naming them.
    Result<WhatIfReport> bad = whatIf(log, {{"strategie", "fixed"}});
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.message().find("'strategie'"), std::string::npos);
    Result<WhatIfReport> range = whatIf(log, {{"sensing.samples", "0"}});
    ASSERT_FALSE(range);
    EXPECT_NE(range.message().find("sensing.samples"), std::string::npos);
    std::remove(path.c_str());
}

// The log records the parameters the run used, after the calibration they may be resolved from,
// and what was asked for where that differs: replay decides on the values the run decided on,
// and a what-if re-run starts from what was asked for (so its own calibration resolves them).
TEST(SessionLog, TheParametersAreRecordedAsTheRunUsedThem) {
    Scenario sc = loadScenario("table1-set1");
    sc.tracker = trackerPreset("fob-2004-field");  // jitter correlated in time
    ASSERT_GT(sc.tracker.jitterCorrelationS, 0.0);
    RunParameters p;
    p.workflow = WorkflowKind::Hybrid;
    ASSERT_LT(p.sensing.jitterCorrelationS, 0.0);  // "from the tracker model"
    const std::string path = tempPath("resolved.jsonl");
    recordRun(sc, p, path, 5);
    const SessionLog log = readSessionLog(path).value();
    ASSERT_TRUE(log.params && log.requestedParams);
    EXPECT_EQ(log.params->sensing.jitterCorrelationS, sc.tracker.jitterCorrelationS);
    EXPECT_EQ(log.requestedParams->sensing.jitterCorrelationS, p.sensing.jitterCorrelationS);
    EXPECT_EQ(log.requestedParams->workflow, WorkflowKind::Hybrid);
    int calibrationAt = -1, parametersAt = -1;
    for (int k = 0; k < static_cast<int>(log.order.size()); ++k) {
        if (log.order[k].kind == SessionLog::Kind::Calibration) calibrationAt = k;
        if (log.order[k].kind == SessionLog::Kind::Parameters) parametersAt = k;
    }
    EXPECT_GT(calibrationAt, 0);
    EXPECT_GT(parametersAt, calibrationAt);
    const std::string text = readAll(path);
    EXPECT_NE(text.find("\"requested\":{\"sensing.jitterCorrelationS\":-1"), std::string::npos)
        << text.substr(0, 3000);
    Result<ReplayReport> rep = replayDecisions(log);
    ASSERT_TRUE(rep) << rep.message();
    EXPECT_TRUE(rep->identical());
    std::remove(path.c_str());
}
