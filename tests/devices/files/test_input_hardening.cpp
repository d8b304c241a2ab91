// Hostile input to the files (issue 11, "Inputs"): nesting, NUL bytes, duplicate keys, keys
// that would break a message across lines, numbers outside the documented ranges (the
// simulator must never be made to hang or overflow), and the calibration file's types and
// ranges. Every refusal is one BadInput line naming the field.

// GCC 12 warns -Wmaybe-uninitialized inside <regex>'s own std::function when this file is built
// with -O2 and the sanitizers: a false positive in the library headers, not in this test (the
// station's own code reads its files without <regex>). GCC judges a warning by the pragmas in force
// where the header's code is, so this comes before the first include.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/files/StrictJson.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

const std::string kMinimal = R"({"name": "m", "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50]}})";

std::string withTop(const std::string& member) {
    return R"({"name": "m", "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50]}, )" + member + "}";
}

std::string scenarioRefusal(const std::string& json) {
    try {
        parseScenario(json, "t.json");
    } catch (const Failure& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        return e.what();
    }
    return "(accepted)";
}

void expectOneLine(const std::string& msg) {
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\r'), std::string::npos) << msg;
    EXPECT_LT(msg.size(), 400u) << msg;
}

#define EXPECT_SCENARIO_REFUSED(json, fragment)                                      \
    do {                                                                             \
        const std::string msg_ = scenarioRefusal(json);                              \
        EXPECT_NE(msg_.find(fragment), std::string::npos) << "message was: " << msg_; \
        EXPECT_EQ(msg_.rfind("t.json: ", 0), 0u) << msg_;                            \
        expectOneLine(msg_);                                                         \
    } while (0)

std::string deep(std::size_t levels, const std::string& open, const std::string& close) {
    std::string s;
    s.reserve(levels * (open.size() + close.size()));
    for (std::size_t i = 0; i < levels; ++i) s += open;
    for (std::size_t i = 0; i < levels; ++i) s += close;
    return s;
}

}  // namespace

// 80,000 levels used to overflow the stack in the JSON value's recursive copy and destruction:
// the nesting limit is checked in the SAX pass, before anything is built.
TEST(InputHardening, A80000LevelScenarioIsRefusedInOneLine) {
    EXPECT_SCENARIO_REFUSED(deep(80000, "[", "]"), "t.json: [0][0][0]");
    EXPECT_SCENARIO_REFUSED(deep(80000, "[", "]"), "nested deeper than 32 levels");
    EXPECT_SCENARIO_REFUSED(withTop("\"robot\": " + deep(80000, "{\"a\": ", "}")), "nested deeper than 32 levels");
    const Result<CalibrationFile> c = parseCalibrationFile(deep(80000, "{\"tool\": ", "}"), "cal.json");
    ASSERT_FALSE(c);
    EXPECT_NE(c.message().find("cal.json: tool.tool.tool"), std::string::npos) << c.message();
    expectOneLine(c.message());
    // 32 levels are fine for the parser (the reader then refuses the content, not the depth).
    const Result<StrictJsonValue> ok = parseStrictJson(deep(32, "[", "]"), "x");
    EXPECT_TRUE(ok) << ok.message();
    EXPECT_FALSE(parseStrictJson(deep(33, "[", "]"), "x"));
}

TEST(InputHardening, TextAfterANulByteIsRefused) {
    std::string text = kMinimal;
    text += std::string(1, '\0') + R"({"name": "ignored"})";
    EXPECT_SCENARIO_REFUSED(text, "a NUL byte at line 1, column 73");
    std::string cal = R"({"stage": {"matrix": [[1,0,0],[0,1,0],[0,0,1]]}})";
    cal += std::string(1, '\0') + "rest";
    const Result<CalibrationFile> c = parseCalibrationFile(cal, "cal.json");
    ASSERT_FALSE(c);
    EXPECT_NE(c.message().find("NUL byte"), std::string::npos) << c.message();
}

TEST(InputHardening, DuplicateKeysAreRefusedNamingTheKeyPath) {
    EXPECT_SCENARIO_REFUSED(R"({"name": "a", "name": "b", "plan": {"entry_mm": [0,0,0], "target_mm": [0,0,1]}})",
                            "t.json: name: key given twice");
    EXPECT_SCENARIO_REFUSED(withTop(R"("robot": {"stage": {"scale": [1,1,1], "scale": [2,2,2]}})"),
                            "t.json: robot.stage.scale: key given twice");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"rate_hz": 40, "preset": "ideal", "rate_hz": 60})"),
                            "tracker.rate_hz: key given twice");
    const Result<CalibrationFile> c =
        parseCalibrationFile(R"({"tool": {"tip_in_sensor_mm": [0,0,1], "tip_in_sensor_mm": [0,0,2]}})", "cal.json");
    ASSERT_FALSE(c);
    EXPECT_NE(c.message().find("cal.json: tool.tip_in_sensor_mm: key given twice"), std::string::npos) << c.message();
    // The same key in two different objects is no duplicate.
    EXPECT_NO_THROW(parseScenario(withTop(R"("robot": {"stage": {"scale": [1,1,1]}, "insertion": {"scale": 1}})")));
}

// A key holding a newline is named escaped, so the refusal stays one line and says exactly
// which key it was.
TEST(InputHardening, AKeyWithANewlineIsShownEscapedNeverRaw) {
    const std::string msg = scenarioRefusal(withTop(R"("tra\ncker": {})"));
    expectOneLine(msg);
    EXPECT_NE(msg.find(R"(["tra\x0Acker"]: unknown key)"), std::string::npos) << msg;
    const std::string dup = scenarioRefusal(withTop(R"("robot": {"a\rb": 1, "a\rb": 2})"));
    expectOneLine(dup);
    EXPECT_NE(dup.find(R"(robot["a\x0Db"]: key given twice)"), std::string::npos) << dup;
    // A token in malformed JSON is quoted printably too.
    const std::string bad = scenarioRefusal("{\"name\": \x01}");
    expectOneLine(bad);
    EXPECT_NE(bad.find("malformed JSON at line 1"), std::string::npos) << bad;
}

TEST(InputHardening, NumbersOutsideTheirDocumentedRangeAreRefused) {
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"rate_hz": 1e9})"),
                            "t.json: tracker.rate_hz: must be within [0.1, 1000] Hz, got 1000000000");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"rate_hz": 1e300})"), "tracker.rate_hz: must be within");
    EXPECT_SCENARIO_REFUSED(withTop(R"("robot": {"step_time_s": 1e9})"),
                            "t.json: robot.step_time_s: must be within [0, 60] s, got 1000000000");
    EXPECT_SCENARIO_REFUSED(withTop(R"("robot": {"base": {"translation_mm": [0, 1e300, 0]}})"),
                            "robot.base.translation_mm[1]: must be within [-10000, 10000] mm");
    EXPECT_SCENARIO_REFUSED(withTop(R"("robot": {"base": {"rotation": {"axis": [1e300, 1e300, 0], "angle_deg": 5}}})"),
                            "robot.base.rotation.axis[0]: must be within");
    EXPECT_SCENARIO_REFUSED(withTop(R"("robot": {"stage": {"limits_mm": [[-1e12, 1], [-1, 1], [-1, 1]]}})"),
                            "robot.stage.limits_mm[0][0]: must be within");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"latency_ms": 1e7})"), "tracker.latency_ms: must be within [0, 10000] ms");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"position_rms_mm": 1e6})"), "tracker.position_rms_mm: must be within");
    EXPECT_SCENARIO_REFUSED(R"({"name": "m", "plan": {"entry_mm": [1e308, 0, 0], "target_mm": [-1e308, 0, 0]}})",
                            "plan.entry_mm[0]: must be within");
    // The tracker model's fields.
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"jitter_correlation_s": 5})"),
                            "tracker.jitter_correlation_s: must be within [0, 1] s, got 5");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"distortion": {"position_rms_mm": 1e300}})"),
                            "tracker.distortion.position_rms_mm: must be within [0, 100] mm");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"distortion": {"correlation_length_mm": 1e-300}})"),
                            "tracker.distortion.correlation_length_mm: must be within [1, 10000] mm");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"distortion": {"volume_center_mm": [0, 0, 1e20]}})"),
                            "tracker.distortion.volume_center_mm[2]: must be within");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"metal": {"position_mm": [0, 0, 0], "core_radius_mm": 1e-9}})"),
                            "tracker.metal.core_radius_mm: must be within [0.1, 1000] mm");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"metal": {"position_mm": [0, 0, 0], "position_error_mm": 1e6}})"),
                            "tracker.metal.position_error_mm: must be within [0, 100] mm");
    EXPECT_SCENARIO_REFUSED(withTop(R"("tracker": {"metal": {"position_mm": [0, 0, 0], "reference_distance_mm": 1e9}})"),
                            "tracker.metal.reference_distance_mm: must be within [1, 10000] mm");
    // The bounds themselves are accepted.
    EXPECT_NO_THROW(parseScenario(withTop(R"("tracker": {"rate_hz": 1000, "latency_ms": 10000}, "robot": {"step_time_s": 60})")));
    EXPECT_NO_THROW(parseScenario(withTop(R"("tracker": {"rate_hz": 0.1}, "robot": {"step_time_s": 0})")));
}

// Every number a full scenario holds has a row in the ranges table, and every row is a field.
TEST(InputHardening, EveryScenarioFieldHasADocumentedRange) {
    // Every field in use, the tracker model's extensions (written only when in use) included.
    Scenario s = loadScenario("skewed");
    s.tracker.jitterCorrelationS = 0.05;
    DistortionSpec d;
    d.positionRmsMm = 1.0;
    d.orientationRmsDeg = 0.2;
    d.seed = 7;
    s.tracker.distortion = d;
    MetalSpec m;
    m.positionMm = Vector3d(10, 20, 30);
    s.tracker.metal = m;
    s.plan.frame = PlanFrame::Tracker;
    s.faults = {defaultFault(FaultSpec::Kind::PoseJump)};
    EXPECT_TRUE(checkScenarioRanges(s)) << checkScenarioRanges(s).message();
    const StrictJsonValue j = parseStrictJson(scenarioToJson(s), "export").value();
    std::set<std::string> numeric;
    std::function<void(const StrictJsonValue&, const std::string&)> walk = [&](const StrictJsonValue& v,
                                                                              const std::string& path) {
        if (v.is_object()) {
            for (auto it = v.begin(); it != v.end(); ++it) walk(it.value(), path.empty() ? it.key() : path + "." + it.key());
        } else if (v.is_array()) {
            for (const auto& e : v) walk(e, path + "[]");
        } else if (v.is_number() && path != "seed" && path != "tracker.distortion.seed") {
            numeric.insert(path);
        }
    };
    walk(j, "");
    std::set<std::string> rows;
    for (const ScenarioFieldRange& r : scenarioFieldRanges()) {
        rows.insert(r.path);
        EXPECT_LT(r.min, r.max) << r.path;
    }
    EXPECT_EQ(numeric, rows);
}

// docs/scenario-format.md shows the ranges table as the code has it.
TEST(InputHardening, TheDocsShowTheRangesTheReaderEnforces) {
    std::ifstream in(std::string(VRCM_RESOURCE_DIR) + "/../docs/scenario-format.md");
    ASSERT_TRUE(in);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string doc = ss.str();
    const std::size_t at = doc.find("## Ranges");
    ASSERT_NE(at, std::string::npos);
    std::set<std::string> shown;
    const std::regex row(R"(\| `([^`]+)` \| (-?[0-9.e+]+) \| (-?[0-9.e+]+) \| ([^|]*) \|)");
    std::istringstream lines(doc.substr(at));
    std::string line;
    while (std::getline(lines, line)) {
        std::smatch m;
        if (!std::regex_search(line, m, row)) continue;
        shown.insert(m[1].str() + " " + m[2].str() + " " + m[3].str() + " " + m[4].str());
    }
    std::set<std::string> code;
    for (const ScenarioFieldRange& r : scenarioFieldRanges()) {
        std::ostringstream os;
        os << r.path << " " << r.min << " " << r.max << " " << r.unit;
        code.insert(os.str());
    }
    EXPECT_EQ(shown, code);
}

// A scenario built in code is held to the same ranges: the simulator refuses a tracker rate or a
// step time that would make it draw without bound, and a rate whose sample index would overflow.
TEST(InputHardening, TheSimulatorRefusesAScenarioOutsideTheRanges) {
    Scenario s = parseScenario(kMinimal);
    s.tracker.rateHz = 1e9;
    const Status st = checkScenarioRanges(s);
    ASSERT_FALSE(st);
    EXPECT_NE(st.message().find("tracker.rate_hz: must be within [0.1, 1000] Hz"), std::string::npos) << st.message();
    EXPECT_THROW(SimulatedWorld w(s, 1), Failure);
    s.tracker.rateHz = 1e300;
    EXPECT_THROW(SimulatedWorld w(s, 1), Failure);
    s.tracker.rateHz = 100;
    s.robot.stepTimeS = 1e9;
    EXPECT_THROW(SimulatedWorld w(s, 1), Failure);
    s.robot.stepTimeS = std::nan("");
    EXPECT_THROW(SimulatedWorld w(s, 1), Failure);
}

// Within the ranges, a long time nobody reads costs bounded work: past 2^17 unread samples the
// sample streams restart from (seed, index) instead of drawing every skipped sample. Still
// reproducible, and the sample returned is the one due.
// With AR(1) jitter too: the jitter restarts from a fresh draw, with its variance.
TEST(InputHardening, ALongUnreadStretchCostsBoundedWorkAndStaysReproducible) {
    for (const char* tracker : {R"("rate_hz": 1000)", R"("rate_hz": 1000, "jitter_correlation_s": 1)"}) {
        SCOPED_TRACE(tracker);
        Scenario s = parseScenario(withTop(std::string(R"("tracker": {)") + tracker + R"(}, "robot": {"step_time_s": 60})"));
        auto run = [&] {
            SimulatedWorld w(s, 5);
            w.connectAndEnable();
            for (int i = 0; i < 4; ++i) EXPECT_TRUE(w.robot().moveStage(Vector3d(1, 0, 0)).ok());
            const std::optional<TrackerSample> a = w.tracker().nextSample(1.0);
            const std::optional<TrackerSample> b = w.tracker().nextSample(1.0);
            EXPECT_TRUE(a && b);
            EXPECT_NEAR(a->acquiredAtS, 240.0, 1e-9);
            EXPECT_NEAR(b->acquiredAtS, 240.001, 1e-9);
            EXPECT_TRUE(a->sensorToTracker.matrix().allFinite());
            return std::make_pair(*a, *b);
        };
        const auto first = run();
        const auto second = run();
        EXPECT_TRUE(first.first.sensorToTracker.isApprox(second.first.sensorToTracker, 0.0));
        EXPECT_TRUE(first.second.sensorToTracker.isApprox(second.second.sensorToTracker, 0.0));
    }
}

// The calibration file: a "tool" of the wrong type, and a stage matrix whose determinant would
// overflow, are refused naming the field; the documented ranges hold.
TEST(InputHardening, TheCalibrationFileRefusesWrongTypesAndHugeNumbers) {
    const std::string stage = R"("stage": {"matrix": [[1,0,0],[0,1,0],[0,0,1]]})";
    for (const char* tool : {"5", "\"tip\"", "[1, 2, 3]", "null", "true"}) {
        const Result<CalibrationFile> c = parseCalibrationFile("{\"tool\": " + std::string(tool) + ", " + stage + "}", "cal.json");
        ASSERT_FALSE(c) << tool;
        EXPECT_NE(c.message().find("cal.json: tool: expected an object"), std::string::npos) << c.message();
    }
    const Result<CalibrationFile> huge =
        parseCalibrationFile(R"({"stage": {"matrix": [[1e300,0,0],[0,1e300,0],[0,0,1e300]]}})", "cal.json");
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.message().find("cal.json: stage.matrix[0]: must be within [-100, 100], got 1e+300"), std::string::npos)
        << huge.message();
    const Result<CalibrationFile> tip = parseCalibrationFile(R"({"tool": {"tip_in_sensor_mm": [0, 0, 5000]}})", "cal.json");
    ASSERT_FALSE(tip);
    EXPECT_NE(tip.message().find("tool.tip_in_sensor_mm: must be within [-1000, 1000]"), std::string::npos) << tip.message();
    const Result<CalibrationFile> err =
        parseCalibrationFile(R"({"tool": {"tip_in_sensor_mm": [0, 0, 5]}, "provenance": {"spin_error_deg": -1}})", "cal.json");
    ASSERT_FALSE(err);
    EXPECT_NE(err.message().find("provenance.spin_error_deg: must be within [0, 180]"), std::string::npos) << err.message();
    const Result<CalibrationFile> axis =
        parseCalibrationFile(R"({"tool": {"axis_in_sensor": [1e300, 1e300, 0]}})", "cal.json");
    ASSERT_FALSE(axis);
    EXPECT_NE(axis.message().find("tool.axis_in_sensor: must be within"), std::string::npos) << axis.message();
}
