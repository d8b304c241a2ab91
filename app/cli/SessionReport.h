#pragma once
// The run report of `vrcm report`: one self-contained HTML page (its images embedded as data
// URIs, its style inline, no script, nothing fetched) and the PNGs it embeds, from a session log
// (devices/session/SessionLog.h): the verdict and final errors, the plan (numbers and a view of
// the tip's path in the plane of the path), the calibrations with their errors and dates, the
// convergence per session step (heuristic, angle error, tip to entry), the alpha-beta path over
// the angle-to-path landscape (when the log holds the scenario), the excursion at the skin
// against its bound during the Virtual RCM phases, timings, operator actions and notes.
// Figures prefer the simulator's truth when the log has it and show the controller's
// measurements beside it; a log of real devices shows the measurements alone.
#include <string>
#include <utility>
#include <vector>

#include "devices/session/SessionLog.h"

namespace vrcm::cli {

struct ReportFile {
    std::string name;   // file name inside the report folder: "report.html", "heuristic.png"
    std::string bytes;
};

// report.html first, then the PNGs in the order the page shows them.
std::vector<ReportFile> buildSessionReport(const SessionLog& log);

}  // namespace vrcm::cli
