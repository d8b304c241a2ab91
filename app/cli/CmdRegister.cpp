// `vrcm register --image-fiducials F.mrk.json --tracker-fiducials G.mrk.json [--out T.tfm]
//                [--target X,Y,Z] [--fle MM] [--max-fre MM] [--json]`:
// paired-point rigid registration of image fiducials (image RAS) to the same fiducials
// digitised in the tracker frame (control/registration/PointRegistration.h): the ImageToTracker
// transform, FRE, each fiducial's residual, the expected TRE at a target and the warnings.
// --out writes ImageToTracker as Slicer writes a linear transform (devices/files/
// ItkTransformFile.h), atomically. Exit 0 registered, 1 FRE above --max-fre (reported, nothing
// written), 2 bad input (one message on stderr, nothing on stdout, no file).
#include <cstdio>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "control/registration/PointRegistration.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"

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

}  // namespace

int cmdRegister(const Args& args) {
    std::string imagePath, trackerPath, out;
    std::optional<Vector3d> target;
    std::optional<double> fle, maxFre;
    bool json = false;
    try {
        Options o("register",
                  "Usage: vrcm register --image-fiducials F.mrk.json --tracker-fiducials G.mrk.json [options]",
                  "Rigid registration of fiducials in the image (Slicer markups, image RAS) to the same\n"
                  "fiducials touched in the tracker frame: ImageToTracker, FRE, residuals, expected TRE.\n"
                  "Fiducials pair by label (else by order).");
        o.text("--image-fiducials", "FILE", "fiducial list in the image (.mrk.json)", imagePath).required().nonEmpty();
        o.text("--tracker-fiducials", "FILE", "the same fiducials in the tracker frame (.mrk.json)", trackerPath)
            .required()
            .nonEmpty();
        o.text("--out", "FILE", "write ImageToTracker there (.tfm, Slicer's form)", out).nonEmpty();
        o.triple("--target", "X,Y,Z", "target in image RAS mm: report the expected TRE there", target);
        o.number("--fle", "MM", "fiducial localisation error (RMS) for the TRE (default: estimated from FRE)", fle);
        o.number("--max-fre", "MM", "refuse to write above this FRE (exit 1)", maxFre);
        o.flag("--json", "print one JSON object on stdout", json);
        o.footer("Exit codes: 0 registered, 1 FRE above --max-fre (nothing written), 2 bad input.");
        if (!o.parse(args)) return 0;
        if (fle && !(*fle >= 0.0)) badArgs("--fle must not be negative");
        if (maxFre && !(*maxFre > 0.0)) badArgs("--max-fre must be positive");
    } catch (const std::exception& e) {
        return bad(e.what());
    }
    const Result<Markups> image = readFiducialList(imagePath);
    if (!image) return bad(image.message());
    const Result<Markups> tracker = readFiducialList(trackerPath);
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
        std::printf("%s\n", j.dump(2).c_str());
        return tooHigh ? 1 : 0;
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
    return tooHigh ? 1 : 0;
}

}  // namespace vrcm::cli
