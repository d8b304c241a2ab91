// `vrcm export-sequence`: a session log (docs/session-log.md) for the tools users already have.
//   vrcm export-sequence LOG [-o FILE.igs.mha|.seq.mha|.mha] [--steps-csv FILE] [--result-csv FILE] [--json]
// -o: the tracker stream and the needle pose as a PLUS sequence metafile, one frame per tracker
// sample (NeedleToTracker, NeedleTipToTracker, their status and timestamps in PLUS's naming;
// devices/session/SessionExport.h), which 3D Slicer's Sequences module and PLUS's tools open.
// --steps-csv: the per-step trace; --result-csv: the result table row. At least one output.
// Every output is written whole or not at all, together. Exit 0 written, 2 bad input (one
// message on stderr, nothing on stdout, no file).
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/session/SessionExport.h"
#include "devices/session/SessionLog.h"

namespace vrcm::cli {

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int cmdExportSequence(const Args& args) {
    std::string logPath, out, stepsCsv, resultCsv;
    bool json = false;
    std::vector<std::pair<std::string, std::string>> files;
    SequenceFile seq;
    SessionLog log;
    try {
        Options o("export-sequence",
                  "Usage: vrcm export-sequence LOG [-o FILE.igs.mha] [--steps-csv FILE] [--result-csv FILE] [--json]",
                  "Writes a session log's tracker stream and needle pose as a PLUS sequence metafile\n"
                  "(3D Slicer: Add data, Sequences; PLUS tools), and its step trace and result as CSV.");
        o.positional("LOG", "a session log (vrcm run --record FILE)", logPath).required();
        o.text("--output", "FILE", "the sequence metafile: .igs.mha, .seq.mha or .mha", out).alias("-o").nonEmpty();
        o.text("--steps-csv", "FILE", "the per-step trace as CSV", stepsCsv).nonEmpty();
        o.text("--result-csv", "FILE", "the result table row as CSV (the planner's results columns)", resultCsv).nonEmpty();
        o.flag("--json", "print exactly one JSON object on stdout", json);
        o.footer("Exit codes: 0 written, 2 bad input (nothing written).");
        if (!o.parse(args)) return 0;
        if (out.empty() && stepsCsv.empty() && resultCsv.empty())
            badArgs("nothing to write: give -o FILE.igs.mha, --steps-csv FILE or --result-csv FILE");
        if (!out.empty() && !endsWith(out, ".mha"))
            badArgs("--output: '" + out + "' is not a .igs.mha, .seq.mha or .mha file");
        log = readSessionLog(logPath).value();
        if (!out.empty()) {
            seq = sessionSequence(log);
            if (seq.frames.empty()) badArgs(logPath + ": the log holds no tracker samples");
            files.emplace_back(out, sequenceMetafileText(seq));
        }
        if (!stepsCsv.empty()) files.emplace_back(stepsCsv, sessionStepsCsv(log));
        if (!resultCsv.empty()) files.emplace_back(resultCsv, sessionResultCsv(log).value());
        writeFilesAtomically(files).orThrow();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm export-sequence: %s\n", e.what());
        return 2;
    }
    const double span = seq.frames.empty() ? 0.0 : seq.frames.back().timestampS - seq.frames.front().timestampS;
    if (json) {
        nlohmann::ordered_json j;
        j["log"] = logPath;
        j["truncated"] = log.truncated;
        if (!out.empty()) {
            nlohmann::ordered_json names = nlohmann::ordered_json::array();
            for (const SequenceTransform& t : seq.frames.front().transforms) names.push_back(t.name);
            j["sequence"] = {{"file", out}, {"frames", seq.frames.size()}, {"transforms", names}, {"span_s", span}};
        }
        if (!stepsCsv.empty()) j["steps_csv"] = {{"file", stepsCsv}, {"rows", log.steps.size()}};
        if (!resultCsv.empty()) j["result_csv"] = {{"file", resultCsv}, {"rows", 1}};
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    if (!out.empty()) {
        std::string names;
        for (const SequenceTransform& t : seq.frames.front().transforms) names += (names.empty() ? "" : ", ") + t.name;
        std::printf("%s: %zu frames (%s), %s s of tracker stream\n", out.c_str(), seq.frames.size(), names.c_str(),
                    fixed(span, 3).c_str());
    }
    if (!stepsCsv.empty()) std::printf("%s: %zu steps\n", stepsCsv.c_str(), log.steps.size());
    if (!resultCsv.empty()) std::printf("%s: the result\n", resultCsv.c_str());
    if (log.truncated) std::printf("note: the log ends early (%s)\n", log.truncation.c_str());
    return 0;
}

}  // namespace vrcm::cli
