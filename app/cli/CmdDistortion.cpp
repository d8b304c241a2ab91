// `vrcm distortion`: accuracy against the tracker's static distortion (devices/studies/
// DistortionStudy.h): Table I's sets and workflows with the preset's field RMS scaled by each
// factor, a CSV row per factor and workflow, two line plots (angle error and target
// displacement against the field's position RMS), and a table of which workflow degrades
// least and how well relative tip displacements survive the field.
//   vrcm distortion [--tracker-preset NAME] [--scales A,B,...] [--trials N] [--seed N]
//                   [--threads N] [--plan-frame tracker|world] [--strategy S] [--calibration C]
//                   [--param KEY=VALUE] [--csv FILE] [--png FILE] [--displacement-png FILE]
//                   [--json]
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/Options.h"
#include "app/cli/Plot.h"
#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/studies/DistortionStudy.h"

namespace vrcm::cli {

namespace {

const char* title(WorkflowKind w) {
    switch (w) {
        case WorkflowKind::AlignMove: return "Align/Move";
        case WorkflowKind::VirtualRcm: return "Virtual RCM";
        case WorkflowKind::Hybrid: return "Hybrid";
    }
    return "?";
}

std::vector<double> parseScales(const std::string& text) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const double x = parseNumber("--scales", item);
        if (!(x >= 0.0)) badArgs("--scales: each factor must be >= 0, got " + item);
        v.push_back(x);
    }
    if (v.empty()) badArgs("--scales: give at least one factor");
    return v;
}

}  // namespace

int cmdDistortion(const Args& args) {
    DistortionStudyOptions opt;
    opt.params.strategy = StrategyName("fixed");  // the article's search
    std::string presetName = "fob-2004-field", csv = "distortion.csv", png = "distortion-angle.png",
                dispPng = "distortion-displacement.png";
    long trials = opt.trials, threads = 0, pairs = opt.relativePairs;
    bool json = false;
    try {
        std::optional<unsigned long long> seed;
        Options o("distortion", "Usage: vrcm distortion [options]",
                  "Accuracy against the tracker's static distortion: Table I's three sets and three\n"
                  "workflows with the preset's field RMS (position and orientation) scaled by each\n"
                  "factor, the jitter unchanged; N seeded trials per set and workflow (a new field per\n"
                  "seed). Also measures how well the tip displacement between nearby poses (a 1 deg\n"
                  "rotation increment, as the Virtual RCM makes) survives the field.");
        o.controller(opt.params, opt.calibration);
        o.custom("--strategy", "S", strategyHelp(opt.params.strategy.str() + ", the article's search").c_str(),
                 [&opt](const std::string& v) { opt.params.strategy = parseStrategy(v); });
        o.custom("--workflow", "", "", [](const std::string&) {
            badArgs("--workflow: the study always runs all three workflows");
        });
        o.text("--tracker-preset", "NAME", "a preset with a field (default fob-2004-field)", presetName).nonEmpty();
        o.custom("--scales", "A,B,...", "factors on the preset's field RMS (default 0,0.25,0.5,1,1.5,2)",
                 [&opt](const std::string& v) { opt.scales = parseScales(v); });
        o.custom("--plan-frame", "F", "tracker (default: the plan digitised through the tracker) | world",
                 [&opt](const std::string& v) {
                     if (v != "tracker" && v != "world") badArgs("--plan-frame: '" + v + "' is not tracker or world");
                     opt.planFrame = v == "tracker" ? PlanFrame::Tracker : PlanFrame::World;
                 });
        o.integer("--trials", "N", "trials per set and workflow at each factor (default 10)", trials, 1, 100000);
        o.integer("--pairs", "N", "pose pairs per set for the relative measurement (default 300)", pairs, 1,
                  1000000);
        o.seed("--seed", "N", "first seed (default 1)", seed);
        o.integer("--threads", "N", "worker threads (default: all cores)", threads, 1, 1024);
        o.text("--csv", "FILE", "one row per factor and workflow (default distortion.csv)", csv).nonEmpty();
        o.text("--png", "FILE", "angle error against the field RMS (default distortion-angle.png)", png).nonEmpty();
        o.text("--displacement-png", "FILE",
               "target displacement against the field RMS (default distortion-displacement.png)", dispPng)
            .nonEmpty();
        o.flag("--json", "print the summary as one JSON object instead of the table", json);
        o.footer("Exit codes: 0 ok, 2 bad input.");
        if (!o.parse(args)) return 0;
        if (seed) opt.baseSeed = *seed;
        opt.tracker = trackerPreset(presetName);
        opt.trials = static_cast<int>(trials);
        opt.threads = static_cast<int>(threads);
        opt.relativePairs = static_cast<int>(pairs);
        RunParameters check = opt.params;
        check.workflow = WorkflowKind::Hybrid;
        if (const Status s = validate(check); !s) badArgs(s.message());
        if (!opt.tracker.distortion) badArgs("--tracker-preset: '" + presetName + "' has no field (use a -field preset)");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm distortion: %s\n", e.what());
        return 2;
    }

    std::vector<DistortionStudyPoint> points;
    try {
        points = runDistortionStudy(opt, [](int d, int t) { printProgress("distortion", d, t); });
    } catch (const std::exception& e) {
        std::fprintf(stderr, "\nvrcm distortion: %s\n", e.what());
        return 2;
    }
    std::fprintf(stderr, "\n");

    const std::vector<WorkflowKind>& wf = allWorkflows();
    std::vector<double> slopesAngle(wf.size()), slopesDisp(wf.size());
    try {
        std::ostringstream os;
        os.precision(12);
        os << "scale,field_position_rms_mm,field_orientation_rms_deg,workflow,strategy,plan_frame,runs,ok,"
              "angle_error_deg_mean,angle_error_deg_sd,angle_error_deg_median,entry_error_mm_mean,"
              "target_displacement_mm_mean,target_displacement_mm_sd,target_displacement_mm_median,"
              "rotation_mean,tip_error_rms_mm,displacement_error_rms_mm,displacement_mean_mm\n";
        std::vector<LineSeries> angle, disp;
        for (std::size_t w = 0; w < wf.size(); ++w) {
            LineSeries a{title(wf[w]), {}, {}}, d{title(wf[w]), {}, {}};
            for (const DistortionStudyPoint& p : points) {
                const MonteCarloResult& m = p.workflows[w];
                os << p.scale << ',' << p.positionRmsMm << ',' << p.orientationRmsDeg << ',' << toString(wf[w])
                   << ',' << toString(opt.params.strategy) << ',' << toString(opt.planFrame) << ','
                   << m.runs.size() << ',' << m.ok << ',' << m.angleErrorDeg.mean << ',' << m.angleErrorDeg.sd
                   << ',' << m.angleErrorDeg.median << ',' << m.entryErrorMm.mean << ','
                   << m.targetDisplacementMm.mean << ',' << m.targetDisplacementMm.sd << ','
                   << m.targetDisplacementMm.median << ',' << m.rotationSteps.mean << ',' << p.tipErrorRmsMm << ','
                   << p.displacementErrorRmsMm << ',' << p.displacementMeanMm << '\n';
                if (m.ok > 0) {
                    a.x.push_back(p.positionRmsMm);
                    a.y.push_back(m.angleErrorDeg.mean);
                    d.x.push_back(p.positionRmsMm);
                    d.y.push_back(m.targetDisplacementMm.mean);
                }
            }
            slopesAngle[w] = slopeOf(a.x, a.y);
            slopesDisp[w] = slopeOf(d.x, d.y);
            angle.push_back(a);
            disp.push_back(d);
        }
        writeFileAtomically(csv, os.str()).orThrow();
        const std::string what = presetName + ", " + toString(opt.params.strategy) + " search, plan frame " +
                                 toString(opt.planFrame) + ", " + std::to_string(opt.trials) + " trials per cell";
        writeLinePlotPng(png, angle, "Angle error against field distortion (" + what + ")",
                         "field position RMS (mm; orientation RMS in proportion)", "mean angle error (deg)");
        writeLinePlotPng(dispPng, disp, "Target displacement against field distortion (" + what + ")",
                         "field position RMS (mm; orientation RMS in proportion)", "mean target displacement (mm)");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vrcm distortion: %s\n", e.what());
        return 2;
    }
    std::size_t least = 0;
    for (std::size_t w = 1; w < wf.size(); ++w)
        if (slopesAngle[w] < slopesAngle[least]) least = w;

    if (json) {
        nlohmann::ordered_json j;
        j["tracker"] = presetName;
        j["strategy"] = toString(opt.params.strategy);
        j["plan_frame"] = toString(opt.planFrame);
        j["trials"] = opt.trials;
        j["first_seed"] = opt.baseSeed;
        nlohmann::ordered_json pts = nlohmann::ordered_json::array();
        for (const DistortionStudyPoint& p : points) {
            nlohmann::ordered_json q;
            q["scale"] = p.scale;
            q["field_position_rms_mm"] = p.positionRmsMm;
            q["field_orientation_rms_deg"] = p.orientationRmsDeg;
            for (std::size_t w = 0; w < wf.size(); ++w)
                q[toString(wf[w])] = {{"ok", p.workflows[w].ok},
                                      {"angle_error_deg", p.workflows[w].angleErrorDeg.mean},
                                      {"target_displacement_mm", p.workflows[w].targetDisplacementMm.mean}};
            q["tip_error_rms_mm"] = p.tipErrorRmsMm;
            q["displacement_error_rms_mm"] = p.displacementErrorRmsMm;
            q["displacement_mean_mm"] = p.displacementMeanMm;
            pts.push_back(q);
        }
        j["points"] = pts;
        nlohmann::ordered_json sl;
        for (std::size_t w = 0; w < wf.size(); ++w)
            sl[toString(wf[w])] = {{"angle_deg_per_mm", slopesAngle[w]}, {"displacement_mm_per_mm", slopesDisp[w]}};
        j["slopes"] = sl;
        j["degrades_least"] = toString(wf[least]);
        j["csv"] = csv;
        j["png"] = png;
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }

    std::printf("Accuracy against field distortion: tracker %s, %s search, plan frame %s, %d trials per set and "
                "workflow (seeds %llu..%llu)\n\n",
                presetName.c_str(), toString(opt.params.strategy), toString(opt.planFrame), opt.trials, opt.baseSeed,
                opt.baseSeed + static_cast<unsigned long long>(opt.trials) - 1);
    std::printf("%-7s %-16s", "scale", "field RMS");
    for (WorkflowKind w : wf) std::printf(" | %-22s", title(w));
    std::printf(" | %s\n", "relative measurement (1 deg step)");
    std::printf("%-7s %-16s", "", "mm / deg");
    for (std::size_t w = 0; w < wf.size(); ++w) std::printf(" | %-22s", "angle deg / target mm");
    std::printf(" | %s\n", "tip error / displacement error (mm)");
    for (const DistortionStudyPoint& p : points) {
        std::printf("%-7s %-16s", significant(p.scale, 3).c_str(),
                    (fixed(p.positionRmsMm, 2) + " / " + fixed(p.orientationRmsDeg, 2)).c_str());
        for (std::size_t w = 0; w < wf.size(); ++w) {
            const MonteCarloResult& m = p.workflows[w];
            std::printf(" | %-22s", (fixed(m.angleErrorDeg.mean, 2) + " / " + fixed(m.targetDisplacementMm.mean, 2) +
                                     " (" + std::to_string(m.ok) + ")")
                                        .c_str());
        }
        std::printf(" | %s / %s of %s\n", fixed(p.tipErrorRmsMm, 3).c_str(), fixed(p.displacementErrorRmsMm, 4).c_str(),
                    fixed(p.displacementMeanMm, 2).c_str());
    }
    std::printf("\nSlope of the mean angle error against the field's position RMS (deg per mm):");
    for (std::size_t w = 0; w < wf.size(); ++w) std::printf(" %s %.3f;", title(wf[w]), slopesAngle[w]);
    std::printf("\nSlope of the mean target displacement (mm per mm):");
    for (std::size_t w = 0; w < wf.size(); ++w) std::printf(" %s %.3f;", title(wf[w]), slopesDisp[w]);
    std::printf("\nDegrades least (angle): %s\n", title(wf[least]));
    if (!points.empty()) {
        const DistortionStudyPoint& p = points.back();
        if (p.tipErrorRmsMm > 0)
            std::printf("Relative measurement at the largest field: a %.2f mm tip displacement is read with a %.4f mm "
                        "error (%.2f %%), while the tip itself is read %.3f mm off (%.0f times more)\n",
                        p.displacementMeanMm, p.displacementErrorRmsMm,
                        100.0 * p.displacementErrorRmsMm / std::max(p.displacementMeanMm, 1e-12), p.tipErrorRmsMm,
                        p.tipErrorRmsMm / std::max(p.displacementErrorRmsMm, 1e-12));
    }
    std::printf("\nCSV: %s, PNG: %s, %s\n", csv.c_str(), png.c_str(), dispPng.c_str());
    return 0;
}

}  // namespace vrcm::cli
