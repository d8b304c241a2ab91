// The strategy registry: a strategy defined and registered here, in the test, and nowhere
// else becomes a choice (allStrategies, strategyFromString), gets its parameters into the
// table (runParameterInfo, getParameter, setParameter, validate with its own check), its
// tolerance rule into the workflow, and runs every workflow; registrations are checked.
// This is the worked example of docs/controller.md, "Adding a strategy".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/search/StrategyRegistry.h"
#include "control/workflow/PlacementWorkflow.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;
using namespace vrcm::test;

namespace {

// ---- the new strategy: what would be control/search/CompassSearch.{h,cpp} ------------------

// Compass search: polls best +- step along alpha, then beta; moves to the first point that
// improves; halves the step when all four fail; done below minStepDeg, after a return to
// the best point. A poll the workflow shortened for safety is taken if it improves, else the
// robot continues to it.
struct CompassParameters {
    double stepDeg = 8.0;
    double minStepDeg = 0.002;
};

class CompassSearch : public SearchStrategy {
public:
    explicit CompassSearch(const CompassParameters& p) : p_(p) {}
    void start(const Joint2& x, const Evaluation& e) override {
        x_ = best_ = x;
        f_ = e.objective;
        step_ = p_.stepDeg;
        poll_ = 0;
        returning_ = false;
        inTransit_ = false;
    }
    StrategyDecision decide() override {
        if (inTransit_) return {false, target_};
        if (step_ < p_.minStepDeg) {
            if ((x_ - best_).norm() > 1e-12) {
                returning_ = true;
                return {false, best_};
            }
            return {true, best_};
        }
        static const Joint2 dirs[4] = {Joint2(1, 0), Joint2(-1, 0), Joint2(0, 1), Joint2(0, -1)};
        target_ = best_ + step_ * dirs[poll_];
        return {false, target_};
    }
    void observe(const Joint2& x, const Evaluation& e) override {
        x_ = x;
        inTransit_ = !returning_ && (x - target_).norm() > 1e-9 * (1.0 + target_.norm());
        if (inTransit_) {
            if (e.objective < f_) {
                inTransit_ = false;
                best_ = x;
                f_ = e.objective;
                poll_ = 0;
            }
            return;
        }
        if (returning_) {
            returning_ = false;
            best_ = x;
            f_ = e.objective;
            return;
        }
        if (e.objective < f_) {
            best_ = x;
            f_ = e.objective;
            poll_ = 0;
        } else {
            failed();
        }
    }
    void reevaluate(const Evaluation& e) override {
        if ((x_ - best_).norm() <= 1e-12) f_ = e.objective;
    }
    void refused() override {
        inTransit_ = false;
        if (returning_) {
            returning_ = false;
            best_ = x_;
            step_ = 0.0;
            return;
        }
        failed();
    }
    void beginPhase(const Joint2& x, const Evaluation& e, double, bool) override {
        const double step = step_;
        start(x, e);
        step_ = std::max(step, 4.0 * p_.minStepDeg);
    }

private:
    void failed() {
        if (++poll_ == 4) {
            poll_ = 0;
            step_ *= 0.5;
        }
    }
    CompassParameters p_;
    Joint2 x_ = Joint2::Zero(), best_ = Joint2::Zero(), target_ = Joint2::Zero();
    double f_ = 0.0, step_ = 0.0;
    int poll_ = 0;
    bool returning_ = false, inTransit_ = false;
};

// ... and its registration, the one place that says what the station needs to know.
StrategyInfo compassStrategyInfo() {
    static const ParameterBinding<CompassParameters> params =
        ParameterBinding<CompassParameters>("compass")
            .real(&CompassParameters::stepDeg, "stepDeg", "Compass first step", "deg", 0.01, 45,
                  "length of the first polls along alpha and beta")
            .real(&CompassParameters::minStepDeg, "minStepDeg", "Compass smallest step", "deg", 1e-6,
                  10, "the search ends when the step is halved below this");
    StrategyInfo s;
    s.name = "compass";
    s.label = "Compass search (test)";
    s.help = "Poll both joints in both directions, halve the step when none improves";
    s.parameters = params.infos();
    s.toleranceDeg = [](const RunParameters& p) { return params.read(p).minStepDeg; };
    s.check = [](const RunParameters& p) -> Status {
        const CompassParameters c = params.read(p);
        return c.minStepDeg <= c.stepDeg
                   ? Status::success()
                   : Status::badInput("compass.minStepDeg: must not exceed compass.stepDeg");
    };
    s.make = [](const RunParameters& p, double) -> std::unique_ptr<SearchStrategy> {
        return std::make_unique<CompassSearch>(params.read(p));
    };
    return s;
}

// Registered for the duration of one test.
struct Registered {
    Registered() { registerStrategy(compassStrategyInfo()).orThrow(); }
    ~Registered() { unregisterStrategy("compass").orThrow(); }
};

bool hasKey(const std::string& key) {
    for (const ParameterInfo& i : runParameterInfo())
        if (i.key == key) return true;
    return false;
}

}  // namespace

TEST(StrategyRegistry, BuiltInsInContractOrder) {
    const std::vector<StrategyInfo> all = registeredStrategies();
    ASSERT_GE(all.size(), 3u);
    EXPECT_EQ(all[0].name, "fixed");
    EXPECT_EQ(all[1].name, "adaptive");
    EXPECT_EQ(all[2].name, "jacobian");
    for (const StrategyInfo& s : all) {
        EXPECT_FALSE(s.label.empty()) << s.name;
        EXPECT_FALSE(s.help.empty()) << s.name;
        EXPECT_TRUE(s.make) << s.name;
        for (const ParameterInfo& i : s.parameters) EXPECT_EQ(i.key.rfind(s.name + ".", 0), 0u) << i.key;
    }
    EXPECT_EQ(strategyNameList("or"), "fixed, adaptive or jacobian");
    EXPECT_EQ(strategyNameList("|"), "fixed | adaptive | jacobian");
    // Tolerance rules: jacobian its toleranceDeg, adaptive its minDeg, fixed none (its rule).
    RunParameters p;
    p.strategy = StrategyName("jacobian");
    EXPECT_EQ(strategyToleranceDeg(p), 0.01);
    p.strategy = StrategyName("adaptive");
    EXPECT_EQ(strategyToleranceDeg(p), 0.005);
    p.strategy = StrategyName("fixed");
    EXPECT_EQ(strategyToleranceDeg(p), 0.0);
    EXPECT_FALSE(unregisterStrategy("fixed")) << "built-in strategies stay";
}

TEST(StrategyRegistry, RefusesBadRegistrations) {
    StrategyInfo s = compassStrategyInfo();
    s.name = "fixed";
    EXPECT_NE(registerStrategy(s).message().find("already registered"), std::string::npos);
    s = compassStrategyInfo();
    s.name = "sensing";
    EXPECT_FALSE(registerStrategy(s));
    s = compassStrategyInfo();
    s.name = "";
    EXPECT_FALSE(registerStrategy(s));
    s = compassStrategyInfo();
    s.parameters[0].key = "fixed.stepDeg";
    EXPECT_NE(registerStrategy(s).message().find("fixed.stepDeg"), std::string::npos);
    s = compassStrategyInfo();
    s.parameters[1].key = s.parameters[0].key;
    EXPECT_NE(registerStrategy(s).message().find("twice"), std::string::npos);
    s = compassStrategyInfo();
    s.parameters[0].defaultValue = 99;
    EXPECT_NE(registerStrategy(s).message().find("outside"), std::string::npos);
    s = compassStrategyInfo();
    s.make = nullptr;
    EXPECT_FALSE(registerStrategy(s));
    EXPECT_FALSE(findStrategy("compass")) << "a refused registration leaves nothing behind";
}

TEST(StrategyRegistry, ARegisteredStrategyIsAChoiceWithParametersAndRuns) {
    EXPECT_FALSE(strategyFromString("compass"));
    EXPECT_FALSE(hasKey("compass.stepDeg"));
    {
        const Registered registered;
        // A choice like the built-ins, listed after them.
        ASSERT_TRUE(strategyFromString("compass"));
        const std::vector<StrategyName> all = allStrategies();
        EXPECT_EQ(all.back(), StrategyName("compass"));
        EXPECT_EQ(strategyNameList("or"), "fixed, adaptive, jacobian or compass");
        // Its parameters are in the table, between the built-in strategies' and the workflow's.
        const std::vector<ParameterInfo> table = runParameterInfo();
        const auto at = [&](const std::string& key) {
            return std::find_if(table.begin(), table.end(), [&](const ParameterInfo& i) { return i.key == key; }) -
                   table.begin();
        };
        ASSERT_TRUE(hasKey("compass.stepDeg"));
        EXPECT_GT(at("compass.stepDeg"), at("jacobian.noiseFactor"));
        EXPECT_LT(at("compass.minStepDeg"), at("excursionBoundMm"));
        RunParameters p;
        EXPECT_EQ(*getParameter(p, "compass.stepDeg"), 8.0);
        EXPECT_TRUE(setParameter(p, "compass.stepDeg", 6.0).ok());
        EXPECT_EQ(*getParameter(p, "compass.stepDeg"), 6.0);
        EXPECT_NE(setParameter(p, "compass.stepDeg", 50.0).message().find("outside"),
                  std::string::npos);
        // Its own check runs in validate(); its tolerance rule reaches the workflow.
        p.strategy = StrategyName("compass");
        EXPECT_TRUE(validate(p).ok());
        EXPECT_EQ(strategyToleranceDeg(p), 0.002);
        RunParameters bad = p;
        EXPECT_TRUE(setParameter(bad, "compass.minStepDeg", 7.0).ok());
        EXPECT_NE(validate(bad).message().find("compass.minStepDeg"), std::string::npos);

        // It runs: every workflow, noise-free, to an aligned insertion.
        for (WorkflowKind wk : allWorkflows()) {
            std::mt19937_64 rng(11);
            for (int trial = 0; trial < 4; ++trial) {
                ModelRobot w;
                Plan plan;
                randomGeometry(rng, w, plan, 10.0, 40.0);
                RunParameters r = p;
                r.workflow = wk;
                ASSERT_TRUE(setParameter(r, "maxRotationSteps", 5000).ok());
                // Near the patient every poll travels at the excursion bound's pace: small polls.
                if (wk == WorkflowKind::VirtualRcm) {
                    ASSERT_TRUE(setParameter(r, "compass.stepDeg", 1.0).ok());
                }
                std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), r);
                const DriveLog log = drive(*wf, w, plan);
                SCOPED_TRACE(std::string(toString(wk)) + " trial " + std::to_string(trial));
                ASSERT_EQ(log.finished.status, RunStatus::Ok) << log.finished.message;
                EXPECT_TRUE(log.finished.converged);
                EXPECT_LT(log.angleAtEndDeg, 0.05);
                EXPECT_EQ(wf->progress().steps.rotation, log.rotations);
            }
        }
    }
    // Unregistered again: gone from the choices and the table, and refused by validate().
    EXPECT_FALSE(strategyFromString("compass"));
    EXPECT_FALSE(hasKey("compass.stepDeg"));
    RunParameters p;
    p.strategy = StrategyName("compass");
    EXPECT_NE(validate(p).message().find("'compass'"), std::string::npos) << validate(p).message();
    EXPECT_FALSE(unregisterStrategy("compass"));
}
