// The run types: choice names round-trip, every parameter of the table (sensing, each
// registered strategy's, the workflow's) has its default within its range and is read and
// written by key, and validate() refuses bad values and combinations.
#include <gtest/gtest.h>

#include "control/workflow/RunTypes.h"

using namespace vrcm;

TEST(RunTypes, NamesRoundTripAndParametersAreValidated) {
    for (WorkflowKind w : allWorkflows()) EXPECT_EQ(*workflowFromString(toString(w)), w);
    for (const StrategyName& s : allStrategies()) EXPECT_EQ(*strategyFromString(toString(s)), s);
    for (HeuristicKind h : allHeuristics()) EXPECT_EQ(*heuristicFromString(toString(h)), h);
    EXPECT_FALSE(workflowFromString("hybird"));
    RunParameters p;
    EXPECT_TRUE(validate(p).ok());
    for (const ParameterInfo& i : runParameterInfo()) {
        EXPECT_EQ(*getParameter(p, i.key), i.defaultValue) << i.key;
        EXPECT_GE(i.defaultValue, i.minValue) << i.key;
        EXPECT_LE(i.defaultValue, i.maxValue) << i.key;
    }
    EXPECT_TRUE(setParameter(p, "fixed.incrementDeg", 2.0).ok());
    EXPECT_EQ(*getParameter(p, "fixed.incrementDeg"), 2.0);
    EXPECT_NE(setParameter(p, "fixed.incrementDeg", 100.0).message().find("fixed.incrementDeg"),
              std::string::npos);
    EXPECT_EQ(*getParameter(p, "fixed.incrementDeg"), 2.0);
    EXPECT_NE(setParameter(p, "no.such", 1.0).message().find("unknown"), std::string::npos);
    EXPECT_NE(setParameter(p, "sensing.samples", 2.5).message().find("integer"), std::string::npos);
    p.workflow = WorkflowKind::AlignMove;
    p.heuristic = HeuristicKind::Distance;
    EXPECT_NE(validate(p).message().find("heuristic"), std::string::npos);
}

TEST(RunTypes, StrategyParametersKeepTheirKeysAndOrder) {
    // The contract's strategy names and the --param keys of the built-in strategies stay.
    std::vector<std::string> names;
    for (const StrategyName& s : allStrategies()) names.push_back(s.str());
    ASSERT_GE(names.size(), 3u);
    EXPECT_EQ(names[0], "fixed");
    EXPECT_EQ(names[1], "adaptive");
    EXPECT_EQ(names[2], "jacobian");
    EXPECT_EQ(RunParameters{}.strategy, StrategyName("jacobian"));
    std::vector<std::string> keys;
    for (const ParameterInfo& i : runParameterInfo()) keys.push_back(i.key);
    const std::vector<std::string> expected = {"sensing.samples",
                                               "sensing.fineSamples",
                                               "sensing.finalSamples",
                                               "sensing.minSamples",
                                               "sensing.fineStdErrDeg",
                                               "sensing.fineStdErrMm",
                                               "sensing.targetStdErrDeg",
                                               "sensing.targetStdErrMm",
                                               "sensing.timeoutS",
                                               "sensing.jitterCorrelationS",
                                               "sensing.estimateCorrelation",
                                               "sensing.floorFraction",
                                               "sensing.floorFractionMm",
                                               "sensing.floorMm",
                                               "sensing.floorDeg",
                                               "sensing.moveErrorFraction",
                                               "sensing.carryRotations",
                                               "sensing.approachFraction",
                                               "sensing.finalFraction",
                                               "fixed.incrementDeg",
                                               "fixed.halvings",
                                               "adaptive.initialDeg",
                                               "adaptive.growFactor",
                                               "adaptive.shrinkFactor",
                                               "adaptive.maxDeg",
                                               "adaptive.minDeg",
                                               "adaptive.gainNear",
                                               "adaptive.gainFar",
                                               "adaptive.gainSlope",
                                               "jacobian.probeDeg",
                                               "jacobian.trustRadiusDeg",
                                               "jacobian.damping",
                                               "jacobian.toleranceDeg",
                                               "jacobian.noiseFactor",
                                               "jacobian.finalReadingDeg",
                                               "excursionBoundMm",
                                               "maxLeverMm",
                                               "excursionSafetyFactor",
                                               "sweptCompensation",
                                               "toolTipUncertaintyMm",
                                               "trackerStaticErrorMm",
                                               "trackerStaticLengthMm",
                                               "moveErrorBound",
                                               "maxStepDeg",
                                               "coarseToleranceDeg",
                                               "entryToleranceMm",
                                               "maxEntryMoves",
                                               "depthToleranceMm",
                                               "maxRotationSteps",
                                               "acceptAngleDeg"};
    EXPECT_EQ(keys, expected);
    // Defaults as documented in docs/controller.md.
    RunParameters p;
    EXPECT_EQ(*getParameter(p, "fixed.incrementDeg"), 1.5);
    EXPECT_EQ(*getParameter(p, "fixed.halvings"), 0.0);
    EXPECT_EQ(*getParameter(p, "adaptive.minDeg"), 0.005);
    EXPECT_EQ(*getParameter(p, "jacobian.toleranceDeg"), 0.01);
    // Integers are stored as integers; the adaptive gains are checked together.
    EXPECT_TRUE(setParameter(p, "fixed.halvings", 3.0).ok());
    EXPECT_EQ(*getParameter(p, "fixed.halvings"), 3.0);
    EXPECT_TRUE(setParameter(p, "adaptive.gainFar", 0.9).ok());
    EXPECT_NE(validate(p).message().find("adaptive.gainFar"), std::string::npos)
        << validate(p).message();
    // An unknown strategy, or a value planted out of range, is refused by name.
    RunParameters q;
    q.strategy = StrategyName("newton");
    EXPECT_NE(validate(q).message().find("'newton'"), std::string::npos) << validate(q).message();
    EXPECT_FALSE(strategyFromString("newton"));
    RunParameters r;
    r.strategyParameters["fixed.incrementDeg"] = 100.0;
    EXPECT_NE(validate(r).message().find("fixed.incrementDeg"), std::string::npos);
    RunParameters t;
    t.strategyParameters["fixed.nothing"] = 1.0;
    EXPECT_NE(validate(t).message().find("fixed.nothing"), std::string::npos);
}
