// `vrcm scenario show NAME|FILE`, `vrcm scenario export NAME|FILE [--output FILE]`,
// `vrcm scenario list`.
#include <cmath>
#include <cstdio>
#include <string>

#include "app/cli/Options.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm::cli {

namespace {

int bad(const std::string& msg) {
    std::fprintf(stderr, "vrcm scenario: %s\n", oneLine(msg).c_str());
    return 2;
}

std::string v3(const Vector3d& v) {
    char b[128];
    std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g)", v.x(), v.y(), v.z());
    return b;
}

std::string poseText(const Pose& p) {
    const Eigen::AngleAxisd aa(p.linear());
    char b[256];
    if (std::abs(aa.angle()) < 1e-12)
        std::snprintf(b, sizeof b, "translation %s mm, no rotation", v3(p.translation()).c_str());
    else
        std::snprintf(b, sizeof b, "translation %s mm, rotation %.4g deg about %s", v3(p.translation()).c_str(),
                      radToDeg(aa.angle()), v3(aa.axis()).c_str());
    return b;
}

struct Initial {
    double angleDeg, displacementMm, tipToEntryMm, depthMm;
};

Initial initialFigures(const Scenario& s) {
    const JointValues j = simStartJoints(s.robot);
    const Pose rcm = simRcmToTracker(s.robot, j);
    const Vector3d u0 = rcm.linear() * simAxisInRcm(s.robot);
    const Vector3d tip = rcm * simTipInRcm(s.robot, 0.0);
    const Vector3d path = s.plan.targetMm - s.plan.entryMm;
    const double D = path.norm();
    return {angleBetweenDeg(u0, path), (s.plan.entryMm + D * u0 - s.plan.targetMm).norm(),
            (tip - s.plan.entryMm).norm(), D};
}

void show(const Scenario& s, const std::string& source) {
    const RobotSpec& r = s.robot;
    std::printf("Scenario %s (seed %llu), from %s\n\n", s.name.c_str(), s.seed, source.c_str());
    std::printf("Robot (ground truth, hidden from the controller)\n");
    std::printf("  base (in tracker):    %s\n", poseText(r.baseToTracker).c_str());
    std::printf("  Cartesian stage:\n");
    for (std::size_t i = 0; i < 3; ++i)
        std::printf("    axis %zu: direction %s (base frame), scale %.4g mm/mm, limits [%g, %g] mm, start %g mm\n",
                    i + 1, v3(r.stage.axes[i]).c_str(), r.stage.scale[static_cast<int>(i)], r.stage.limitsMm[i].min,
                    r.stage.limitsMm[i].max, r.stage.startMm[static_cast<int>(i)]);
    std::printf("    angles between axes: 1-2 %.3f, 1-3 %.3f, 2-3 %.3f deg; execution error %g (sigma)\n",
                angleBetweenDeg(r.stage.axes[0], r.stage.axes[1]), angleBetweenDeg(r.stage.axes[0], r.stage.axes[2]),
                angleBetweenDeg(r.stage.axes[1], r.stage.axes[2]), r.stage.executionError);
    std::printf("  passive arm (RCM in carriage): %s\n", poseText(r.rcmToCarriage).c_str());
    const RotationStageSpec& rs = r.rotationStage;
    std::printf("  rotation stage: alpha [%g, %g] deg start %g, beta [%g, %g] deg start %g,\n"
                "                  scale (%g, %g) deg/deg, execution error %g\n",
                rs.alphaLimitsDeg.min, rs.alphaLimitsDeg.max, rs.startAlphaDeg, rs.betaLimitsDeg.min,
                rs.betaLimitsDeg.max, rs.startBetaDeg, rs.scale[0], rs.scale[1], rs.executionError);
    std::printf("  needle (RCM frame): tip %s, base %s mm; length %.4g mm, tip %.4g mm from the RCM point\n",
                v3(r.needle.tipMm).c_str(), v3(r.needle.baseMm).c_str(), (r.needle.tipMm - r.needle.baseMm).norm(),
                r.needle.tipMm.norm());
    std::printf("  sensor (in RCM frame): %s\n", poseText(r.sensorToRcm).c_str());
    std::printf("  insertion: limits [%g, %g] mm, scale %g; step time %g s\n", r.insertion.limitsMm.min,
                r.insertion.limitsMm.max, r.insertion.scale, r.stepTimeS);
    const TrackerSpec& t = s.tracker;
    std::printf("\nTracker: preset %s; position RMS %g mm, orientation RMS %g deg, %g Hz, latency %g ms,\n"
                "         dropout probability %g\n",
                t.preset.c_str(), t.positionRmsMm, t.orientationRmsDeg, t.rateHz, t.latencyMs, t.dropoutProbability);
    if (t.jitterCorrelationS > 0)
        std::printf("         jitter AR(1), correlation time %g s (lag-1 correlation %.3g)\n", t.jitterCorrelationS,
                    std::exp(-1.0 / (t.rateHz * t.jitterCorrelationS)));
    if (t.distortion)
        std::printf("         static field: %g mm / %g deg RMS over a %g mm cube at %s mm, correlation length %g mm, "
                    "seed %s\n",
                    t.distortion->positionRmsMm, t.distortion->orientationRmsDeg, t.distortion->volumeSizeMm,
                    v3(t.distortion->volumeCenterMm).c_str(), t.distortion->correlationLengthMm,
                    t.distortion->seed ? std::to_string(*t.distortion->seed).c_str() : "the run's");
    if (t.metal)
        std::printf("         metal at %s mm: %g mm / %g deg at %g mm, growing as 1/r^3 (core %g mm)\n",
                    v3(t.metal->positionMm).c_str(), t.metal->positionErrorMm, t.metal->orientationErrorDeg,
                    t.metal->referenceDistanceMm, t.metal->coreRadiusMm);
    const Initial in = initialFigures(s);
    std::printf("\nPlan (tracker frame%s): entry %s mm, target %s mm, depth %.4g mm\n",
                s.plan.frame == PlanFrame::Tracker ? ", as the distorted tracker reads it" : "",
                v3(s.plan.entryMm).c_str(), v3(s.plan.targetMm).c_str(), in.depthMm);
    std::printf("Initial (ground truth): angle deviation %.2f deg, target displacement %.2f mm,\n"
                "                        tip to entry %.2f mm\n",
                in.angleDeg, in.displacementMm, in.tipToEntryMm);
    for (const FaultSpec& f : s.faults) {
        std::printf("Injected fault: %s after motion %d (count %d, %g mm, %g s, fraction %g)\n",
                    toString(f.kind), f.atMotion, f.count, f.sizeMm, f.sizeS, f.fraction);
    }
}

}  // namespace

int cmdScenario(const Args& args) {
    std::string sub, which, output;
    try {
        Options o("scenario",
                  "Usage: vrcm scenario show NAME|FILE\n"
                  "       vrcm scenario export NAME|FILE [--output FILE]\n"
                  "       vrcm scenario list",
                  "NAME is a built-in scenario (see 'list'); FILE a scenario JSON file\n"
                  "(format: docs/scenario-format.md). 'export' writes every field, defaults\n"
                  "included, to stdout or FILE, ready for editing.");
        o.positional("subcommand", "", sub, {"show", "export", "list"}).required();
        o.positional("scenario", "", which);
        o.text("--output", "FILE", "export: write to FILE instead of stdout", output).nonEmpty().alias("-o");
        if (!o.parse(args)) return 0;
        if (sub == "list" && !which.empty()) badArgs("list takes no arguments (got '" + which + "')");
        if (sub != "export" && o.given("--output")) badArgs("--output applies to export only");
        if (sub != "list" && which.empty()) badArgs(sub + " needs a scenario NAME or FILE");
    } catch (const std::exception& e) {
        return bad(e.what());
    }
    if (sub == "list") {
        for (const std::string& n : builtinScenarioNames()) {
            try {
                const Scenario s = loadScenario(n);
                const Initial in = initialFigures(s);
                std::printf("%-14s tracker %-12s initial angle %5.1f deg, target displacement %6.1f mm\n",
                            n.c_str(), s.tracker.preset.c_str(), in.angleDeg, in.displacementMm);
            } catch (const Failure& e) {
                std::printf("%-14s (invalid: %s)\n", n.c_str(), oneLine(e.what()).c_str());
            }
        }
        return 0;
    }
    Scenario s;
    try {
        s = loadScenario(which);
    } catch (const Failure& e) {
        return bad(e.what());
    }
    if (sub == "show") {
        show(s, which);
        return 0;
    }
    const std::string text = scenarioToJson(s);
    if (output.empty()) {
        std::fputs(text.c_str(), stdout);
        return 0;
    }
    if (const Status w = writeFileAtomically(output, text); !w) return bad("--output: " + w.message());
    return 0;
}

}  // namespace vrcm::cli
