// `vrcm run`: one needle placement (../shared/contract.md, "The command line").
//   vrcm run --scenario FILE [--workflow W] [--strategy S] [--heuristic H]
//            [--calibration simulate|ideal|FILE] [--seed N] [--param KEY=VALUE ...] [--json]
//            [--tracker URL] [--robot URL] [--slicer-link [HOST:]PORT] [--record FILE]
//            [--plan FILE [--registration ImageToTracker.tfm] [--phantom DIR]]
// The devices come from the device factory (devices/DeviceFactory.h), the run from the
// station builder (devices/session/Station.h), as in the planner. With --json stdout is
// exactly one JSON object with the contract's fields. Exit codes: 0 ok, 1 a run that stopped
// (any other status), 2 bad input (one message on stderr, nothing on stdout). --record FILE writes
// the session log (devices/session/SessionLog.h, docs/session-log.md): FILE.recording while the
// run goes on, renamed to FILE when it is over; nothing when the run never started.
// --plan FILE replaces the scenario's plan: a plan file (tracker frame) or an image plan (Slicer
// markups, image RAS) with --registration ImageToTracker.tfm; then the JSON gains "image": the
// plan and the final tip in image RAS, and, in simulation, against the phantom of the world
// (the scenario's own, or --phantom DIR): the distance to the lesion and the registration's
// error at the target (docs/images.md, "Image plans drive runs").
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "app/Version.h"
#include "app/cli/Options.h"
#include "app/cli/RunReport.h"
#include "control/core/Text.h"
#include "devices/DeviceFactory.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"
#include "devices/files/PlanFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"
#include "devices/session/ImagePlanFigures.h"
#include "devices/session/SessionLog.h"
#include "devices/session/Station.h"
#include "devices/slicer/SlicerLink.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

namespace {

using Json = nlohmann::ordered_json;

// An image plan's run: the plan in image RAS, the registration that maps it, and the world's
// phantom (its true placement and lesion) when there is one.
struct ImageRun {
    ImagePlan plan;
    std::string registrationFile;
    Pose imageToTracker = Pose::Identity();
    std::optional<PhantomDesign> phantom;  // the truth: absent when the world has none
    std::string phantomSource;             // "scenario" or the --phantom DIR
};

// The run's plan from --plan (and --registration): a markups file is an image plan and needs
// the registration; any other file is a plan file in the tracker frame, which must not have one.
Plan planFromArgs(const std::string& planArg, const std::string& registrationArg,
                  std::optional<ImageRun>& image) {
    const std::string text = readTextFile(planArg).value();
    const Json j = Json::parse(text, nullptr, false);
    const bool markups = j.is_object() && (j.contains("markups") || j.contains("@schema"));
    if (!markups) {
        if (!registrationArg.empty())
            badArgs("--registration maps an image plan (Slicer markups, image RAS), but " +
                    planArg +
                    " is a plan file in the tracker frame: leave --registration out, or give the "
                    "plan as markups");
        return parsePlanFile(text, planArg).value();
    }
    if (registrationArg.empty())
        badArgs("--plan " + planArg +
                " is an image plan (Slicer markups, image RAS): give --registration "
                "ImageToTracker.tfm (vrcm register "
                "--out) to map it into the tracker frame");
    const std::vector<Markups> m = parseMarkupsJson(text, planArg).value();
    ImageRun run;
    run.plan = imagePlanFromMarkups(m, planArg).value();
    run.registrationFile = registrationArg;
    run.imageToTracker = readRigidTransformFile(registrationArg).value();
    image = run;
    return trackerPlan(run.plan, run.imageToTracker);
}

Json vec3(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json matrixJson(const Pose& p) {
    Json m = Json::array();
    for (int r = 0; r < 4; ++r) m.push_back(Json::array({p(r, 0), p(r, 1), p(r, 2), p(r, 3)}));
    return m;
}
std::string v3(const Vector3d& v) { return format("(%.2f, %.2f, %.2f)", v.x(), v.y(), v.z()); }

// The "image" member: always the plan, the registration and the station's tip; the truth's
// figures with ground truth and a phantom (docs/images.md).
Json imageJson(const ImageRun& img, const ImagePlanFigures& f) {
    Json j{
        {"plan_ras_mm", {{"entry", vec3(img.plan.entryRas)}, {"target", vec3(img.plan.targetRas)}}},
        {"registration",
         {{"file", img.registrationFile}, {"matrix", matrixJson(img.imageToTracker)}}},
        {"final_tip_ras_mm", f.finalTipRas ? vec3(*f.finalTipRas) : Json(nullptr)}};
    if (f.trueFinalTipRas && f.distanceToLesionMm && f.targetRegistrationErrorMm) {
        const PhantomDesign& d = *img.phantom;
        j["true_final_tip_ras_mm"] = vec3(*f.trueFinalTipRas);
        j["distance_to_lesion_mm"] = *f.distanceToLesionMm;
        j["target_registration_error_mm"] = *f.targetRegistrationErrorMm;
        j["phantom"] = {{"source", img.phantomSource},
                        {"lesion_centre_ras_mm", vec3(d.lesionCentreRas)},
                        {"lesion_radius_mm", d.lesionRadiusMm},
                        {"inside_lesion", f.insideLesion}};
    }
    return j;
}

}  // namespace

int cmdRun(const Args& args) {
    std::string scenarioArg;
    RunParameters params;
    CalibrationMode studyCalibration = CalibrationMode::Simulate;  // replaced below
    CalibrationSource calibration = CalibrationSource::simulate();
    std::optional<unsigned long long> seed;
    bool json = false;
    std::string trackerUrl = "sim", robotUrl = "sim", slicerLink, record;
    std::string planArg, registrationArg, phantomArg;
    Scenario scenario;
    std::optional<Plan> plan;       // --plan: instead of the scenario's
    std::optional<ImageRun> image;  // --plan markups with --registration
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
        o.text("--plan", "FILE",
               "the plan instead of the scenario's: a plan file (entry_mm,\n"
               "target_mm: tracker frame) or Slicer markups (.mrk.json: a Line\n"
               "entry -> target, or points labelled entry and target) in image\n"
               "RAS, which need --registration (docs/images.md)",
               planArg)
            .nonEmpty();
        o.text("--registration", "FILE",
               "ImageToTracker (.tfm, as Slicer and vrcm register --out write it)\n"
               "mapping a markups --plan into the tracker frame",
               registrationArg)
            .nonEmpty();
        o.text("--phantom", "DIR",
               "the phantom in the simulated world, for an image plan's true\n"
               "figures: DIR/phantom.json (vrcm phantom --out DIR); default: the\n"
               "scenario's own phantom",
               phantomArg)
            .nonEmpty();
        o.footer("Exit codes: 0 ok, 1 the run stopped (status says why), 2 bad input.");
        if (!o.parse(args)) return 0;
        if (const Status s = validate(params); !s) badArgs(s.message());
        scenario = loadScenario(scenarioArg);
        if (!planArg.empty()) {
            plan = planFromArgs(planArg, registrationArg, image);
        } else if (!registrationArg.empty()) {
            badArgs("--registration maps an image plan: give the plan with --plan FILE.mrk.json");
        }
        if (!phantomArg.empty() && !image)
            badArgs(
                "--phantom gives an image plan's truth: give the plan with --plan FILE.mrk.json "
                "and --registration");
        if (image && !phantomArg.empty()) {
            image->phantom = readPhantomManifest(phantomArg).value();
            image->phantomSource = phantomArg;
        } else if (image) {
            // The world's phantom is the scenario's (designPhantom is deterministic from its plan);
            // a scenario whose plan makes none has no image truth.
            PhantomOptions po;
            po.seed = scenario.seed;
            Result<PhantomDesign> d = designPhantom(scenario, po);
            if (d) {
                image->phantom = *d;
                image->phantomSource = "scenario";
            } else {
                std::fprintf(
                    stderr,
                    "vrcm run: no phantom in the world of scenario %s (%s): no image truth\n",
                    scenario.name.c_str(), oneLine(d.message()).c_str());
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm run: %s\n", vrcm::oneLine(e.what()).c_str());
        return 2;
    }

    StationRun run;
    std::optional<StepEvent> lastEvent;
    std::optional<Vector3d> trueTipMm;  // the true tip when the run is over (ground truth)
    std::unique_ptr<SessionRecorder> recorder;
    try {
        std::unique_ptr<SlicerLink> link;
        StationSetup setup = StationSetup::forScenario(scenario, params);
        if (plan) setup.plan = *plan;
        // The last step event: the final tip as measured and as true, for the image figures.
        std::function<void(const StepEvent&)> onEvent;
        if (image) onEvent = [&lastEvent](const StepEvent& e) { lastEvent = e; };
        if (!slicerLink.empty()) {
            link = std::make_unique<SlicerLink>(slicerLinkConfig(slicerLink));
            link->start();
            std::fprintf(stderr, "vrcm run: Slicer link on port %d\n", link->port());
            link->publishPlan(setup.plan.entryMm, setup.plan.targetMm);
            onEvent = [&link, &lastEvent](const StepEvent& e) {
                lastEvent = e;
                link->publishStep(e);
            };
        }
        DeviceContext context;
        context.scenario = scenario;
        context.seed = seed;
        std::unique_ptr<DeviceSet> devices = makeDevices(trackerUrl, robotUrl, context).value();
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
        // Also a run refused at calibration (no step event) has its untouched needle's tip.
        if (run.result.haveTruth && devices->truth()) trueTipMm = devices->truth()->tipInTracker();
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
    std::optional<ImagePlanFigures> figures;
    if (image)
        figures = imagePlanFigures(image->plan, image->imageToTracker, lastEvent,
                                   image->phantom ? &*image->phantom : nullptr, trueTipMm);
    if (json) {
        if (image) {
            Json j = Json::parse(report.json);
            j["image"] = imageJson(*image, *figures);
            std::printf("%s\n", j.dump().c_str());
        } else {
            std::printf("%s\n", report.json.c_str());
        }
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
        if (!r.haveVirtualRcm)
            std::printf("safety      bound %.3f mm; no Virtual RCM phase: excursion 0 mm\n",
                        r.excursionBoundMm);
        else if (r.haveTruth)
            std::printf(
                "safety      bound %.3f mm; max excursion %.3f mm true (%s), %.3f mm estimated; "
                "from the point the tip rested on %.3f mm true (%s)\n",
                r.excursionBoundMm, r.maxExcursionMm,
                r.maxExcursionMm <= r.excursionBoundMm ? "within" : "EXCEEDS the bound",
                r.maxEstimatedExcursionMm, r.maxExcursionFromRestMm,
                r.maxExcursionFromRestMm <= r.excursionBoundMm ? "within" : "EXCEEDS the bound");
        else
            std::printf(
                "safety      bound %.3f mm; max excursion %.3f mm estimated (no ground truth)\n",
                r.excursionBoundMm, r.maxEstimatedExcursionMm);
        std::printf("time        %.3f s simulated (calibrations %.3f s more), %.3f ms controller compute\n",
                    r.simTimeS, run.calibration.simTimeS, r.computeTimeMs);
        std::printf("            readings");
        for (int k = 0; k < kReadPurposes; ++k)
            std::printf("%s %s %.3f s (%d, %d samples)", k ? "," : "",
                        toString(static_cast<ReadPurpose>(k)), r.time.readingS[k],
                        r.time.readings[k], r.time.samples[k]);
        std::printf(
            "; motions rotation %.3f s, translation %.3f s, insertion %.3f s; other %.3f s\n",
            r.time.rotationS, r.time.translationS, r.time.insertionS, r.time.otherS);
        if (image) {
            const ImagePlanFigures& f = *figures;
            std::printf("image       plan entry %s, target %s mm RAS through %s\n",
                        v3(image->plan.entryRas).c_str(), v3(image->plan.targetRas).c_str(),
                        image->registrationFile.c_str());
            std::printf("            final tip %s mm RAS as measured (inverse registration)\n",
                        f.finalTipRas ? v3(*f.finalTipRas).c_str() : "unknown");
            if (f.trueFinalTipRas && f.distanceToLesionMm && f.targetRegistrationErrorMm)
                std::printf(
                    "            true tip %s mm RAS, %.3f mm from the lesion centre (radius %.1f "
                    "mm: %s); "
                    "registration error at the target %.3f mm (phantom: %s)\n",
                    v3(*f.trueFinalTipRas).c_str(), *f.distanceToLesionMm,
                    image->phantom->lesionRadiusMm, f.insideLesion ? "inside" : "outside",
                    *f.targetRegistrationErrorMm, image->phantomSource.c_str());
        }
    }
    if (!report.ok && !message.empty() && json)
        std::fprintf(stderr, "vrcm run: %s: %s\n", status.c_str(), oneLine(message).c_str());
    return report.ok ? 0 : 1;
}

}  // namespace vrcm::cli
