// `vrcm replay`: a session log (docs/session-log.md) against today's controller.
//   vrcm replay LOG [--tolerance T] [--json]
//       the controller re-run on the recorded readings and motion outcomes, decision by
//       decision (devices/session/SessionReplay.h); the first divergence is printed (event
//       index, phase, expected and actual command). Exit 0 all identical, 1 a divergence.
//   vrcm replay LOG --what-if KEY=VALUE [--what-if KEY=VALUE ...] [--json]
//       a recorded simulated run again with other settings, beside the recorded result and a
//       re-run with the recorded settings. Exit 0 when the what-if run ends ok, 1 when it stops.
// Exit 2 for bad input (an unreadable log, a newer log version, an unknown key), with one
// message on stderr and nothing on stdout.
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "devices/session/SessionLog.h"
#include "devices/session/SessionReplay.h"

namespace vrcm::cli {

namespace {

using Json = nlohmann::ordered_json;

void printDecisions(const SessionLog& log, const ReplayReport& rep, bool json) {
    const std::string what = log.params ? std::string(toString(log.params->workflow)) + " / " +
                                              toString(log.params->strategy)
                                        : std::string("no parameters");
    if (json) {
        Json j;
        j["log"] = log.path;
        j["workflow"] = log.params ? toString(log.params->workflow) : "";
        j["strategy"] = log.params ? toString(log.params->strategy) : "";
        j["decisions"] = rep.decisions;
        j["checked"] = rep.checked;
        j["identical"] = rep.identical();
        j["truncated"] = rep.truncated;
        j["notes"] = rep.notes;
        if (rep.divergence) {
            const ReplayDivergence& d = *rep.divergence;
            j["divergence"] = {{"event", d.event},
                               {"decision", d.decision},
                               {"phase", d.phase},
                               {"actual_phase", d.actualPhase},
                               {"field", d.field},
                               {"expected", Json::parse(requestJson(d.expected))},
                               {"actual", Json::parse(requestJson(d.actual))}};
        } else {
            j["divergence"] = nullptr;
        }
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("replay %s: %d decisions of %s (recorded by %s %s, %s)\n", log.path.c_str(), rep.decisions,
                what.c_str(), log.program.c_str(), log.version.c_str(), log.createdUtc.c_str());
    if (rep.truncated) std::printf("note: the log ends early (%s); the decisions it holds were checked\n", log.truncation.c_str());
    for (const std::string& n : rep.notes) std::printf("note: %s\n", n.c_str());
    if (!rep.divergence) {
        std::printf("identical: today's controller makes all %d decisions the same\n", rep.checked);
        return;
    }
    const ReplayDivergence& d = *rep.divergence;
    std::printf("first divergence at event %d (decision %d, phase %s%s): %s differs after %d identical decisions\n",
                d.event, d.decision, d.phase.c_str(),
                d.actualPhase != d.phase ? (", today " + d.actualPhase).c_str() : "", d.field.c_str(), rep.checked);
    std::printf("  expected  %s\n", describeRequest(d.expected).c_str());
    std::printf("  actual    %s\n", describeRequest(d.actual).c_str());
}

Json resultJson(const RunResult& r) {
    Json j = Json::parse(runResultJson(r));
    j["heuristic"] = toString(r.heuristic);
    return j;
}

void printWhatIf(const SessionLog& log, const WhatIfReport& rep, bool json) {
    if (json) {
        Json j;
        j["log"] = log.path;
        Json changes = Json::object();
        for (const auto& [k, v] : rep.changes) changes[k] = v;
        j["changes"] = changes;
        j["seed"] = rep.seed;
        j["calibration"] = rep.calibration;
        j["recorded"] = resultJson(rep.recorded);
        j["rerun"] = resultJson(rep.rerun);
        j["what_if"] = resultJson(rep.whatIf);
        j["notes"] = rep.notes;
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::string changes;
    for (const auto& [k, v] : rep.changes) changes += (changes.empty() ? "" : ", ") + k + "=" + v;
    std::printf("what-if on %s (scenario %s, seed %llu, calibration %s): %s\n", log.path.c_str(),
                rep.recorded.scenario.c_str(), rep.seed, rep.calibration.c_str(), changes.c_str());
    const RunResult* cols[3] = {&rep.recorded, &rep.rerun, &rep.whatIf};
    const auto row = [&](const char* label, auto cell) {
        std::printf("  %-28s", label);
        for (const RunResult* r : cols) std::printf(" %14s", cell(*r).c_str());
        std::printf("\n");
    };
    std::printf("  %-28s %14s %14s %14s\n", "", "recorded", "re-run", "what-if");
    row("workflow", [](const RunResult& r) { return std::string(toString(r.workflow)); });
    row("strategy", [](const RunResult& r) { return std::string(toString(r.strategy)); });
    row("heuristic", [](const RunResult& r) { return std::string(toString(r.heuristic)); });
    row("status", [](const RunResult& r) { return std::string(toString(r.status)); });
    row("converged", [](const RunResult& r) { return std::string(r.converged ? "yes" : "no"); });
    row("rotation steps", [](const RunResult& r) { return std::to_string(r.steps.rotation); });
    row("translation steps", [](const RunResult& r) { return std::to_string(r.steps.translation); });
    row("insertion steps", [](const RunResult& r) { return std::to_string(r.steps.insertion); });
    row("initial angle error (deg)", [](const RunResult& r) { return fixed(r.initialAngleErrorDeg, 3); });
    row("final angle error (deg)", [](const RunResult& r) { return fixed(r.finalAngleErrorDeg, 3); });
    row("entry error (mm)", [](const RunResult& r) { return fixed(r.finalEntryErrorMm, 3); });
    row("target displacement (mm)", [](const RunResult& r) { return fixed(r.finalTargetDisplacementMm, 3); });
    row("simulated time (s)", [](const RunResult& r) { return fixed(r.simTimeS, 2); });
    row("controller compute (ms)", [](const RunResult& r) { return fixed(r.computeTimeMs, 3); });
    for (const std::string& n : rep.notes) std::printf("note: %s\n", n.c_str());
}

}  // namespace

int cmdReplay(const Args& args) {
    std::string logPath;
    std::vector<std::pair<std::string, std::string>> changes;
    double tolerance = 1e-9;
    bool json = false;
    SessionLog log;
    try {
        Options o("replay", "Usage: vrcm replay LOG [--tolerance T] [--json]\n       vrcm replay LOG --what-if KEY=VALUE ... [--json]",
                  "Checks a session log against today's controller: the controller is fed the recorded\n"
                  "readings and motion outcomes and must decide every command as recorded. With --what-if,\n"
                  "re-runs a recorded simulated run with other settings and compares the results.");
        o.positional("LOG", "a session log (vrcm run --record FILE)", logPath).required();
        o.custom("--what-if", "KEY=VALUE",
                 "re-run with this setting changed (repeatable): workflow, strategy,\n"
                 "heuristic, insert, seed, calibration (simulate|ideal|recorded) or a --param key",
                 [&changes](const std::string& v) {
                     const std::size_t eq = v.find('=');
                     if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
                         badArgs("--what-if: '" + v + "' is not KEY=VALUE");
                     changes.emplace_back(v.substr(0, eq), v.substr(eq + 1));
                 });
        o.number("--tolerance", "T", "relative tolerance of a command's increments (default 1e-9)", tolerance, 0.0, 1.0);
        o.flag("--json", "print exactly one JSON object on stdout", json);
        o.footer("Exit codes: 0 identical (what-if: the what-if run ended ok), 1 a divergence (what-if: it\n"
                 "stopped), 2 bad input.");
        if (!o.parse(args)) return 0;
        log = readSessionLog(logPath).value();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm replay: %s\n", e.what());
        return 2;
    }
    if (!changes.empty()) {
        Result<WhatIfReport> rep = whatIf(log, changes);
        if (!rep) {
            std::fprintf(stderr, "vrcm replay: %s\n", rep.message().c_str());
            return 2;
        }
        printWhatIf(log, *rep, json);
        return rep->whatIf.status == RunStatus::Ok ? 0 : 1;
    }
    Result<ReplayReport> rep = replayDecisions(log, tolerance);
    if (!rep) {
        std::fprintf(stderr, "vrcm replay: %s\n", rep.message().c_str());
        return 2;
    }
    printDecisions(log, *rep, json);
    return rep->identical() ? 0 : 1;
}

}  // namespace vrcm::cli
