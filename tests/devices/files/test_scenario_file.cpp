// Scenario files: contract defaults, presets, round trip, the built-in scenarios' figures, and
// one refusal per kind of bad input, each naming its field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

using namespace vrcm;

namespace {

const char* kMinimal = R"({"name": "m", "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50]}})";

// A minimal scenario with one extra top-level member spliced in (JSON text).
std::string withTop(const std::string& member) {
    return std::string(R"({"name": "m", "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, -50]}, )") + member +
           "}";
}

std::string refusal(const std::string& json) {
    try {
        parseScenario(json, "t.json");
    } catch (const Failure& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
        return e.what();
    }
    return "(accepted)";
}

#define EXPECT_REFUSED(json, fragment)                                              \
    do {                                                                             \
        const std::string msg_ = refusal(json);                                      \
        EXPECT_NE(msg_.find(fragment), std::string::npos) << "message was: " << msg_; \
        EXPECT_EQ(msg_.rfind("t.json: ", 0), 0u) << msg_;                            \
    } while (0)

}  // namespace

TEST(ScenarioFile, MinimalFileGetsEveryContractDefault) {
    const Scenario s = parseScenario(kMinimal);
    EXPECT_EQ(s.name, "m");
    EXPECT_EQ(s.seed, 1u);
    const RobotSpec& r = s.robot;
    EXPECT_TRUE(r.baseToTracker.isApprox(Pose::Identity()));
    EXPECT_EQ(r.stage.axes[0], Vector3d::UnitX());
    EXPECT_EQ(r.stage.axes[1], Vector3d::UnitY());
    EXPECT_EQ(r.stage.axes[2], Vector3d::UnitZ());
    EXPECT_EQ(r.stage.scale, Vector3d::Ones());
    for (const Range& l : r.stage.limitsMm) {
        EXPECT_EQ(l.min, -150.0);
        EXPECT_EQ(l.max, 150.0);
    }
    EXPECT_EQ(r.stage.executionError, 0.0);
    EXPECT_EQ(r.stage.startMm, Vector3d::Zero());
    EXPECT_TRUE(r.rcmToCarriage.isApprox(Pose::Identity()));
    EXPECT_EQ(r.rotationStage.alphaLimitsDeg.min, -90.0);
    EXPECT_EQ(r.rotationStage.betaLimitsDeg.max, 90.0);
    EXPECT_EQ(r.rotationStage.scale, Eigen::Vector2d::Ones());
    EXPECT_EQ(r.rotationStage.executionError, 0.0);
    EXPECT_EQ(r.rotationStage.startAlphaDeg, 0.0);
    EXPECT_EQ(r.needle.tipMm, Vector3d(0, 0, -40));
    EXPECT_EQ(r.needle.baseMm, Vector3d(0, 0, 60));
    EXPECT_TRUE(r.sensorToRcm.isApprox(Pose::Identity()));
    EXPECT_EQ(r.insertion.limitsMm.min, 0.0);
    EXPECT_EQ(r.insertion.limitsMm.max, 150.0);
    EXPECT_EQ(r.insertion.scale, 1.0);
    EXPECT_EQ(r.stepTimeS, 0.04);
    EXPECT_EQ(s.tracker.preset, "fob-2004");
    EXPECT_EQ(s.tracker.positionRmsMm, 2.54);
    EXPECT_EQ(s.tracker.orientationRmsDeg, 0.5);
    EXPECT_EQ(s.tracker.rateHz, 100.0);
    EXPECT_EQ(s.tracker.latencyMs, 0.0);
    EXPECT_EQ(s.tracker.dropoutProbability, 0.0);
    EXPECT_EQ(s.plan.targetMm, Vector3d(0, 0, -50));
}

TEST(ScenarioFile, PresetsAndExplicitOverrides) {
    struct P {
        const char* name;
        double pos, rot, rate;
    };
    for (const P& p : {P{"ideal", 0, 0, 100}, P{"fob-2004", 2.54, 0.5, 100}, P{"aurora-6dof", 0.48, 0.30, 40},
                       P{"polaris-vega", 0.12, 0.10, 60}}) {
        const Scenario s = parseScenario(withTop(std::string(R"("tracker": {"preset": ")") + p.name + "\"}"));
        EXPECT_EQ(s.tracker.positionRmsMm, p.pos) << p.name;
        EXPECT_EQ(s.tracker.orientationRmsDeg, p.rot) << p.name;
        EXPECT_EQ(s.tracker.rateHz, p.rate) << p.name;
    }
    const Scenario s = parseScenario(withTop(R"("tracker": {"preset": "aurora-6dof", "rate_hz": 25, "latency_ms": 12})"));
    EXPECT_EQ(s.tracker.positionRmsMm, 0.48);
    EXPECT_EQ(s.tracker.rateHz, 25.0);
    EXPECT_EQ(s.tracker.latencyMs, 12.0);
}

TEST(ScenarioFile, RotationsAreAxisAngleChildToParentWithNormalisedAxis) {
    const Scenario s = parseScenario(withTop(
        R"("robot": {"base": {"translation_mm": [1, 2, 3], "rotation": {"axis": [0, 0, 5], "angle_deg": 90}},
                     "stage": {"axes": [[2, 0, 0], [0, 3, 0], [0, 0, 4]]}})"));
    const Vector3d p = s.robot.baseToTracker * Vector3d(1, 0, 0);
    EXPECT_NEAR((p - Vector3d(1, 3, 3)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(s.robot.stage.axes[1].norm(), 1.0, 1e-15);
}

TEST(ScenarioFile, ExportReadsBackToTheSameScenario) {
    for (const std::string& n : builtinScenarioNames()) {
        const Scenario a = loadScenario(n);
        const std::string text = scenarioToJson(a);
        const Scenario b = parseScenario(text, n);
        EXPECT_EQ(scenarioToJson(b), text) << n;
        EXPECT_EQ(a.name, b.name);
        EXPECT_EQ(a.seed, b.seed);
        EXPECT_TRUE(a.robot.baseToTracker.isApprox(b.robot.baseToTracker, 1e-11)) << n;
        EXPECT_TRUE(a.robot.rcmToCarriage.isApprox(b.robot.rcmToCarriage, 1e-11)) << n;
        EXPECT_TRUE(a.robot.sensorToRcm.isApprox(b.robot.sensorToRcm, 1e-11)) << n;
        for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(a.robot.stage.axes[i].isApprox(b.robot.stage.axes[i], 1e-11));
        EXPECT_EQ(a.robot.stage.scale, b.robot.stage.scale);
        EXPECT_EQ(a.robot.rotationStage.startAlphaDeg, b.robot.rotationStage.startAlphaDeg);
        EXPECT_EQ(a.tracker.positionRmsMm, b.tracker.positionRmsMm);
        EXPECT_EQ(a.plan.entryMm, b.plan.entryMm);
        EXPECT_EQ(a.plan.targetMm, b.plan.targetMm);
    }
}

TEST(ScenarioFile, BuiltinNamesAndUnknownName) {
    const std::vector<std::string> names = builtinScenarioNames();
    for (const char* n : {"default", "skewed", "table1-set1", "table1-set2", "table1-set3"})
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    try {
        loadScenario("no-such-scenario");
        FAIL() << "accepted";
    } catch (const Failure& e) {
        EXPECT_NE(std::string(e.what()).find("no-such-scenario"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("table1-set1"), std::string::npos);
    }
    try {
        loadScenario("/nonexistent/dir/x.json");
        FAIL() << "accepted";
    } catch (const Failure& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
    }
}

// ---- one test per kind of bad input -------------------------------------------------------

TEST(ScenarioFileRefuses, MalformedJson) {
    EXPECT_REFUSED(R"({"name": "m", "plan": {)", "malformed JSON");
    EXPECT_REFUSED(R"({"name": "m",, })", "line 1");
}

TEST(ScenarioFileRefuses, WrongTypes) {
    EXPECT_REFUSED(withTop(R"("robot": {"step_time_s": "fast"})"), "robot.step_time_s: expected a number, got a string");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"scale": [1, true, 1]}})"), "robot.stage.scale[1]: expected a number");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"start_mm": [1, 2]}})"), "robot.stage.start_mm: expected 3 elements");
    EXPECT_REFUSED(withTop(R"("robot": {"needle": []})"), "robot.needle: expected an object");
    EXPECT_REFUSED(withTop(R"("seed": -3)"), "seed: must not be negative");
    EXPECT_REFUSED(withTop(R"("seed": 1.5)"), "seed: expected a non-negative integer");
    EXPECT_REFUSED(R"({"name": 7, "plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, 1]}})", "name: expected a string");
    EXPECT_REFUSED(R"([1, 2])", "(top level): expected an object");
}

TEST(ScenarioFileRefuses, NaNAndInfinity) {
    // JSON has no NaN literal: the parser refuses it, and the message names the key before it.
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"execution_error": NaN}})"), "after key \"execution_error\"");
    // A number too large for a double.
    EXPECT_REFUSED(withTop(R"("robot": {"rotation_stage": {"execution_error": 1e999}})"), "number overflow");
}

TEST(ScenarioFileRefuses, ZeroStageAxis) {
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"axes": [[1, 0, 0], [0, 0, 0], [0, 0, 1]]}})"),
                   "robot.stage.axes[1]: zero axis");
}

TEST(ScenarioFileRefuses, CoplanarAndParallelStageAxes) {
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"axes": [[1, 0, 0], [0, 1, 0], [1, 1, 0]]}})"),
                   "robot.stage.axes[2]: axes are coplanar");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"axes": [[1, 0, 0], [-2, 0, 0], [0, 0, 1]]}})"),
                   "robot.stage.axes[1]: parallel to axes[0]");
}

TEST(ScenarioFileRefuses, EntryEqualsTarget) {
    EXPECT_REFUSED(R"({"name": "m", "plan": {"entry_mm": [1, 2, 3], "target_mm": [1, 2, 3]}})",
                   "plan.target_mm: target equals the entry point");
}

TEST(ScenarioFileRefuses, StartOutsideLimits) {
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"start_mm": [0, 151, 0]}})"), "robot.stage.start_mm[1]: start 151");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"limits_mm": [[-10, 10], [-10, 10], [5, 10]]}})"),
                   "robot.stage: start 0 outside the limits [5, 10] of axis 3");
    EXPECT_REFUSED(withTop(R"("robot": {"rotation_stage": {"start_deg": {"alpha": 0, "beta": -95}}})"),
                   "robot.rotation_stage.start_deg.beta: start -95 outside the beta limits");
    EXPECT_REFUSED(withTop(R"("robot": {"insertion": {"limits_mm": [10, 150]}})"),
                   "robot.insertion.limits_mm: the depth starts at 0");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"limits_mm": [[10, -10], [-10, 10], [-10, 10]]}})"),
                   "robot.stage.limits_mm[0]: the lower limit must be below the upper limit");
}

TEST(ScenarioFileRefuses, UnknownKeys) {
    EXPECT_REFUSED(withTop(R"("trackr": {})"), "trackr: unknown key");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"execution_eror": 0.1}})"), "robot.stage.execution_eror: unknown key");
    EXPECT_REFUSED(withTop(R"("robot": {"base": {"rotation": {"axis": [0, 0, 1], "angle": 5}}})"),
                   "robot.base.rotation.angle: unknown key");
}

TEST(ScenarioFileRefuses, ZeroRotationAxisWithNonZeroAngle) {
    EXPECT_REFUSED(withTop(R"("robot": {"sensor": {"rotation": {"axis": [0, 0, 0], "angle_deg": 10}}})"),
                   "robot.sensor.rotation.axis: zero rotation axis with a non-zero angle");
    // A zero axis with a zero angle is the identity.
    EXPECT_NO_THROW(parseScenario(withTop(R"("robot": {"sensor": {"rotation": {"axis": [0, 0, 0], "angle_deg": 0}}})")));
}

TEST(ScenarioFileRefuses, OtherBadValues) {
    EXPECT_REFUSED(R"({"plan": {"entry_mm": [0, 0, 0], "target_mm": [0, 0, 1]}})", "missing required key 'name'");
    EXPECT_REFUSED(R"({"name": "m"})", "missing required key 'plan'");
    EXPECT_REFUSED(withTop(R"("tracker": {"preset": "fob"})"), "tracker.preset: unknown preset 'fob'");
    EXPECT_REFUSED(withTop(R"("tracker": {"dropout_probability": 1.5})"), "tracker.dropout_probability: must be within [0, 1]");
    EXPECT_REFUSED(withTop(R"("tracker": {"rate_hz": 0})"), "tracker.rate_hz: must be > 0");
    EXPECT_REFUSED(withTop(R"("tracker": {"position_rms_mm": -1})"), "tracker.position_rms_mm: must be >= 0");
    EXPECT_REFUSED(withTop(R"("robot": {"stage": {"scale": [1, 0, 1]}})"), "robot.stage.scale[1]: must be > 0");
    EXPECT_REFUSED(withTop(R"("robot": {"needle": {"tip_mm": [0, 0, 5], "base_mm": [0, 0, 5]}})"),
                   "robot.needle.base_mm: needle tip and base coincide");
}

// ---- the built-in scenarios ---------------------------------------------------------------

namespace {

struct Figures {
    double angleDeg, displacementMm, depthMm;
};

Figures initialFigures(const Scenario& s) {
    SimulatedWorld w(s);
    const Vector3d u0 = w.axisInTracker();
    const Vector3d path = s.plan.targetMm - s.plan.entryMm;
    const double D = path.norm();
    return {angleBetweenDeg(u0, path), (s.plan.entryMm + D * u0 - s.plan.targetMm).norm(), D};
}

// Rotation-stage angles that align the needle with the plan (Gauss-Newton on the direction,
// started from the scenario's start; the solution nearest the start).
bool alignedAngles(const Scenario& s, double& alpha, double& beta) {
    const Vector3d w = (s.plan.targetMm - s.plan.entryMm).normalized();
    JointValues j = simStartJoints(s.robot);
    auto dir = [&](double a, double b) {
        JointValues k = j;
        k.alphaDeg = a;
        k.betaDeg = b;
        return Vector3d(simRcmToTracker(s.robot, k).linear() * simAxisInRcm(s.robot));
    };
    alpha = j.alphaDeg;
    beta = j.betaDeg;
    for (int it = 0; it < 100; ++it) {
        const double h = 1e-6;
        const Vector3d f = dir(alpha, beta) - w;
        Eigen::Matrix<double, 3, 2> J;
        J.col(0) = (dir(alpha + h, beta) - dir(alpha - h, beta)) / (2 * h);
        J.col(1) = (dir(alpha, beta + h) - dir(alpha, beta - h)) / (2 * h);
        const Eigen::Vector2d step = (J.transpose() * J).ldlt().solve(-J.transpose() * f);
        alpha += std::clamp(step[0], -5.0, 5.0);
        beta += std::clamp(step[1], -5.0, 5.0);
    }
    return angleBetweenDeg(dir(alpha, beta), w) < 1e-6;
}

// Commanded stage position (from the start) that puts the tip on the entry at given angles.
Vector3d stageForTipAtEntry(const Scenario& s, double alpha, double beta) {
    JointValues j = simStartJoints(s.robot);
    j.alphaDeg = alpha;
    j.betaDeg = beta;
    const Vector3d tip = simRcmToTracker(s.robot, j) * simTipInRcm(s.robot, 0.0);
    return j.stageMm + simStageMatrix(s.robot).inverse() * (s.plan.entryMm - tip);
}

}  // namespace

TEST(BuiltinScenarios, Table1SetsMatchTheArticlesInitialFigures) {
    struct Set {
        const char* name;
        double angle, displacement;
    };
    for (const Set& set : {Set{"table1-set1", 15.6, 21.2}, Set{"table1-set2", 28.7, 41.8}, Set{"table1-set3", 51.4, 118.2}}) {
        const Scenario s = loadScenario(set.name);
        const Figures f = initialFigures(s);
        EXPECT_NEAR(f.angleDeg, set.angle, 0.005) << set.name;
        EXPECT_NEAR(f.displacementMm, set.displacement, 0.005) << set.name;
        EXPECT_EQ(s.tracker.preset, "fob-2004");
        EXPECT_EQ(s.tracker.positionRmsMm, 2.54);
        // The article's kind of robot: needle off the fulcrum, unknown arm, a base not at the origin.
        EXPECT_GT(s.robot.needle.tipMm.norm(), 20.0);
        EXPECT_GT(Eigen::AngleAxisd(s.robot.rcmToCarriage.linear()).angle(), degToRad(10));
        EXPECT_GT(s.robot.rcmToCarriage.translation().norm(), 50.0);
        EXPECT_GT(Eigen::AngleAxisd(s.robot.baseToTracker.linear()).angle(), degToRad(10));
    }
}

TEST(BuiltinScenarios, StartsAndAlignedSolutionsAreWithinTheLimits) {
    for (const std::string& n : builtinScenarioNames()) {
        const Scenario s = loadScenario(n);
        const RobotSpec& r = s.robot;
        double a = 0, b = 0;
        ASSERT_TRUE(alignedAngles(s, a, b)) << n;
        const double a0 = r.rotationStage.startAlphaDeg, b0 = r.rotationStage.startBetaDeg;
        EXPECT_TRUE(r.rotationStage.alphaLimitsDeg.contains(a)) << n << " alpha* " << a;
        EXPECT_TRUE(r.rotationStage.betaLimitsDeg.contains(b)) << n << " beta* " << b;
        // A mix of alpha and beta, not one joint alone.
        const double da = std::abs(a - a0), db = std::abs(b - b0);
        EXPECT_GT(std::min(da, db), 0.3 * std::max(da, db)) << n << " dalpha " << da << " dbeta " << db;
        // The tip reaches the entry at every orientation on the way (Virtual RCM) with margin,
        // and the planned depth is within the insertion range.
        for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.05) {
            const Vector3d q = stageForTipAtEntry(s, a0 + t * (a - a0), b0 + t * (b - b0));
            for (int i = 0; i < 3; ++i) {
                const Range& l = r.stage.limitsMm[static_cast<std::size_t>(i)];
                EXPECT_TRUE(q[i] > l.min + 20 && q[i] < l.max - 20) << n << " t " << t << " axis " << i << " q " << q[i];
            }
        }
        EXPECT_LT(initialFigures(s).depthMm, r.insertion.limitsMm.max / r.insertion.scale - 5) << n;
    }
}

TEST(BuiltinScenarios, SkewedIsSkewed) {
    const Scenario s = loadScenario("skewed");
    const auto& ax = s.robot.stage.axes;
    EXPECT_LT(angleBetweenDeg(ax[0], ax[1]), 80.0);
    EXPECT_GT((s.robot.stage.scale - Vector3d::Ones()).cwiseAbs().maxCoeff(), 0.05);
    EXPECT_GT(Eigen::AngleAxisd(s.robot.rcmToCarriage.linear()).angle(), degToRad(20));
}

// ---- injected faults (issue 11) ---------------------------------------------------------------

TEST(ScenarioFileFaults, AListOfFaultsReadsWithTheCatalogueSizesAsDefaults) {
    const Scenario s =
        parseScenario(withTop(R"("faults": [{"kind": "frozen-stream", "at_motion": 5},
                              {"kind": "pose-jump", "count": 4, "size_mm": 12.5},
                              {"kind": "latency-spike", "size_s": 0.5}])"),
                      "t.json");
    ASSERT_EQ(s.faults.size(), 3u);
    EXPECT_EQ(s.faults[0].kind, FaultSpec::Kind::FrozenStream);
    EXPECT_EQ(s.faults[0].atMotion, 5);
    EXPECT_EQ(s.faults[1].kind, FaultSpec::Kind::PoseJump);
    EXPECT_EQ(s.faults[1].atMotion, defaultFault(FaultSpec::Kind::PoseJump).atMotion);
    EXPECT_EQ(s.faults[1].count, 4);
    EXPECT_DOUBLE_EQ(s.faults[1].sizeMm, 12.5);
    EXPECT_EQ(s.faults[2].kind, FaultSpec::Kind::LatencySpike);
    EXPECT_EQ(s.faults[2].count, defaultFault(FaultSpec::Kind::LatencySpike).count);
    EXPECT_DOUBLE_EQ(s.faults[2].sizeS, 0.5);
    // No faults key: none, and the export writes none (a file without faults is unchanged).
    EXPECT_TRUE(parseScenario(kMinimal, "t.json").faults.empty());
    EXPECT_EQ(scenarioToJson(parseScenario(kMinimal, "t.json")).find("faults"), std::string::npos);
}

TEST(ScenarioFileFaults, EveryKindRoundTripsAndChangesTheScenarioHash) {
    Scenario s = parseScenario(kMinimal, "t.json");
    const std::string before = scenarioHash(scenarioToJson(s));
    for (FaultSpec::Kind k : allFaultKinds()) {
        FaultSpec f = defaultFault(k);
        f.atMotion = 7;
        s.faults.push_back(f);
        EXPECT_EQ(faultKindFromString(toString(k)), k);
    }
    const Scenario back = parseScenario(scenarioToJson(s), "export");
    ASSERT_EQ(back.faults.size(), s.faults.size());
    for (std::size_t i = 0; i < s.faults.size(); ++i) {
        EXPECT_EQ(back.faults[i].kind, s.faults[i].kind);
        EXPECT_EQ(back.faults[i].atMotion, 7);
        EXPECT_EQ(back.faults[i].count, s.faults[i].count);
        EXPECT_DOUBLE_EQ(back.faults[i].sizeMm, s.faults[i].sizeMm);
        EXPECT_DOUBLE_EQ(back.faults[i].sizeS, s.faults[i].sizeS);
        EXPECT_DOUBLE_EQ(back.faults[i].fraction, s.faults[i].fraction);
    }
    // A served simulator's hash check sees the faults: the same world with and without them
    // are different scenarios.
    EXPECT_NE(scenarioHash(scenarioToJson(s)), before);
}

TEST(ScenarioFileFaults, ABadFaultIsRefusedNamingIt) {
    EXPECT_REFUSED(withTop(R"("faults": {"kind": "estop"})"),
                   "faults: expected an array of faults, got an object");
    EXPECT_REFUSED(withTop(R"("faults": [{"at_motion": 2}])"),
                   "faults[0]: missing required key 'kind'");
    EXPECT_REFUSED(
        withTop(R"("faults": [{"kind": "gremlins"}])"),
        "faults[0].kind: unknown fault kind 'gremlins' (known: dropout-burst, latency-spike,");
    EXPECT_REFUSED(withTop(R"("faults": [{"kind": "estop", "when": 2}])"),
                   "faults[0].when: unknown key");
    EXPECT_REFUSED(withTop(R"("faults": [{"kind": "estop", "at_motion": 2.5}])"),
                   "faults[0].at_motion: expected a whole number, got 2.5");
    EXPECT_REFUSED(withTop(R"("faults": [{"kind": "estop", "at_motion": -1}])"),
                   "faults[0].at_motion: must be within [0, 100000] motions, got -1");
    EXPECT_REFUSED(withTop(R"("faults": [{"kind": "lost-steps", "fraction": 1.5}])"),
                   "faults[0].fraction: must be within [0, 1], got 1.5");
    EXPECT_REFUSED(withTop(R"("faults": [{"kind": "slow-reply", "size_s": 1e9}])"),
                   "faults[0].size_s: must be within [0, 60] s");
    std::string many = R"("faults": [)";
    for (int i = 0; i < 17; ++i) many += std::string(i ? ", " : "") + R"({"kind": "estop"})";
    EXPECT_REFUSED(withTop(many + "]"), "faults: at most 16 faults, got 17");
}
