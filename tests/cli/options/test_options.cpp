// The command line's option table (app/cli/Options.h): parsing, refusals that name the
// option, and the help text, all from one declaration.
#include <gtest/gtest.h>

#include "app/cli/Options.h"
#include "control/core/Error.h"
#include "control/search/StrategyRegistry.h"

namespace vrcm::cli {
namespace {

std::string refusal(Options& o, const Args& a) {
    try {
        o.parse(a);
    } catch (const Failure& f) {
        EXPECT_EQ(f.kind(), ErrorKind::BadInput);
        EXPECT_EQ(std::string(f.what()).find('\n'), std::string::npos) << "one line";
        return f.what();
    }
    return "";
}
std::string refusal(Options&& o, const Args& a) { return refusal(o, a); }

struct Table {
    std::string scenario, csv, kind;
    long trials = 0;
    bool json = false;
    std::optional<unsigned long long> seed;
    double step = 2.0;
    RunParameters params;
    CalibrationMode calibration = CalibrationMode::Simulate;
    Options o{"demo", "Usage: vrcm demo KIND --scenario S", "A demonstration."};
    Table() {
        o.positional("calibration", "pivot or spin", kind, {"pivot", "spin"});
        o.text("--scenario", "S", "the scenario", scenario).required();
        o.integer("--trials", "N", "runs", trials, 1, 10);
        o.seed("--seed", "N", "first seed", seed);
        o.number("--step", "DEG", "grid step", step, 0.1, 30, "deg");
        o.text("--csv", "FILE", "per-trial CSV", csv).nonEmpty().alias("-c");
        o.flag("--json", "one JSON object", json);
        o.controller(params, calibration);
    }
};

TEST(Options, ParsesEveryKindOfOption) {
    Table t;
    ASSERT_TRUE(t.o.parse({"spin", "--scenario", "default", "--trials", "7", "--seed", "42", "--step", "0.5",
                           "-c", "x.csv", "--json", "--strategy", "fixed", "--param", "fixed.incrementDeg=2"}));
    EXPECT_EQ(t.kind, "spin");
    EXPECT_EQ(t.scenario, "default");
    EXPECT_EQ(t.trials, 7);
    EXPECT_EQ(t.seed.value(), 42u);
    EXPECT_DOUBLE_EQ(t.step, 0.5);
    EXPECT_EQ(t.csv, "x.csv");
    EXPECT_TRUE(t.json);
    EXPECT_EQ(t.params.strategy, StrategyName("fixed"));
    EXPECT_DOUBLE_EQ(*getParameter(t.params, "fixed.incrementDeg"), 2.0);
    EXPECT_TRUE(t.o.given("--trials"));
    EXPECT_FALSE(Table().o.given("--trials"));
}

TEST(Options, EveryRefusalNamesTheOption) {
    EXPECT_EQ(refusal(Table().o, {"pivot"}), "--scenario is required");
    EXPECT_EQ(refusal(Table().o, {"pivot", "--scenario"}), "--scenario needs a value");
    EXPECT_EQ(refusal(Table().o, {"pivot", "--scenario", "s", "--jsn"}),
              "unknown option '--jsn' (see 'vrcm demo --help')");
    EXPECT_EQ(refusal(Table().o, {"pivto", "--scenario", "s"}), "unknown calibration 'pivto' (pivot, spin)");
    EXPECT_EQ(refusal(Table().o, {"pivot", "extra", "--scenario", "s"}), "unexpected argument 'extra'");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--trials", "11"}),
              "--trials needs an integer from 1 to 10, not 11");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--trials", "3x"}),
              "--trials needs an integer from 1 to 10, not '3x'");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--seed", "-1"}),
              "--seed needs a non-negative integer, not '-1'");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--step", "40"}), "--step: must be within [0.1, 30] deg");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--step", "nan"}), "--step needs a finite number, not 'nan'");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--csv", ""}), "--csv needs a file name");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--workflow", "align_move"}),
              "--workflow: 'align_move' is not align-move, virtual-rcm or hybrid");
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--param", "3"}), "--param: expected KEY=VALUE, got '3'");
    EXPECT_NE(refusal(Table().o, {"--scenario", "s", "--param", "fixed.incrementDeg=100"}).find("fixed.incrementDeg"),
              std::string::npos);
}

TEST(Options, HelpListsEveryOptionOnceAndHidesNone) {
    Table t;
    const std::string h = t.o.helpText();
    EXPECT_EQ(h.rfind("Usage: vrcm demo KIND --scenario S\n", 0), 0u);
    for (const char* name : {"--scenario S", "--trials N", "--seed N", "--step DEG", "-c, --csv FILE", "--json",
                             "--workflow W", "--strategy S", "--heuristic H", "--calibration C",
                             "--param KEY=VALUE"}) {
        const std::size_t at = h.find(std::string("  ") + name);
        ASSERT_NE(at, std::string::npos) << name << "\n" << h;
        EXPECT_EQ(h.find(std::string("  ") + name, at + 1), std::string::npos) << name << " twice";
    }
    EXPECT_NE(h.find("the scenario (required)"), std::string::npos);
    EXPECT_NE(h.find("  pivot or spin\n"), std::string::npos);
    testing::internal::CaptureStdout();
    EXPECT_FALSE(t.o.parse({"--help"}));  // help printed, nothing parsed
    EXPECT_EQ(testing::internal::GetCapturedStdout(), h);
}

TEST(Options, ACommandsOwnVariantReplacesTheSharedOption) {
    RunParameters p;
    CalibrationMode c = CalibrationMode::Simulate;
    Options o("t", "Usage: t");
    o.controller(p, c);
    o.custom("--workflow", "", "", [](const std::string&) { badArgs("--workflow: always all three"); });
    EXPECT_EQ(refusal(o, {"--workflow"}), "--workflow: always all three");
    EXPECT_EQ(o.helpText().find("--workflow"), std::string::npos) << "an empty help hides the option";
}

TEST(Options, StrategyChoicesComeFromTheRegistry) {
    // A strategy registered at run time is listed in --strategy's help, parsed, and its
    // parameters are accepted by --param: the CLI names no strategy itself.
    StrategyInfo s = *findStrategy("fixed");
    s.name = "test-only";
    s.label = "A test-only strategy";
    for (ParameterInfo& i : s.parameters) i.key = "test-only." + i.key.substr(i.key.find('.') + 1);
    ASSERT_TRUE(registerStrategy(s)) << registerStrategy(s).message();
    {
        Table t;
        const std::string h = t.o.helpText();
        EXPECT_NE(h.find("fixed | adaptive | jacobian | test-only (default jacobian)"), std::string::npos) << h;
        EXPECT_NE(h.find("test-only A test-only strategy"), std::string::npos) << h;
        ASSERT_TRUE(t.o.parse({"--scenario", "s", "--strategy", "test-only", "--param", "test-only.incrementDeg=3"}));
        EXPECT_EQ(t.params.strategy, StrategyName("test-only"));
        EXPECT_EQ(*getParameter(t.params, "test-only.incrementDeg"), 3.0);
    }
    ASSERT_TRUE(unregisterStrategy("test-only"));
    EXPECT_EQ(refusal(Table().o, {"--scenario", "s", "--strategy", "test-only"}),
              "--strategy: 'test-only' is not fixed, adaptive or jacobian");
}

}  // namespace
}  // namespace vrcm::cli
