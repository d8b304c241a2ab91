// `vrcm phantom [--scenario S] --out DIR [--seed N] [--oblique DEG] [--spacing SX,SY,SZ]
//               [--noise HU] [--touch-error MM] [--json]`:
// the CT phantom placed in a scenario's world (devices/phantom/Phantom.h) written as NRRD,
// NIfTI and a DICOM series with its fiducials, suggested plan and true ImageToTracker
// (devices/images/PhantomFiles.h). Deterministic for a seed. Exit 0 ok, 2 bad input or a
// folder that cannot be written (one message on stderr, nothing on stdout, no folder left).
#include <cstdio>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "control/core/Text.h"
#include "devices/files/ScenarioFile.h"
#include "devices/images/PhantomFiles.h"
#include "devices/phantom/Phantom.h"

namespace vrcm::cli {

namespace {

int bad(const std::string& msg) {
    std::fprintf(stderr, "vrcm phantom: %s\n", msg.c_str());
    return 2;
}

std::string v3(const Vector3d& v) { return format("(%.2f, %.2f, %.2f)", v.x(), v.y(), v.z()); }

}  // namespace

int cmdPhantom(const Args& args) {
    std::string scenarioArg = "default", out;
    std::optional<unsigned long long> seed;
    std::optional<Vector3d> spacing;
    PhantomOptions options;
    double touchErrorMm = 0.5;
    bool json = false;
    Scenario scenario;
    try {
        Options o("phantom", "Usage: vrcm phantom --out DIR [--scenario NAME|FILE] [options]",
                  "Writes a CT-like box phantom (skin, soft tissue, a spherical lesion as the target, 7\n"
                  "spherical fiducials) placed so that its suggested plan maps onto the scenario's entry\n"
                  "and target: NRRD, NIfTI and a DICOM series, Slicer markups (fiducials, plan, the\n"
                  "fiducials as touched in the tracker frame), the true ImageToTracker (.tfm) and\n"
                  "phantom.json. The same inputs give the same files.");
        o.text("--out", "DIR", "folder to write (created; a previous phantom there is replaced)", out)
            .required()
            .nonEmpty();
        o.text("--scenario", "S", "built-in scenario name or scenario file (default: default)", scenarioArg);
        o.seed("--seed", "N", "seed of the image noise and the touch error (default: the scenario's)", seed);
        o.number("--oblique", "DEG", "turn the acquisition grid by DEG against the patient axes (default 0)",
                 options.obliqueDeg, 0.0, 60.0, "degrees");
        o.triple("--spacing", "SX,SY,SZ", "voxel spacing in mm (default 1,1,1.5)", spacing);
        o.number("--noise", "HU", "SD of the image noise in HU (default 12)", options.noiseHu, 0.0, 200.0, "HU");
        o.number("--touch-error", "MM", "RMS error of the simulated fiducial touches (default 0.5)", touchErrorMm,
                 0.0, 20.0, "mm");
        o.flag("--json", "print one JSON object (the design and the files) on stdout", json);
        o.footer("Exit codes: 0 written, 2 bad input or the folder could not be written.");
        if (!o.parse(args)) return 0;
        scenario = loadScenario(scenarioArg);
    } catch (const std::exception& e) {
        return bad(e.what());
    }
    options.seed = seed ? *seed : scenario.seed;
    if (spacing) options.spacingMm = *spacing;
    const Result<PhantomDesign> design = designPhantom(scenario, options);
    if (!design) return bad(design.message());
    const Volume volume = renderPhantom(*design);
    if (const Status s = writePhantomFiles(*design, volume, out, touchErrorMm); !s) return bad(s.message());

    const PhantomDesign& d = *design;
    if (json) {
        nlohmann::ordered_json j = nlohmann::ordered_json::parse(phantomManifestJson(d, touchErrorMm));
        j["out"] = out;
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("Phantom of scenario %s (seed %llu) written to %s\n", d.scenario.c_str(), d.options.seed, out.c_str());
    std::printf("  volume: %dx%dx%d voxels of %.2fx%.2fx%.2f mm, %s (obliquity %.1f deg)\n", d.grid.size[0],
                d.grid.size[1], d.grid.size[2], d.grid.spacingMm.x(), d.grid.spacingMm.y(), d.grid.spacingMm.z(),
                d.options.obliqueDeg > 0 ? "oblique" : "axial", d.grid.obliquityDeg());
    std::printf("  files: phantom.nrrd, phantom.nii.gz, dicom/ (%d slices), fiducials.mrk.json, plan.mrk.json,\n"
                "         tracker-fiducials.mrk.json, ImageToTracker.tfm, phantom.json\n",
                d.grid.size[2]);
    std::printf("  plan (image RAS): entry %s, target %s mm (lesion radius %.1f mm)\n", v3(d.entryRas).c_str(),
                v3(d.targetRas).c_str(), d.lesionRadiusMm);
    std::printf("  plan (tracker):   entry %s, target %s mm\n", v3(d.imageToTracker * d.entryRas).c_str(),
                v3(d.imageToTracker * d.targetRas).c_str());
    std::printf("  %zu fiducials (radius %.1f mm):", d.fiducials.size(), d.fiducialRadiusMm);
    for (const PhantomFiducial& f : d.fiducials) std::printf(" %s", f.label.c_str());
    std::printf("\n  try: vrcm register --image-fiducials %s/fiducials.mrk.json --tracker-fiducials "
                "%s/tracker-fiducials.mrk.json --target %.2f,%.2f,%.2f\n",
                out.c_str(), out.c_str(), d.targetRas.x(), d.targetRas.y(), d.targetRas.z());
    return 0;
}

}  // namespace vrcm::cli
