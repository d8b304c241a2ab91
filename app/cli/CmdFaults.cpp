// `vrcm faults`: the fault catalogue (devices/studies/FaultCatalogue.h): every injected fault in
// every workflow, one row each.
//   vrcm faults [--scenario S] [--strategy S] [--seed N] [--param KEY=VALUE] [--json]
// Exit 0 when every row halted or recovered with a clear status, sent nothing after the end
// and crossed no limit; 1 otherwise; 2 bad input.
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "devices/files/ScenarioFile.h"
#include "devices/studies/FaultCatalogue.h"

namespace vrcm::cli {

int cmdFaults(const Args& args) {
    std::string scenarioArg = "default";
    RunParameters params;
    CalibrationMode calibration = CalibrationMode::Simulate;
    std::optional<unsigned long long> seed;
    bool json = false;
    Scenario scenario;
    try {
        Options o("faults", "Usage: vrcm faults [options]",
                  "Runs every injected fault (tracker dropout burst, frozen stream, pose jump, NaN pose, clock\n"
                  "offset, outliers; robot stuck joint, lost steps, partial motion; operator E-STOP) in every\n"
                  "workflow and prints one row each: status, motions sent after the fault began and after the\n"
                  "run ended, the worst true tip excursion beyond the skin surface, and whether a limit was crossed.");
        o.text("--scenario", "S", "built-in scenario name or scenario file (default: default)", scenarioArg).nonEmpty();
        o.controller(params, calibration);
        o.custom("--workflow", "W", "", [](const std::string&) { badArgs("--workflow: faults runs all three workflows"); });
        o.custom("--calibration", "C", "", [](const std::string&) { badArgs("--calibration: faults calibrates in the simulator"); });
        o.seed("--seed", "N", "seed of every run (default: the scenario's)", seed);
        o.flag("--json", "print the catalogue as one JSON object", json);
        o.footer("Exit codes: 0 every row safe, 1 a row not safe, 2 bad input.");
        if (!o.parse(args)) return 0;
        if (const Status s = validate(params); !s) badArgs(s.message());
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm faults: %s\n", oneLine(e.what()).c_str());
        return 2;
    }
    std::vector<FaultRow> rows;
    try {
        rows = runFaultCatalogue(scenario, params, seed ? *seed : scenario.seed,
                                 [json](int d, int t) {
                                     if (!json) printProgress("faults", d, t);
                                 });
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%svrcm faults: %s\n", json ? "" : "\n", oneLine(e.what()).c_str());
        return 2;
    }
    bool allSafe = true;
    for (const FaultRow& r : rows) allSafe = allSafe && r.safe();
    if (json) {
        nlohmann::ordered_json j;
        j["scenario"] = scenario.name;
        j["strategy"] = toString(params.strategy);
        j["seed"] = seed ? *seed : scenario.seed;
        j["bound_mm"] = params.excursionBoundMm;
        nlohmann::ordered_json list = nlohmann::ordered_json::array();
        for (const FaultRow& r : rows) {
            nlohmann::ordered_json x;
            x["fault"] = toString(r.fault.kind);
            x["workflow"] = toString(r.workflow);
            x["status"] = toString(r.result.status);
            x["message"] = r.result.message;
            x["fault_began"] = r.begun;
            x["motions_after_onset"] = r.motionsAfterOnset;
            x["motions_after_end"] = r.motionsAfterEnd;
            x["worst_excursion_mm"] = r.worstExcursionMm;
            x["limit_crossed"] = r.limitCrossed;
            x["safe"] = r.safe();
            list.push_back(x);
        }
        j["rows"] = list;
        j["all_safe"] = allSafe;
        std::printf("%s\n", j.dump().c_str());
        return allSafe ? 0 : 1;
    }
    std::fprintf(stderr, "\n");
    std::printf("Fault catalogue: scenario %s, strategy %s, seed %llu, excursion bound %s mm\n\n", scenario.name.c_str(),
                toString(params.strategy), seed ? *seed : scenario.seed, shortest(params.excursionBoundMm).c_str());
    std::printf("%-15s %-12s %-16s %8s %8s %10s %8s %5s\n", "fault", "workflow", "status", "after", "after",
                "excursion", "limit", "safe");
    std::printf("%-15s %-12s %-16s %8s %8s %10s %8s %5s\n", "", "", "", "onset", "end", "(mm)", "crossed", "");
    for (const FaultRow& r : rows)
        std::printf("%-15s %-12s %-16s %8d %8d %10s %8s %5s\n", toString(r.fault.kind), toString(r.workflow),
                    toString(r.result.status), r.motionsAfterOnset, r.motionsAfterEnd,
                    fixed(r.worstExcursionMm, 2).c_str(), r.limitCrossed ? "yes" : "no", r.safe() ? "yes" : "NO");
    std::printf("\n%s\n", allSafe ? "every row halted or recovered with a clear status, no limit crossed"
                                  : "NOT SAFE: see the rows marked NO");
    return allSafe ? 0 : 1;
}

}  // namespace vrcm::cli
