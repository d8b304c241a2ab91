// `vrcm register --image-fiducials F.mrk.json --tracker-fiducials G.mrk.json [--out T.tfm]
//                [--target X,Y,Z] [--fle MM] [--max-fre MM] [--json]`:
// paired-point rigid registration of image fiducials (image RAS) to the same fiducials
// digitised in the tracker frame (control/registration/PointRegistration.h): the ImageToTracker
// transform, FRE, each fiducial's residual, the expected TRE at a target and the warnings.
// --out writes ImageToTracker as Slicer writes a linear transform (devices/files/
// ItkTransformFile.h), atomically. Exit 0 registered, 1 FRE above --max-fre (reported, nothing
// written) or a touch the simulated tracker refused three times, 2 bad input (one message on
// stderr, nothing on stdout, no file).
// --digitise [--scenario S] [--phantom DIR] [--seed N] [--touch-error MM] [--calibration C]
// [--tracker-fiducials-out G.mrk.json] instead of --tracker-fiducials: a simulated person touches
// each image fiducial's bead of the world's phantom with the tracked tool, seen through the
// scenario's simulated tracker (devices/session/PointDigitising.h), and those points are the
// tracker list (written to G when asked).
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "control/registration/PointRegistration.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"
#include "devices/session/PointDigitising.h"
#include "devices/sim/CalibrationSimulated.h"

namespace vrcm::cli {

namespace {

using Json = nlohmann::ordered_json;

int bad(const std::string& msg) {
    std::fprintf(stderr, "vrcm register: %s\n", msg.c_str());
    return 2;
}

Json vec(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json poseJson(const Pose& p) {
    const Eigen::AngleAxisd aa(p.linear());
    const bool none = std::abs(aa.angle()) < 1e-15;
    Json m = Json::array();
    for (int r = 0; r < 4; ++r) m.push_back(Json::array({p(r, 0), p(r, 1), p(r, 2), p(r, 3)}));
    return Json{{"translation_mm", vec(p.translation())},
                {"rotation", {{"axis", none ? vec(Vector3d::UnitX()) : vec(aa.axis())},
                              {"angle_deg", none ? 0.0 : radToDeg(aa.angle())}}},
                {"matrix", m}};
}

// --digitise: the simulated world, its phantom and how its fiducials were touched.
struct Digitising {
    std::string scenarioArg = "default", phantomArg, calibration = "simulate", out;
    std::optional<unsigned long long> seed;
    double touchErrorMm = 0.5;
    struct Point {
        std::string label;
        Vector3d tracker = Vector3d::Zero(), truth = Vector3d::Zero();
        int attempts = 0, samplesUsed = 0;
        double spreadMm = 0.0;
    };
    std::vector<Point> points;
    std::string scenarioName, phantomSource;
    unsigned long long seedUsed = 0;
};

// Touches every image fiducial's bead (the phantom's fiducial nearest it in image RAS) with the
// simulated tool, through the scenario's tracker: the tracker list. A point that is no bead is
// bad input; a touch refused three times (the person tries again) is a failure (exit 1).
Result<Markups> digitiseFiducials(const Markups& image, Digitising& dg) {
    const Scenario scenario = loadScenario(dg.scenarioArg);
    dg.scenarioName = scenario.name;
    dg.seedUsed = dg.seed ? *dg.seed : scenario.seed;
    PhantomDesign design;
    if (!dg.phantomArg.empty()) {
        Result<PhantomDesign> d = readPhantomManifest(dg.phantomArg);
        if (!d) return d.error();
        design = *d;
        dg.phantomSource = dg.phantomArg;
    } else {
        PhantomOptions po;
        po.seed = scenario.seed;
        Result<PhantomDesign> d = designPhantom(scenario, po);
        if (!d)
            return Error{ErrorKind::BadInput, "--digitise: the world of scenario " + scenario.name +
                                                  " holds no phantom (" + d.message() + ")"};
        design = *d;
        dg.phantomSource = "scenario";
    }
    const std::vector<Vector3d> beads = fiducialsInTracker(design);
    SimulatedWorld world(scenario, dg.seedUsed);
    world.connectAndEnable();
    Vector3d tip = world.trueTool().tipInSensorMm;
    if (dg.calibration == "simulate") {
        const PivotProcedureResult pivot = simulatePivotCalibration(world);
        if (!pivot.fit.ok())
            return Error{ErrorKind::Refused, "--digitise: the pivot calibration refused: " +
                                                 pivot.fit.status.message()};
        tip = pivot.fit.tipInSensorMm;
    }
    Markups out;
    out.name = "TrackerFiducials";
    out.coordinates = MarkupsCoordinates::RAS;
    const std::vector<MarkupsPoint> points = image.definedPoints();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const MarkupsPoint& p = points[i];
        std::size_t nearest = 0;
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < design.fiducials.size(); ++k) {
            const double d = (design.fiducials[k].ras - p.ras).norm();
            if (d < best) {
                best = d;
                nearest = k;
            }
        }
        const std::string label = p.label.empty() ? "#" + std::to_string(i + 1) : p.label;
        if (!(best <= std::max(5.0, 2.0 * design.fiducialRadiusMm)))
            return Error{ErrorKind::BadInput,
                         format("--digitise: image fiducial %s at (%.1f, %.1f, %.1f) RAS is on no "
                                "bead of the phantom "
                                "(the nearest is %.1f mm away)",
                                label.c_str(), p.ras.x(), p.ras.y(), p.ras.z(), best)};
        DigitiseOptions o;
        o.touch.pointMm = beads[nearest];
        o.touch.touchErrorRmsMm = dg.touchErrorMm;
        Digitising::Point dp;
        dp.label = label;
        dp.truth = beads[nearest];
        DigitiseResult r;
        for (dp.attempts = 1; dp.attempts <= 3; ++dp.attempts) {
            r = digitisePoint(world.tracker(), &world, tip, o, &scenario.tracker, &world.clock());
            if (r.ok()) break;
        }
        if (!r.ok())
            return Error{ErrorKind::Refused,
                         "--digitise: " + label + " refused three times: " + r.status.message()};
        dp.tracker = r.point.pointMm;
        dp.samplesUsed = r.point.samplesUsed;
        dp.spreadMm = r.point.rmsSpreadMm;
        dg.points.push_back(dp);
        MarkupsPoint mp;
        mp.id = std::to_string(i + 1);
        mp.label = p.label;
        mp.ras = r.point.pointMm;
        out.points.push_back(mp);
    }
    return out;
}

}  // namespace

int cmdRegister(const Args& args) {
    std::string imagePath, trackerPath, out;
    std::optional<Vector3d> target;
    std::optional<double> fle, maxFre;
    bool json = false, digitise = false;
    Digitising dg;
    try {
        Options o(
            "register",
            "Usage: vrcm register --image-fiducials F.mrk.json (--tracker-fiducials G.mrk.json | "
            "--digitise)\n"
            "                     [options]",
            "Rigid registration of fiducials in the image (Slicer markups, image RAS) to the same\n"
            "fiducials touched in the tracker frame: ImageToTracker, FRE, residuals, expected "
            "TRE.\n"
            "Fiducials pair by label (else by order).");
        o.text("--image-fiducials", "FILE", "fiducial list in the image (.mrk.json)", imagePath).required().nonEmpty();
        o.text("--tracker-fiducials", "FILE",
               "the same fiducials in the tracker frame (.mrk.json; or --digitise)", trackerPath)
            .nonEmpty();
        o.flag("--digitise",
               "instead of --tracker-fiducials: touch each image fiducial's bead of\n"
               "the simulated world's phantom with the tracked tool, through the\n"
               "scenario's simulated tracker",
               digitise);
        o.text("--scenario", "S", "--digitise: the world (default: default)", dg.scenarioArg)
            .nonEmpty();
        o.text("--phantom", "DIR",
               "--digitise: the phantom there (DIR/phantom.json; default: the scenario's)",
               dg.phantomArg)
            .nonEmpty();
        o.seed("--seed", "N", "--digitise: seed of the world (default: the scenario's)", dg.seed);
        o.number("--touch-error", "MM",
                 "--digitise: RMS error of the person's touches (default 0.5)", dg.touchErrorMm,
                 0.0, 20.0, "mm");
        o.custom("--calibration", "C",
                 "--digitise: the tool tip from a simulated pivot calibration\n"
                 "(simulate, default) or the true tip (ideal)",
                 [&dg](const std::string& v) {
                     if (v != "simulate" && v != "ideal")
                         badArgs("--calibration: '" + v + "' is not simulate or ideal");
                     dg.calibration = v;
                 });
        o.text("--tracker-fiducials-out", "FILE",
               "--digitise: write the touched fiducials there (.mrk.json)", dg.out)
            .nonEmpty();
        o.text("--out", "FILE", "write ImageToTracker there (.tfm, Slicer's form)", out).nonEmpty();
        o.triple("--target", "X,Y,Z", "target in image RAS mm: report the expected TRE there", target);
        o.number("--fle", "MM", "fiducial localisation error (RMS) for the TRE (default: estimated from FRE)", fle);
        o.number("--max-fre", "MM", "refuse to write above this FRE (exit 1)", maxFre);
        o.flag("--json", "print one JSON object on stdout", json);
        o.footer(
            "Exit codes: 0 registered, 1 FRE above --max-fre (nothing written) or a touch refused "
            "three\n"
            "times, 2 bad input.");
        if (!o.parse(args)) return 0;
        if (fle && !(*fle >= 0.0)) badArgs("--fle must not be negative");
        if (maxFre && !(*maxFre > 0.0)) badArgs("--max-fre must be positive");
        if (digitise && !trackerPath.empty())
            badArgs("--digitise touches the fiducials itself: leave --tracker-fiducials out");
        if (!digitise && trackerPath.empty())
            badArgs("--tracker-fiducials is required (or --digitise)");
        if (!digitise)
            for (const char* only : {"--scenario", "--phantom", "--seed", "--touch-error",
                                     "--calibration", "--tracker-fiducials-out"})
                if (o.given(only)) badArgs(std::string(only) + " goes with --digitise");
    } catch (const std::exception& e) {
        return bad(e.what());
    }
    const Result<Markups> image = readFiducialList(imagePath);
    if (!image) return bad(image.message());
    Result<Markups> tracker = Error{ErrorKind::BadInput, "no tracker fiducials"};
    if (digitise) {
        try {
            tracker = digitiseFiducials(*image, dg);
        } catch (const std::exception& e) {  // the scenario
            return bad(e.what());
        }
        if (!tracker && tracker.error().kind == ErrorKind::Refused) {
            std::fprintf(stderr, "vrcm register: %s\n", oneLine(tracker.message()).c_str());
            return 1;
        }
        trackerPath = dg.out.empty() ? "(digitised)" : dg.out;
    } else {
        tracker = readFiducialList(trackerPath);
    }
    if (!tracker) return bad(tracker.message());
    const Result<FiducialPairs> pairs = pairFiducialLists(*image, *tracker);
    if (!pairs) return bad(pairs.message());
    const Result<RigidRegistration> reg = registerPointsRigid(pairs->imageRas, pairs->tracker, {}, pairs->labels);
    if (!reg) return bad(reg.message());
    const RigidRegistration& r = *reg;
    const std::size_t n = pairs->labels.size();

    double treMm = 0.0, treFle = 0.0;
    if (target) {
        treFle = fle ? *fle : r.fleEstimateMm;
        treMm = expectedTreMm(r.configuration, static_cast<int>(n), *target, treFle);
    }
    const bool tooHigh = maxFre && r.freMm > *maxFre;
    if (!tooHigh && !dg.out.empty()) {
        if (const Status s = writeMarkupsFile(dg.out, *tracker); !s) return bad(s.message());
    }
    if (!tooHigh && !out.empty()) {
        const std::vector<std::string> provenance = {
            format("vrcm register: ImageToTracker (image RAS to tracker) from %zu fiducials paired by %s", n,
                   pairs->method.c_str()),
            format("FRE %.3f mm RMS; image fiducials %s; tracker fiducials %s", r.freMm, imagePath.c_str(),
                   trackerPath.c_str())};
        if (const Status s = writeRigidTransformFile(out, r.movingToFixed, provenance); !s) return bad(s.message());
    }
    const char* status = tooHigh ? "fre-too-high" : "ok";

    if (json) {
        Json fid = Json::array();
        for (std::size_t i = 0; i < n; ++i)
            fid.push_back(Json{{"label", pairs->labels[i]},
                               {"image_ras_mm", vec(pairs->imageRas[i])},
                               {"tracker_mm", vec(pairs->tracker[i])},
                               {"residual_mm", r.residualsMm[i]}});
        Json warnings = Json::array();
        for (const RegistrationWarning& w : r.warnings) warnings.push_back(Json{{"code", w.code}, {"message", w.message}});
        Json j{{"status", status},
               {"pairing", pairs->method},
               {"points", n},
               {"fre_mm", r.freMm},
               {"fle_estimate_mm", r.fleEstimateMm},
               {"fiducials", fid},
               {"image_to_tracker", poseJson(r.movingToFixed)}};
        if (target)
            j["tre"] = Json{{"target_ras_mm", vec(*target)},
                            {"target_tracker_mm", vec(r.movingToFixed * *target)},
                            {"expected_mm", treMm},
                            {"fle_mm", treFle},
                            {"fle_source", fle ? "given" : "fre"}};
        j["warnings"] = warnings;
        j["notes"] = pairs->notes;
        j["output"] = (!tooHigh && !out.empty()) ? Json(out) : Json(nullptr);
        if (digitise) {
            Json pts = Json::array();
            for (const Digitising::Point& p : dg.points)
                pts.push_back(Json{{"label", p.label},
                                   {"tracker_mm", vec(p.tracker)},
                                   {"true_mm", vec(p.truth)},
                                   {"error_mm", (p.tracker - p.truth).norm()},
                                   {"samples_used", p.samplesUsed},
                                   {"spread_mm", p.spreadMm},
                                   {"attempts", p.attempts}});
            j["digitised"] =
                Json{{"scenario", dg.scenarioName},
                     {"seed", dg.seedUsed},
                     {"phantom", dg.phantomSource},
                     {"calibration", dg.calibration},
                     {"touch_error_rms_mm", dg.touchErrorMm},
                     {"points", pts},
                     {"output", (!tooHigh && !dg.out.empty()) ? Json(dg.out) : Json(nullptr)}};
        }
        std::printf("%s\n", j.dump(2).c_str());
        return tooHigh ? 1 : 0;
    }
    if (digitise) {
        std::printf(
            "Digitised %zu fiducials in the world of scenario %s (seed %llu, phantom: %s, tip: "
            "%s)\n",
            dg.points.size(), dg.scenarioName.c_str(), dg.seedUsed, dg.phantomSource.c_str(),
            dg.calibration.c_str());
        for (const Digitising::Point& p : dg.points)
            std::printf(
                "  %-12s %.3f mm from the bead (%d samples, spread %.2f mm, %d attempt%s)\n",
                p.label.c_str(), (p.tracker - p.truth).norm(), p.samplesUsed, p.spreadMm,
                p.attempts, p.attempts == 1 ? "" : "s");
    }
    std::printf("ImageToTracker from %zu fiducials (paired by %s)\n", n, pairs->method.c_str());
    std::printf("  FRE %.3f mm RMS; FLE estimate %.3f mm\n", r.freMm, r.fleEstimateMm);
    for (std::size_t i = 0; i < n; ++i)
        std::printf("  %-12s residual %.3f mm\n", pairs->labels[i].c_str(), r.residualsMm[i]);
    const Eigen::AngleAxisd aa(r.movingToFixed.linear());
    const Vector3d t = r.movingToFixed.translation();
    std::printf("  translation (%.3f, %.3f, %.3f) mm, rotation %.3f deg\n", t.x(), t.y(), t.z(), radToDeg(aa.angle()));
    if (target)
        std::printf("  expected TRE at (%.2f, %.2f, %.2f) RAS: %.3f mm (FLE %.3f mm, %s)\n", target->x(), target->y(),
                    target->z(), treMm, treFle, fle ? "given" : "estimated from FRE");
    for (const std::string& note : pairs->notes) std::printf("note: %s\n", note.c_str());
    for (const RegistrationWarning& w : r.warnings) std::printf("warning: %s\n", w.message.c_str());
    if (tooHigh)
        std::printf("FRE %.3f mm is above --max-fre %.3f mm: nothing written\n", r.freMm, *maxFre);
    else if (!out.empty())
        std::printf("written: %s\n", out.c_str());
    if (!tooHigh && !dg.out.empty()) std::printf("written: %s\n", dg.out.c_str());
    return tooHigh ? 1 : 0;
}

}  // namespace vrcm::cli
