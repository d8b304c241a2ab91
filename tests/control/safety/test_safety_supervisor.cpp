// The safety supervisor (control/safety/SafetySupervisor.h) on its own: the table's shape, each
// check before and after a motion (with a noise-free world and with noise at the model's
// level, which must pass), refusals of inputs out of order, and docs/safety.md showing the
// table as the code has it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "control/safety/SafetySupervisor.h"

using namespace vrcm;

namespace {

// A tool whose tip is 100 mm from the sensor along -z, a plan straight down z from (0,0,0),
// the sensor starting 50 mm above the entry (outside the skin, which is the plane z = 0).
SafetyModel model() {
    SafetyModel m;
    m.plan.entryMm = Vector3d(0, 0, 0);
    m.plan.targetMm = Vector3d(0, 0, -80);
    m.knowledge.tipInSensorMm = Vector3d(0, 0, -100);
    m.knowledge.baseInSensorMm = Vector3d(0, 0, 0);
    m.knowledge.stageMatrix = Matrix3d::Identity();
    m.stageTravelMm = Vector3d::Constant(300);
    m.alphaTravelDeg = m.betaTravelDeg = 180;
    m.stageExecutionError = 0.01;
    m.rotationExecutionError = 0.01;
    m.stageResidualMm = 0.0;
    m.trackerPositionRmsMm = 0.5;
    m.trackerOrientationRmsDeg = 0.2;
    return m;
}

Pose sensorAt(const Vector3d& p, const Matrix3d& R = Matrix3d::Identity()) {
    Pose x = Pose::Identity();
    x.linear() = R;
    x.translation() = p;
    return x;
}

// n samples of a pose with the model's noise, averaged as the session does (simply).
SafetyReading readingAt(const Pose& truth, std::mt19937& rng, const SafetyModel& m, int n = 50) {
    std::normal_distribution<double> g(0.0, 1.0);
    const double sp = m.trackerPositionRmsMm / std::sqrt(3.0);
    const double sr = degToRad(m.trackerOrientationRmsDeg) / std::sqrt(3.0);
    SafetyReading r;
    Vector3d sum = Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
        Pose s = truth;
        s.translation() += sp * Vector3d(g(rng), g(rng), g(rng));
        const Vector3d w = sr * Vector3d(g(rng), g(rng), g(rng));
        if (w.norm() > 0) s.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * s.linear();
        r.samples.push_back(s);
        sum += s.translation();
    }
    r.reading.ok = true;
    r.reading.samplesUsed = n;
    r.reading.sensorToTracker = truth;
    r.reading.sensorToTracker.translation() = sum / n;
    r.reading.positionStdErrMm = m.trackerPositionRmsMm / std::sqrt(double(n));
    r.reading.rotationStdErrDeg = m.trackerOrientationRmsDeg / std::sqrt(double(n));
    return r;
}

WorkflowRequest stageMove(const Vector3d& dq) {
    WorkflowRequest q;
    q.kind = RequestKind::MoveStage;
    q.dqMm = dq;
    return q;
}

WorkflowRequest rotation(double a, double b) {
    WorkflowRequest q;
    q.kind = RequestKind::Rotate;
    q.dAlphaDeg = a;
    q.dBetaDeg = b;
    return q;
}

WorkflowRequest insertion(double d) {
    WorkflowRequest q;
    q.kind = RequestKind::Insert;
    q.dDepthMm = d;
    return q;
}

const Vector3d kStart(10, -5, 150);  // sensor; the tip is at (10, -5, 50), 50 mm outside

}  // namespace

TEST(SafetySupervisor, TheTableAnswersOnlyListedPairsAndHaltedIsFinal) {
    for (const SafetyTransition& t : safetyTransitions()) {
        if (t.state == SafetyState::Halted) {
            EXPECT_EQ(t.next, SafetyState::Halted);
        }
        // A decision state is entered by an action and left by a verdict.
        const bool verdict = t.input != SafetyInput::Reading && t.input != SafetyInput::MotionRequest &&
                             t.input != SafetyInput::MotionDone && t.input != SafetyInput::MotionEnded;
        EXPECT_EQ(isDecision(t.state), verdict) << toString(t.state) << " " << toString(t.input);
    }
    SafetySupervisor s(model());
    // A motion before any reading is refused and nothing may move after it.
    EXPECT_FALSE(s.allow(stageMove(Vector3d(1, 0, 0))));
    EXPECT_EQ(s.status(), RunStatus::BadInput);
    EXPECT_NE(s.message().find("'motion-request' in state 'idle'"), std::string::npos) << s.message();
    std::mt19937 rng(1);
    EXPECT_FALSE(s.observe(readingAt(sensorAt(kStart), rng, model())));
    EXPECT_FALSE(s.allow(stageMove(Vector3d(1, 0, 0))));
    EXPECT_EQ(s.status(), RunStatus::BadInput);
}

TEST(SafetySupervisor, HealthyNoisyMotionsPass) {
    const SafetyModel m = model();
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    SafetySupervisor s(m);
    Pose truth = sensorAt(kStart);
    ASSERT_TRUE(s.observe(readingAt(truth, rng, m)));
    double lastA = 0.0, lastB = 0.0;
    for (int i = 0; i < 300; ++i) {
        if (i % 2 == 0) {
            // Random moves that stay around the start (outside the skin).
            const Vector3d dq = 0.5 * (kStart - truth.translation()) + Vector3d(10 * g(rng), 10 * g(rng), 3 * g(rng));
            ASSERT_TRUE(s.allow(stageMove(dq))) << s.message();
            s.motionEnded(MotionOutcome::Completed);
            Vector3d executed = dq;
            for (int k = 0; k < 3; ++k) executed(k) *= 1.0 + m.stageExecutionError * g(rng);
            truth.translation() += executed;
        } else {
            // Rotations there and back.
            const double a = i % 4 == 1 ? 3 * g(rng) : -lastA, b = i % 4 == 1 ? 3 * g(rng) : -lastB;
            lastA = a;
            lastB = b;
            ASSERT_TRUE(s.allow(rotation(a, b))) << s.message();
            s.motionEnded(MotionOutcome::Completed);
            truth.linear() = truth.linear() * Eigen::AngleAxisd(degToRad(a), Vector3d::UnitX()) *
                             Eigen::AngleAxisd(degToRad(b), Vector3d::UnitY());
        }
        ASSERT_TRUE(s.observe(readingAt(truth, rng, m))) << i << ": " << s.message();
    }
    EXPECT_EQ(s.checkedMotions(), 300);
}

TEST(SafetySupervisor, AFrozenStreamHaltsAtTheFirstMotion) {
    const SafetyModel m = model();
    std::mt19937 rng(3);
    SafetySupervisor s(m);
    const SafetyReading before = readingAt(sensorAt(kStart), rng, m);
    ASSERT_TRUE(s.observe(before));
    ASSERT_TRUE(s.allow(stageMove(Vector3d(5, 0, 0))));
    s.motionEnded(MotionOutcome::Completed);
    SafetyReading frozen = before;
    frozen.samples.assign(20, before.samples.back());
    frozen.reading.sensorToTracker = before.samples.back();
    frozen.reading.positionStdErrMm = frozen.reading.rotationStdErrDeg = 0;
    EXPECT_FALSE(s.observe(frozen));
    EXPECT_EQ(s.status(), RunStatus::TrackerFrozen);
    EXPECT_FALSE(s.allow(stageMove(Vector3d(1, 0, 0))));
    EXPECT_EQ(s.status(), RunStatus::TrackerFrozen);  // the halt's status stays
}

TEST(SafetySupervisor, MismatchJumpAndInvalidHalt) {
    const SafetyModel m = model();
    std::mt19937 rng(5);
    {  // a stage axis that does not move (stuck joint)
        SafetySupervisor s(m);
        ASSERT_TRUE(s.observe(readingAt(sensorAt(kStart), rng, m)));
        ASSERT_TRUE(s.allow(stageMove(Vector3d(20, 10, 0))));
        s.motionEnded(MotionOutcome::Completed);
        EXPECT_FALSE(s.observe(readingAt(sensorAt(kStart + Vector3d(20, 0, 0)), rng, m)));
        EXPECT_EQ(s.status(), RunStatus::MotionMismatch) << s.message();
    }
    {  // a rotation stage that does not move
        SafetySupervisor s(m);
        ASSERT_TRUE(s.observe(readingAt(sensorAt(kStart), rng, m)));
        ASSERT_TRUE(s.allow(rotation(5, 0)));
        s.motionEnded(MotionOutcome::Completed);
        EXPECT_FALSE(s.observe(readingAt(sensorAt(kStart), rng, m)));
        EXPECT_EQ(s.status(), RunStatus::MotionMismatch) << s.message();
    }
    {  // a pose that moves with no motion between two readings
        SafetySupervisor s(m);
        ASSERT_TRUE(s.observe(readingAt(sensorAt(kStart), rng, m)));
        EXPECT_FALSE(s.observe(readingAt(sensorAt(kStart + Vector3d(0, 3, 0)), rng, m)));
        EXPECT_EQ(s.status(), RunStatus::TrackerJump) << s.message();
    }
    {  // one sample far from its neighbours within a reading
        SafetySupervisor s(m);
        SafetyReading r = readingAt(sensorAt(kStart), rng, m);
        r.samples[10].translation() += Vector3d(0, 0, 8);
        EXPECT_FALSE(s.observe(r));
        EXPECT_EQ(s.status(), RunStatus::TrackerJump) << s.message();
    }
    {  // an OK sample with a NaN pose
        SafetySupervisor s(m);
        SafetyReading r = readingAt(sensorAt(kStart), rng, m);
        r.nonFinite = 1;
        EXPECT_FALSE(s.observe(r));
        EXPECT_EQ(s.status(), RunStatus::TrackerInvalid) << s.message();
    }
}

// A distorted field reads another orientation bias after a stage move: the turn that allows is
// twice the tracker's static orientation error; beyond it, or with a field free of distortion,
// a turn is a mismatch; with an unknown static error (local metal) it is not judged.
TEST(SafetySupervisor, AStageMoveMayTurnTheReadingByTheFieldsOrientationError) {
    std::mt19937 rng(11);
    auto afterMove = [&](double staticDeg, double turnDeg) {
        SafetyModel m = model();
        m.trackerStaticErrorDeg = staticDeg;
        SafetySupervisor s(m);
        EXPECT_TRUE(s.observe(readingAt(sensorAt(kStart), rng, m)));
        EXPECT_TRUE(s.allow(stageMove(Vector3d(20, 10, 0))));
        s.motionEnded(MotionOutcome::Completed);
        const Matrix3d turn =
            Eigen::AngleAxisd(degToRad(turnDeg), Vector3d::UnitY()).toRotationMatrix();
        const Vector3d moved = kStart + m.knowledge.stageMatrix * Vector3d(20, 10, 0);
        const bool ok = s.observe(readingAt(sensorAt(moved, turn), rng, m));
        return std::make_pair(ok, s.message());
    };
    auto r = afterMove(1.5, 1.0);
    EXPECT_TRUE(r.first) << r.second;
    r = afterMove(0.0, 1.0);
    EXPECT_FALSE(r.first);
    EXPECT_NE(r.second.find("turned the sensor"), std::string::npos) << r.second;
    r = afterMove(1.5, 5.0);
    EXPECT_FALSE(r.first);
    EXPECT_NE(r.second.find("static error allow"), std::string::npos) << r.second;
    r = afterMove(-1.0, 5.0);
    EXPECT_TRUE(r.first) << r.second;
}

TEST(SafetySupervisor, BeforeAMotionLimitsStepsAndTheNoGoRegion) {
    const SafetyModel m = model();
    std::mt19937 rng(9);
    auto fresh = [&](const Pose& at) {
        auto s = std::make_unique<SafetySupervisor>(m);
        EXPECT_TRUE(s->observe(readingAt(at, rng, m)));
        return s;
    };
    // A rotation step above maxRotationStepDeg on one axis.
    auto s = fresh(sensorAt(kStart));
    EXPECT_FALSE(s->allow(rotation(m.maxRotationStepDeg + 1, 0)));
    EXPECT_EQ(s->status(), RunStatus::Limit);
    // A stage step beyond the axis's whole travel, and an excursion that adds up beyond it.
    s = fresh(sensorAt(kStart));
    EXPECT_FALSE(s->allow(stageMove(Vector3d(301, 0, 0))));
    s = fresh(sensorAt(kStart));
    EXPECT_TRUE(s->allow(stageMove(Vector3d(0, 200, 0))));
    s->motionEnded(MotionOutcome::Completed);
    EXPECT_TRUE(s->observe(readingAt(sensorAt(kStart + Vector3d(0, 200, 0)), rng, m)));
    EXPECT_FALSE(s->allow(stageMove(Vector3d(0, 150, 0))));
    EXPECT_NE(s->message().find("whole travel"), std::string::npos) << s->message();
    // The no-go region: a move taking the tip 10 mm into the skin, while one onto the entry is fine.
    s = fresh(sensorAt(kStart));
    EXPECT_FALSE(s->allow(stageMove(Vector3d(-10, 5, -60))));
    EXPECT_EQ(s->status(), RunStatus::Limit);
    EXPECT_NE(s->message().find("beyond the skin surface"), std::string::npos) << s->message();
    s = fresh(sensorAt(kStart));
    EXPECT_TRUE(s->allow(stageMove(Vector3d(-10, 5, -50))));
    // Insertion only along the path: not from 10 mm beside the entry, nor tilted 10 deg.
    s = fresh(sensorAt(Vector3d(10, 0, 100)));
    EXPECT_FALSE(s->allow(insertion(80)));
    const Matrix3d tilt = Eigen::AngleAxisd(degToRad(10), Vector3d::UnitX()).toRotationMatrix();
    s = fresh(sensorAt(-(tilt * m.knowledge.tipInSensorMm), tilt));  // tip on the entry, axis tilted
    EXPECT_FALSE(s->allow(insertion(80)));
    EXPECT_NE(s->message().find("off the path"), std::string::npos) << s->message();
    // Along the path it goes, but not deeper than the plan allows; and once inserted, nothing else moves.
    s = fresh(sensorAt(Vector3d(0, 0, 100)));
    EXPECT_FALSE(s->allow(insertion(80 + 2 * m.boundMm + 1)));
    s = fresh(sensorAt(Vector3d(0, 0, 100)));
    ASSERT_TRUE(s->allow(insertion(80))) << s->message();
    s->motionEnded(MotionOutcome::Completed);
    ASSERT_TRUE(s->observe(readingAt(sensorAt(Vector3d(0, 0, 100)), rng, m))) << s->message();
    EXPECT_FALSE(s->allow(rotation(1, 0)));
    EXPECT_NE(s->message().find("the needle is inserted"), std::string::npos) << s->message();
}

TEST(SafetySupervisor, DocsShowTheTableAsTheCodeHasIt) {
    // docs/safety.md holds the generated table and Graphviz source between markers;
    // VRCM_UPDATE_DOCS=1 rewrites them.
    const std::string path = std::string(VRCM_RESOURCE_DIR) + "/../docs/safety.md";
    std::ifstream in(path);
    std::stringstream buf;
    buf << in.rdbuf();
    std::string doc = buf.str();
    ASSERT_FALSE(doc.empty()) << path;
    const bool update = std::getenv("VRCM_UPDATE_DOCS") != nullptr;
    auto section = [&](const std::string& name, const std::string& body) {
        const std::string begin = "<!-- generated: " + name + " (tests/control/safety/test_safety_supervisor.cpp) -->\n";
        const std::string end = "<!-- end of generated: " + name + " -->\n";
        const std::size_t a = doc.find(begin), b = doc.find(end);
        if (a == std::string::npos || b == std::string::npos || b < a) {
            ADD_FAILURE() << path << ": markers for " << name << " missing";
            return;
        }
        const std::string now = doc.substr(a + begin.size(), b - a - begin.size());
        if (update)
            doc.replace(a + begin.size(), now.size(), body);
        else
            EXPECT_EQ(now, body) << path << " is out of date: run test_control with VRCM_UPDATE_DOCS=1";
    };
    section("safety table", safetyStateMachineMarkdown());
    section("safety dot", "```dot\n" + safetyStateMachineDot() + "```\n");
    if (update) std::ofstream(path) << doc;
}
