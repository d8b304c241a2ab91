// `vrcm report`: a session log (docs/session-log.md) as a page a person reads.
//   vrcm report LOG -o DIR [--json]
// Writes DIR/report.html, self-contained (its images embedded, its style inline, nothing
// fetched), and the PNGs it embeds (app/cli/SessionReport.h), all together or none; DIR is
// made when missing. Exit 0 written, 2 bad input (one message on stderr, nothing on stdout, no
// file).
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "app/cli/SessionReport.h"
#include "devices/files/AtomicFile.h"
#include "devices/session/SessionLog.h"

namespace vrcm::cli {

int cmdReport(const Args& args) {
    std::string logPath, dir;
    bool json = false;
    std::vector<ReportFile> files;
    SessionLog log;
    try {
        Options o("report", "Usage: vrcm report LOG -o DIR [--json]",
                  "Writes a run report from a session log: DIR/report.html (self-contained) and the PNGs it\n"
                  "embeds: verdict, final errors, plan, calibrations, convergence, alpha-beta path,\n"
                  "excursion at the skin, timings.");
        o.positional("LOG", "a session log (vrcm run --record FILE)", logPath).required();
        o.text("--output", "DIR", "the folder to write into (made when missing)", dir).alias("-o").required().nonEmpty();
        o.flag("--json", "print exactly one JSON object on stdout", json);
        o.footer("Exit codes: 0 written, 2 bad input (nothing written).");
        if (!o.parse(args)) return 0;
        namespace fs = std::filesystem;
        if (fs::exists(dir) && !fs::is_directory(dir)) badArgs("--output: '" + dir + "' is a file, not a folder");
        log = readSessionLog(logPath).value();
        files = buildSessionReport(log);
        const bool made = !fs::exists(dir);
        std::error_code ec;
        if (made && !fs::create_directories(dir, ec))
            throw Failure(ErrorKind::Io, "cannot make the folder '" + dir + "'");
        std::vector<std::pair<std::string, std::string>> out;
        for (const ReportFile& f : files) out.emplace_back((fs::path(dir) / f.name).string(), f.bytes);
        if (Status s = writeFilesAtomically(out); !s) {
            if (made) fs::remove(dir, ec);
            s.orThrow();
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm report: %s\n", e.what());
        return 2;
    }
    const std::string page = (std::filesystem::path(dir) / "report.html").string();
    if (json) {
        nlohmann::ordered_json j;
        j["log"] = logPath;
        j["report"] = page;
        nlohmann::ordered_json images = nlohmann::ordered_json::array();
        for (std::size_t i = 1; i < files.size(); ++i) images.push_back(files[i].name);
        j["images"] = images;
        j["truncated"] = log.truncated;
        j["status"] = log.result ? toString(log.result->status) : "cut-short";
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    std::printf("%s: the report, with %zu images embedded (also written beside it)\n", page.c_str(), files.size() - 1);
    return 0;
}

}  // namespace vrcm::cli
