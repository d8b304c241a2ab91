// `vrcm run`: one needle placement (../shared/contract.md, "The command line").
//   vrcm run --scenario FILE [--workflow W] [--strategy S] [--heuristic H]
//            [--calibration simulate|ideal|FILE] [--seed N] [--param KEY=VALUE ...] [--json]
//            [--tracker URL] [--robot URL] [--slicer-link [HOST:]PORT] [--record FILE]
// The devices come from the device factory (devices/DeviceFactory.h), the run from the
// station builder (devices/session/Station.h), as in the planner. With --json stdout is
// exactly one JSON object with the contract's fields. Exit codes: 0 ok, 1 a run that stopped
// (any other status), 2 bad input (one message on stderr, nothing on stdout). --record FILE writes
// the session log (devices/session/SessionLog.h, docs/session-log.md): FILE.recording while the
// run goes on, renamed to FILE when it is over; nothing when the run never started.
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "app/Version.h"
#include "app/cli/Options.h"
#include "app/cli/RunReport.h"
#include "devices/DeviceFactory.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/SessionLog.h"
#include "devices/session/Station.h"
#include "devices/slicer/SlicerLink.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

int cmdRun(const Args& args) {
    std::string scenarioArg;
    RunParameters params;
    CalibrationMode studyCalibration = CalibrationMode::Simulate;  // replaced below
    CalibrationSource calibration = CalibrationSource::simulate();
    std::optional<unsigned long long> seed;
    bool json = false;
    std::string trackerUrl = "sim", robotUrl = "sim", slicerLink, record;
    Scenario scenario;
    try {
        Options o("run", "Usage: vrcm run --scenario NAME|FILE [options]",
                  "Runs one needle placement in the simulated world and reports the contract's metrics\n"
                  "(from the simulator's ground truth).");
        o.text("--scenario", "S", "built-in scenario name or scenario file", scenarioArg).required();
        o.controller(params, studyCalibration);
        o.custom("--calibration", "C",
                 "simulate (default: pivot, spin and stage calibration in the\n"
                 "simulated world first) | ideal (true tool and stage matrix) |\n"
                 "FILE (a calibration file: docs/calibration-format.md)",
                 [&calibration](const std::string& v) {
                     calibration = CalibrationSource::fromText(v);
                     if (calibration.kind != CalibrationSource::Kind::File) return;
                     // Read now: a bad file is bad input, refused before anything runs.
                     Result<CalibrationFile> f = loadCalibrationFile(v);
                     Result<CalibrationSet> set = f ? f->calibrationSet() : Result<CalibrationSet>(f.error());
                     if (!set) {
                         badArgs("--calibration: '" + v + "' is not simulate, ideal or a usable calibration file (" +
                                 (f ? v + ": " : "") + set.message() + ")");
                     }
                 });
        o.seed("--seed", "N", "seed of the simulated world (default: the scenario's)", seed);
        o.flag("--json", "print exactly one JSON object on stdout", json);
        o.custom("--tracker", "URL", "sim (default) or igtl://HOST[:PORT][/TOOL][?mode=poll...]",
                 [&](const std::string& v) { trackerUrl = parseDeviceUrl(v, DeviceRole::Tracker).value().text; });
        o.custom("--robot", "URL", "sim (default) or igtl://HOST[:PORT]: a vrcm-sim-server",
                 [&](const std::string& v) { robotUrl = parseDeviceUrl(v, DeviceRole::Robot).value().text; });
        o.custom("--slicer-link", "[HOST:]PORT[/v1]",
                 "stream the needle, entry/target and status to 3D Slicer\n"
                 "(OpenIGTLink header v2 with PLUS's TransformStatus; /v1 for old peers)",
                 [&](const std::string& v) {
                     slicerLinkConfig(v);  // refuse a malformed [HOST:]PORT now
                     slicerLink = v;
                 });
        o.text("--record", "FILE",
               "write the session log (JSON Lines; FILE.gz compressed): replay,\n"
               "export-sequence and report read it (docs/session-log.md)",
               record)
            .nonEmpty();
        o.footer("Exit codes: 0 ok, 1 the run stopped (status says why), 2 bad input.");
        if (!o.parse(args)) return 0;
        if (const Status s = validate(params); !s) badArgs(s.message());
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm run: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }

    StationRun run;
    std::unique_ptr<SessionRecorder> recorder;
    try {
        std::unique_ptr<SlicerLink> link;
        std::function<void(const StepEvent&)> onEvent;
        if (!slicerLink.empty()) {
            link = std::make_unique<SlicerLink>(slicerLinkConfig(slicerLink));
            link->start();
            std::fprintf(stderr, "vrcm run: Slicer link on port %d\n", link->port());
            link->publishPlan(scenario.plan.entryMm, scenario.plan.targetMm);
            onEvent = [&link](const StepEvent& e) { link->publishStep(e); };
        }
        DeviceContext context;
        context.scenario = scenario;
        context.seed = seed;
        std::unique_ptr<DeviceSet> devices = makeDevices(trackerUrl, robotUrl, context).value();
        StationSetup setup = StationSetup::forScenario(scenario, params);
        setup.calibration = calibration;
        setup.seed = seed;
        // A served simulator must serve this very scenario; real devices (no simulator) take
        // the scenario's plan and faults only, and the metrics are then what the tracker
        // measured (issue 12, defect 1: any tracker URL with any robot URL).
        setup.requireScenario = &scenario;
        if (!record.empty()) {
            SessionLogContext context;
            context.program = "vrcm run";
            context.version = VRCM_VERSION;
            context.scenario = scenario;
            recorder = SessionRecorder::open(record, context).value();
            setup.observers.push_back(recorder.get());
        }
        run = runStation(*devices, setup, onEvent).value();
        devices->disconnect();
        if (recorder) recorder->commit().orThrow();
    } catch (const std::exception& e) {  // unusable parameters, devices, files or Slicer port
        if (recorder) recorder->abandon();
        std::fprintf(stderr, "vrcm run: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }
    if (!run.result.haveTruth) {
        std::fprintf(
            stderr,
            "vrcm run: these devices offer no ground truth: the figures are as the tracker "
            "measured them through the calibration\n");
    }
    for (const StationRun::Fault& f : run.faults) {
        if (f.begun)
            std::fprintf(
                stderr,
                "vrcm run: injected fault %s began after motion %d; %d motion(s) sent after it\n",
                toString(f.spec.kind), f.spec.atMotion, f.motionsAfterOnset);
        else
            std::fprintf(stderr,
                         "vrcm run: injected fault %s (after motion %d) did not happen: the run "
                         "ended first\n",
                         toString(f.spec.kind), f.spec.atMotion);
    }
    const RunResult& r = run.result;
    const RunReport report = reportRun(r);
    const std::string& status = report.status;
    const std::string& message = report.message;
    if (json) {
        std::printf("%s\n", report.json.c_str());
    } else {
        std::printf("scenario %s, workflow %s, strategy %s, heuristic %s, calibration %s\n",
                    scenario.name.c_str(), toString(r.workflow), toString(r.strategy),
                    toString(r.heuristic), calibration.name().c_str());
        std::printf("status      %s%s%s\n", status.c_str(), message.empty() ? "" : ": ", message.c_str());
        std::printf("converged   %s\n", report.converged ? "yes" : "no");
        std::printf("initial     angle error %.3f deg, target displacement %.3f mm%s\n",
                    r.initialAngleErrorDeg, r.initialTargetDisplacementMm,
                    r.haveTruth ? "" : " (measured)");
        std::printf("steps       rotation %d (coarse %d), translation %d, insertion %d; "
                    "%d readings, %d tracker samples\n",
                    r.steps.rotation, r.steps.coarseRotation, r.steps.translation,
                    r.steps.insertion, r.steps.readings, r.steps.samples);
        std::printf(
            "final       angle error %.3f deg, entry error %.3f mm, target displacement %.3f "
            "mm%s\n",
            r.finalAngleErrorDeg, r.finalEntryErrorMm, r.finalTargetDisplacementMm,
            r.haveTruth ? "" : " (measured)");
        std::printf("time        %.3f s simulated (calibrations %.3f s more), %.3f ms controller compute\n",
                    r.simTimeS, run.calibration.simTimeS, r.computeTimeMs);
    }
    if (!report.ok && !message.empty() && json)
        std::fprintf(stderr, "vrcm run: %s: %s\n", status.c_str(), oneLine(message).c_str());
    return report.ok ? 0 : 1;
}

}  // namespace vrcm::cli
