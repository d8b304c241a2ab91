#include "app/cli/Commands.h"

#include <cstdio>
#include <mutex>

namespace vrcm::cli {

// Each subcommand lives in its own file (Cmd<Name>.cpp).
int cmdVersion(const Args& args);
int cmdScenario(const Args& args);
int cmdCalibrate(const Args& args);
int cmdRun(const Args& args);
int cmdTable1(const Args& args);
int cmdLandscape(const Args& args);
int cmdMontecarlo(const Args& args);
int cmdPropagate(const Args& args);
int cmdPhantom(const Args& args);
int cmdRegister(const Args& args);
int cmdDistortion(const Args& args);
int cmdTimeBudget(const Args& args);
int cmdReplay(const Args& args);
int cmdExportSequence(const Args& args);
int cmdReport(const Args& args);
int cmdFaults(const Args& args);
int cmdServeBrp(const Args& args);

const std::vector<Command>& commands() {
    static const std::vector<Command> all = {
        {"version", "print the version", cmdVersion},
        {"scenario", "show, export or list scenarios", cmdScenario},
        {"calibrate", "pivot, spin or stage calibration in the simulator", cmdCalibrate},
        {"run", "one simulated needle placement (workflow, strategy, metrics)", cmdRun},
        {"table1", "the article's Table I beside ours (three sets x three workflows)", cmdTable1},
        {"landscape", "a heuristic over the alpha-beta grid (CSV, heat map, sweeps)", cmdLandscape},
        {"montecarlo", "many seeded runs: statistics, histograms", cmdMontecarlo},
        {"propagate", "error propagation of the heuristics at a pose", cmdPropagate},
        {"phantom", "write the CT phantom (NRRD, NIfTI, DICOM, markups, ImageToTracker)",
         cmdPhantom},
        {"register", "fiducial registration image to tracker (FRE, residuals, TRE)", cmdRegister},
        {"distortion", "accuracy against the tracker's field distortion (CSV, plots)",
         cmdDistortion},
        {"timebudget",
         "the sensing's time budget: procedure time against accuracy per tracker (CSV, plot)",
         cmdTimeBudget},
        {"replay", "a session log against today's controller; what-if re-runs", cmdReplay},
        {"export-sequence", "a session log as a PLUS/Slicer sequence metafile and CSV",
         cmdExportSequence},
        {"report", "a session log as an HTML run report with its plots", cmdReport},
        {"faults",
         "the fault catalogue: every injected fault in every workflow, halted or recovered",
         cmdFaults},
        {"serve-brp", "act as a ProstateBRP robot for 3D Slicer navigation (OpenIGTLink)",
         cmdServeBrp},
    };
    return all;
}

void printProgress(const char* what, int done, int total) {
    static std::mutex mu;
    static int lastPct = -1;
    std::lock_guard<std::mutex> lock(mu);
    const int pct = total > 0 ? done * 100 / total : 100;
    if (pct == lastPct && done != total) return;
    lastPct = done == total ? -1 : pct;
    const int width = 40, fill = width * pct / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%d/%d)", what, fill,
                 "########################################", width - fill, "", pct, done, total);
    std::fflush(stderr);
}

}  // namespace vrcm::cli
