#include "app/cli/SessionReport.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "app/cli/Plot.h"
#include "control/core/Text.h"
#include "control/heuristic/Heuristic.h"
#include "devices/sim/SimulatedWorld.h"

namespace vrcm::cli {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                           static_cast<unsigned char>(in[i + 2]);
        out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
    }
    if (i + 1 == in.size()) {
        const unsigned v = static_cast<unsigned char>(in[i]) << 16;
        out += {t[(v >> 18) & 63], t[(v >> 12) & 63], '=', '='};
    } else if (i + 2 == in.size()) {
        const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
        out += {t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
    }
    return out;
}

std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '&': o += "&amp;"; break;
            case '"': o += "&quot;"; break;
            default: o += c;
        }
    }
    return o;
}

std::string num(double v, int decimals) { return std::isfinite(v) ? fixed(v, decimals) : std::string("&ndash;"); }

std::string vec(const Vector3d& v, int decimals = 2) {
    return "(" + num(v.x(), decimals) + ", " + num(v.y(), decimals) + ", " + num(v.z(), decimals) + ")";
}

std::string row(const std::string& label, const std::string& value) {
    return "<tr><th>" + label + "</th><td>" + value + "</td></tr>\n";
}

bool vrcmPhase(const std::string& phase) { return phase == "fine" || phase == "final"; }

struct Figure {
    std::string file, caption, png;
};

class Page {
public:
    std::string html;
    std::vector<Figure> figures;

    void section(const std::string& id, const std::string& title) { html += "<h2 id=\"" + id + "\">" + title + "</h2>\n"; }
    void figure(const std::string& file, const std::string& caption, std::string png) {
        html += "<figure><img src=\"data:image/png;base64," + base64(png) + "\" alt=\"" + esc(caption) + "\" data-file=\"" +
                file + "\"><figcaption>" + caption + " <span class=\"file\">(" + file + ")</span></figcaption></figure>\n";
        figures.push_back({file, caption, std::move(png)});
    }
    void note(const std::string& text) { html += "<p class=\"note\">" + text + "</p>\n"; }
};

const char* kStyle = R"(
body { font-family: "DejaVu Sans", Arial, sans-serif; color: #222; margin: 0; background: #f4f5f7; }
main { max-width: 1000px; margin: 0 auto; padding: 24px 32px 48px; background: #fff; }
h1 { font-size: 26px; margin: 0 0 4px; }
h2 { font-size: 19px; margin: 34px 0 10px; padding-bottom: 4px; border-bottom: 2px solid #dde1e6; }
.sub { color: #555; margin: 0 0 18px; font-size: 14px; }
.verdict { display: flex; align-items: center; gap: 18px; padding: 14px 18px; border-radius: 6px; margin: 12px 0 8px; }
.verdict.ok { background: #e6f4ea; border: 1px solid #8bc59a; }
.verdict.stopped { background: #fdecea; border: 1px solid #e3a29b; }
.badge { font-weight: bold; font-size: 20px; padding: 6px 14px; border-radius: 4px; color: #fff; letter-spacing: 0.5px; }
.ok .badge { background: #2e7d32; } .stopped .badge { background: #c62828; }
.verdict p { margin: 2px 0; font-size: 14px; }
table { border-collapse: collapse; margin: 6px 0 10px; font-size: 14px; }
th, td { border: 1px solid #d5d9de; padding: 5px 10px; text-align: left; vertical-align: top; }
th { background: #f1f3f5; font-weight: 600; }
table.metrics td, table.metrics th { text-align: right; } table.metrics th:first-child { text-align: left; }
figure { margin: 14px 0 22px; } figure img { width: 100%; border: 1px solid #e3e6ea; }
figcaption { font-size: 13px; color: #555; margin-top: 4px; } .file { color: #999; }
.note { font-size: 13px; color: #666; font-style: italic; }
nav { font-size: 13px; margin: 10px 0 0; } nav a { margin-right: 12px; color: #1f5fa8; text-decoration: none; }
.mono { font-family: "DejaVu Sans Mono", monospace; font-size: 13px; }
)";

// The angle (deg) between the needle and the path over an alpha-beta window, from the
// scenario's true kinematics (the search's landscape as the truth has it).
struct Landscape {
    std::vector<double> alphas, betas, values;
};

Landscape angleLandscape(const Scenario& sc, const Plan& plan, double a0, double a1, double b0, double b1) {
    Landscape l;
    const double span = std::max(a1 - a0, b1 - b0);
    const double step = std::max(0.25, std::ceil(span / 140.0 * 4.0) / 4.0);
    for (double a = a0; a <= a1 + 1e-9; a += step) l.alphas.push_back(a);
    for (double b = b0; b <= b1 + 1e-9; b += step) l.betas.push_back(b);
    for (double b : l.betas)
        for (double a : l.alphas)
            l.values.push_back(angleBetweenDeg(simNeedleAt(sc.robot, a, b).direction(), plan.direction()));
    return l;
}

}  // namespace

std::vector<ReportFile> buildSessionReport(const SessionLog& log) {
    Page page;
    const std::optional<RunResult>& res = log.result;
    const std::string scenario = res ? res->scenario : log.scenarioName;
    const RunParameters params = log.params ? *log.params : RunParameters{};
    const bool haveParams = log.params.has_value();
    const bool truth = res ? res->haveTruth : (log.devices && log.devices->truth);

    // ---- per-step series --------------------------------------------------------------
    std::vector<double> x, heur, trueAngle, measAngle, trueEntry, measEntry;
    std::vector<double> exX, exTrue, exMeas;
    for (const LoggedStep& ls : log.steps) {
        const StepEvent& e = ls.step;
        x.push_back(e.index);
        heur.push_back(e.heuristicValue);
        trueAngle.push_back(e.haveTruth ? e.trueAngleErrorDeg : kNaN);
        trueEntry.push_back(e.haveTruth ? e.trueTipToEntryMm : kNaN);
        const bool m = e.haveMeasurement && log.plan;
        measAngle.push_back(m ? angleBetweenDeg(e.measuredDirection, log.plan->direction()) : kNaN);
        measEntry.push_back(m ? (e.measuredTipMm - log.plan->entryMm).norm() : kNaN);
        if (vrcmPhase(e.phase)) {
            exX.push_back(e.index);
            exTrue.push_back(e.haveTruth ? e.trueTipToEntryMm : kNaN);
            exMeas.push_back(measEntry.back());
        }
    }
    double maxTrueExcursion = kNaN, maxMeasExcursion = kNaN;
    for (double v : exTrue)
        if (std::isfinite(v)) maxTrueExcursion = std::isfinite(maxTrueExcursion) ? std::max(maxTrueExcursion, v) : v;
    for (double v : exMeas)
        if (std::isfinite(v)) maxMeasExcursion = std::isfinite(maxMeasExcursion) ? std::max(maxMeasExcursion, v) : v;

    // ---- header and verdict -------------------------------------------------------------
    std::string& h = page.html;
    h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>vrcm run report: " + esc(scenario) +
         "</title>\n<style>" + kStyle + "</style></head>\n<body><main>\n";
    h += "<h1>Needle placement run: " + esc(scenario.empty() ? std::string("(no scenario)") : scenario) + "</h1>\n";
    h += "<p class=\"sub\">" + (haveParams ? std::string(toString(params.workflow)) + " workflow, " + toString(params.strategy) +
                                                 " strategy, " + toString(params.heuristic) + " heuristic"
                                           : std::string("parameters not recorded")) +
         " &middot; recorded by " + esc(log.program) + " " + esc(log.version) + " on " + esc(log.createdUtc) +
         " &middot; " + esc(log.devices ? log.devices->description : std::string("devices not recorded")) + "</p>\n";
    const bool ok = res && res->status == RunStatus::Ok;
    h += std::string("<div class=\"verdict ") + (ok ? "ok" : "stopped") + "\"><span class=\"badge\">" +
         (res ? (ok ? std::string("OK") : std::string("STOPPED")) : std::string("CUT SHORT")) + "</span><div>";
    if (res) {
        h += "<p><b>Status: " + esc(toString(res->status)) + "</b>" + (res->message.empty() ? "" : ": " + esc(res->message)) +
             (res->converged ? " &middot; alignment converged" : " &middot; alignment did not converge") + "</p>";
        if (res->haveTruth)
            h += "<p>Final angle error " + num(res->finalAngleErrorDeg, 3) + "&deg;, tip " + num(res->finalEntryErrorMm, 3) +
                 " mm from the entry when aligned, " + num(res->finalTargetDisplacementMm, 3) + " mm from the target after insertion.</p>";
    } else {
        h += "<p><b>The log ends before the run's result</b> (" + esc(log.truncation) + ").</p>";
    }
    if (std::isfinite(maxTrueExcursion) || std::isfinite(maxMeasExcursion)) {
        const double worst = std::isfinite(maxTrueExcursion) ? maxTrueExcursion : maxMeasExcursion;
        h += "<p>Excursion at the skin: at most " + num(worst, 3) + " mm (" + (std::isfinite(maxTrueExcursion) ? "true" : "measured") +
             ") against the bound of " + num(params.excursionBoundMm, 2) + " mm: " +
             (worst <= params.excursionBoundMm ? "within the bound" : "<b>above the bound</b>") + ".</p>";
    }
    h += "</div></div>\n";
    h += "<nav><a href=\"#results\">Results</a><a href=\"#plan\">Plan</a><a href=\"#calibration\">Calibrations</a>"
         "<a href=\"#convergence\">Convergence</a><a href=\"#path\">Alpha-beta path</a><a href=\"#excursion\">Excursion</a>"
         "<a href=\"#timings\">Timings</a></nav>\n";

    // ---- results ----------------------------------------------------------------------
    page.section("results", "Final errors");
    if (res) {
        h += "<table class=\"metrics\"><tr><th></th><th>initial</th><th>final</th></tr>\n";
        if (res->haveTruth) {
            h += "<tr><th>angle error (deg)</th><td>" + num(res->initialAngleErrorDeg, 3) + "</td><td>" +
                 num(res->finalAngleErrorDeg, 3) + "</td></tr>\n";
            h += "<tr><th>target displacement (mm)</th><td>" + num(res->initialTargetDisplacementMm, 3) + "</td><td>" +
                 num(res->finalTargetDisplacementMm, 3) + "</td></tr>\n";
            h += "<tr><th>tip to entry when aligned (mm)</th><td></td><td>" + num(res->finalEntryErrorMm, 3) + "</td></tr>\n";
        }
        h += "<tr><th>rotation / translation / insertion steps</th><td></td><td>" + std::to_string(res->steps.rotation) +
             " / " + std::to_string(res->steps.translation) + " / " + std::to_string(res->steps.insertion) + "</td></tr>\n";
        h += "<tr><th>readings / tracker samples</th><td></td><td>" + std::to_string(res->steps.readings) + " / " +
             std::to_string(res->steps.samples) + "</td></tr>\n</table>\n";
        if (!res->haveTruth)
            page.note("These devices offer no ground truth: the errors the simulator reports are not known; the figures show the controller's measurements.");
        else
            page.note("All initial and final figures are the simulator's ground truth; the controller saw only tracker readings.");
    } else {
        page.note("No result: the log ends early.");
    }

    // ---- plan ------------------------------------------------------------------------
    page.section("plan", "Plan");
    if (log.plan) {
        const Plan& p = *log.plan;
        h += "<table>" + row("entry (mm, tracker)", vec(p.entryMm)) + row("target (mm, tracker)", vec(p.targetMm)) +
             row("depth (mm)", num(p.depthMm(), 2)) + row("direction (entry to target)", vec(p.direction(), 4));
        if (log.registration)
            h += row("registration", "image to tracker from " + std::to_string(log.registration->fiducials) +
                                         " fiducials, FRE " + num(log.registration->freMm, 3) + " mm" +
                                         (log.registration->expectedTreMm ? ", expected TRE at the target " +
                                                                                num(*log.registration->expectedTreMm, 3) + " mm"
                                                                          : std::string()) +
                                         (log.registration->source.empty() ? "" : " (" + esc(log.registration->source) + ")"));
        else
            h += row("registration", "none (the plan is in tracker coordinates)");
        h += "</table>\n";
        // The tip's path in the plane of the path and the tip's start: depth along the path
        // against the lateral offset from it.
        const Vector3d d = p.direction();
        Vector3d start = log.start && log.start->haveTruth ? log.start->tipMm
                         : !log.steps.empty() && log.steps.front().step.haveMeasurement ? log.steps.front().step.measuredTipMm
                                                                                           : p.entryMm + Vector3d::UnitX();
        Vector3d lat = (start - p.entryMm) - (start - p.entryMm).dot(d) * d;
        if (lat.norm() < 1e-9) lat = d.unitOrthogonal();
        lat.normalize();
        const auto project = [&](const Vector3d& q, std::vector<double>& xs, std::vector<double>& ys) {
            xs.push_back((q - p.entryMm).dot(lat));
            ys.push_back(-(q - p.entryMm).dot(d));
        };
        LineSeries path{"planned path, entry to target", {}, {}, true, false};
        project(p.entryMm, path.x, path.y);
        project(p.targetMm, path.x, path.y);
        LineSeries trueTip{"needle tip (truth)", {}, {}}, measTip{"needle tip (measured)", {}, {}};
        if (log.start && log.start->haveTruth) project(log.start->tipMm, trueTip.x, trueTip.y);
        for (const LoggedStep& ls : log.steps) {
            if (ls.step.haveTruth) project(ls.step.trueTipMm, trueTip.x, trueTip.y);
            if (ls.step.haveMeasurement) project(ls.step.measuredTipMm, measTip.x, measTip.y);
        }
        LineSeries ends{"entry and target", {}, {}, false, true};
        project(p.entryMm, ends.x, ends.y);
        project(p.targetMm, ends.x, ends.y);
        std::vector<LineSeries> s{path};
        if (!trueTip.x.empty()) s.push_back(trueTip);
        if (!measTip.x.empty()) s.push_back(measTip);
        s.push_back(ends);
        PlotOptions o;
        o.equalAspect = true;
        o.yFromZero = false;
        o.height = 760;
        page.figure("plan.png",
                    "The needle tip's path in the plane of the planned path and the tip's start: 0 is the entry, the "
                    "target is at &minus;depth; the tip approaches the entry, pivots there, and is inserted.",
                    linePlotPng(s, "Plan: the tip's path beside the planned path", "lateral offset from the path (mm)",
                                "along the path (mm, entry 0, target below)", o));
    } else {
        page.note("No plan recorded.");
    }

    // ---- calibrations ----------------------------------------------------------------
    page.section("calibration", "Calibrations");
    if (log.calibration) {
        const LoggedCalibration& c = *log.calibration;
        const auto opt = [](const std::optional<double>& v, int dec, const char* unit) {
            return v ? num(*v, dec) + " " + unit : std::string("not recorded");
        };
        h += "<table>" + row("source", esc(c.source)) + row("status", c.ok ? "accepted" : "refused: " + esc(c.reason)) +
             row("made", c.createdUtc.empty() ? "not recorded" : esc(c.createdUtc)) +
             row("method", c.method.empty() ? "not recorded" : esc(c.method)) +
             (c.devices.empty() ? std::string() : row("devices", esc(c.devices))) +
             row("pivot calibration RMS error", opt(c.pivotRmsErrorMm, 3, "mm")) +
             row("spin calibration axis error", opt(c.spinErrorDeg, 3, "deg")) +
             row("stage calibration residual RMS", opt(c.stageResidualRmsMm, 3, "mm"));
        if (c.ok) {
            h += row("needle tip in the sensor frame (mm)", vec(c.tool.tipInSensorMm, 3)) +
                 row("needle axis in the sensor frame", vec(c.tool.axisInSensor(), 4));
            std::string m = "<span class=\"mono\">";
            for (int r = 0; r < 3; ++r)
                m += "[" + num(c.stage.matrix(r, 0), 4) + ", " + num(c.stage.matrix(r, 1), 4) + ", " +
                     num(c.stage.matrix(r, 2), 4) + "]" + (r < 2 ? "<br>" : "");
            h += row("stage matrix (tracker mm per commanded mm)", m + "</span>");
        }
        if (c.simTimeS > 0) h += row("simulated time", num(c.simTimeS, 2) + " s");
        h += "</table>\n";
    } else {
        page.note("No calibration recorded.");
    }

    // ---- convergence -----------------------------------------------------------------
    page.section("convergence", "Convergence");
    if (!log.steps.empty()) {
        const bool cross = params.heuristic == HeuristicKind::Cross;
        PlotOptions logY;
        logY.logY = true;
        logY.height = 560;
        page.figure("heuristic.png",
                    "The heuristic after each session step (a step is one reading or one motion), as the controller saw it.",
                    linePlotPng({{std::string("heuristic (") + (cross ? "cross product, sin θ" : "distance metric, mm") + ")",
                                  x, heur}},
                                "Heuristic per step", "session step", cross ? "sin(theta)" : "d_normal (mm)", logY));
        std::vector<LineSeries> ang, ent;
        if (truth) ang.push_back({"angle error (truth)", x, trueAngle});
        ang.push_back({"angle error (measured)", x, measAngle});
        if (truth) ent.push_back({"tip to entry (truth)", x, trueEntry});
        ent.push_back({"tip to entry (measured)", x, measEntry});
        page.figure("angle-error.png", "The angle between the needle and the planned path after each step.",
                    linePlotPng(ang, "Angle error per step", "session step", "angle to the path (deg)", logY));
        page.figure("tip-to-entry.png", "The distance of the needle tip from the entry point after each step.",
                    linePlotPng(ent, "Tip to entry per step", "session step", "tip to entry (mm)", logY));
    } else {
        page.note("No steps recorded.");
    }

    // ---- alpha-beta path -------------------------------------------------------------
    page.section("path", "Alpha-beta path");
    {
        LineSeries path{"rotation stage (truth)", {}, {}}, cmd{"rotation stage (commanded)", {}, {}};
        const double a0 = log.start && log.start->haveTruth ? log.start->joints.alphaDeg
                          : log.scenario                   ? log.scenario->robot.rotationStage.startAlphaDeg
                                                           : 0.0;
        const double b0 = log.start && log.start->haveTruth ? log.start->joints.betaDeg
                          : log.scenario                   ? log.scenario->robot.rotationStage.startBetaDeg
                                                           : 0.0;
        path.x.push_back(a0);
        path.y.push_back(b0);
        cmd.x.push_back(a0);
        cmd.y.push_back(b0);
        for (const LoggedStep& ls : log.steps) {
            if (ls.haveJoints) {
                path.x.push_back(ls.trueJoints.alphaDeg);
                path.y.push_back(ls.trueJoints.betaDeg);
            }
            cmd.x.push_back(a0 + ls.step.alphaCommandedDeg);
            cmd.y.push_back(b0 + ls.step.betaCommandedDeg);
        }
        const LineSeries& shown = path.x.size() > 1 ? path : cmd;
        LineSeries start{"start", {shown.x.front()}, {shown.y.front()}, false, true};
        LineSeries end{"end", {shown.x.back()}, {shown.y.back()}, false, true};
        std::vector<LineSeries> overlay{shown, start, end};
        if (&shown == &path) overlay.insert(overlay.begin() + 1, cmd);
        double lo = 1e9, hi = -1e9, blo = 1e9, bhi = -1e9;
        for (const LineSeries& s : overlay)
            for (std::size_t i = 0; i < s.x.size(); ++i) {
                lo = std::min(lo, s.x[i]), hi = std::max(hi, s.x[i]);
                blo = std::min(blo, s.y[i]), bhi = std::max(bhi, s.y[i]);
            }
        const double margin = std::max(8.0, 0.3 * std::max(hi - lo, bhi - blo));
        if (log.scenario && log.plan) {
            const Landscape l = angleLandscape(*log.scenario, *log.plan, std::max(-180.0, lo - margin),
                                               std::min(180.0, hi + margin), std::max(-180.0, blo - margin),
                                               std::min(180.0, bhi + margin));
            PlotOptions o;
            o.height = 820;
            page.figure("alpha-beta.png",
                        "The rotation stage's path from start to end over the angle between the needle and the path, "
                        "computed from the scenario's true kinematics (dark is aligned). The commanded path is the "
                        "sum of the commanded increments; the true one differs by the stage's scale and execution errors.",
                        heatMapPng(l.alphas, l.betas, l.values, "Alpha-beta path over the angle to the path",
                                   "alpha (deg)", "beta (deg)", "angle between needle and path (deg)", overlay, o));
        } else {
            PlotOptions o;
            o.equalAspect = true;
            o.yFromZero = false;
            page.figure("alpha-beta.png", "The rotation stage's commanded path (the sum of the commanded increments).",
                        linePlotPng(overlay, "Alpha-beta path", "alpha (deg)", "beta (deg)", o));
        }
    }

    // ---- excursion -------------------------------------------------------------------
    page.section("excursion", "Excursion at the skin");
    if (!exX.empty()) {
        std::vector<LineSeries> s;
        if (truth) s.push_back({"tip to entry (truth)", exX, exTrue});
        s.push_back({"tip to entry (measured)", exX, exMeas});
        s.push_back({"excursion bound", {exX.front(), exX.back()}, {params.excursionBoundMm, params.excursionBoundMm}, true, false});
        PlotOptions o;
        o.height = 560;
        page.figure("excursion.png",
                    "The tip's distance from the entry during the Virtual RCM phases (fine alignment and the final entry "
                    "check), when the tip is at the skin: each rotation increment is kept short enough that the tip "
                    "stays within the bound before the compensating move brings it back.",
                    linePlotPng(s, "Excursion at the skin against its bound", "session step", "tip to entry (mm)", o));
        h += "<table class=\"metrics\"><tr><th>bound</th><td>" + num(params.excursionBoundMm, 3) + " mm</td></tr>";
        if (std::isfinite(maxTrueExcursion)) h += "<tr><th>largest true excursion</th><td>" + num(maxTrueExcursion, 3) + " mm</td></tr>";
        if (std::isfinite(maxMeasExcursion))
            h += "<tr><th>largest measured excursion</th><td>" + num(maxMeasExcursion, 3) + " mm</td></tr>";
        h += "</table>\n";
    } else {
        page.note("This run has no Virtual RCM phase (" + std::string(haveParams ? toString(params.workflow) : "?") +
                  "): the needle is never turned with its tip at the skin.");
    }

    // ---- timings ---------------------------------------------------------------------
    page.section("timings", "Timings");
    {
        std::vector<std::string> phases;
        std::map<std::string, double> simS;
        std::map<std::string, int> steps;
        double prev = 0.0;
        for (const LoggedStep& ls : log.steps) {
            const std::string& ph = ls.step.phase;
            if (!simS.count(ph)) phases.push_back(ph);
            simS[ph] += ls.step.simTimeS - prev;
            steps[ph] += 1;
            prev = ls.step.simTimeS;
        }
        h += "<table class=\"metrics\"><tr><th>phase</th><th>session steps</th><th>device time (s)</th></tr>\n";
        for (const std::string& ph : phases)
            h += "<tr><th>" + esc(ph) + "</th><td>" + std::to_string(steps[ph]) + "</td><td>" + num(simS[ph], 3) + "</td></tr>\n";
        h += "</table>\n";
        double total = 0.0, worst = 0.0;
        for (const LoggedDecision& d : log.decisions) {
            total += d.computeMs;
            worst = std::max(worst, d.computeMs);
        }
        h += "<table>";
        if (log.calibration && log.calibration->simTimeS > 0)
            h += row("calibrations (device time)", num(log.calibration->simTimeS, 2) + " s");
        if (res) h += row("run (device time)", num(res->simTimeS, 2) + " s");
        h += row("controller decisions", std::to_string(log.decisions.size()));
        if (!log.decisions.empty())
            h += row("controller compute", num(total, 3) + " ms in all, " + num(total / log.decisions.size() * 1e3, 1) +
                                               " &micro;s a decision on average, " + num(worst * 1e3, 1) + " &micro;s at most");
        h += "</table>\n";
    }

    // ---- operator, notes ---------------------------------------------------------------
    page.section("operator", "Operator actions and notes");
    if (log.operators.empty()) {
        page.note("No operator action was recorded (no pause, stop, E-STOP or insertion question).");
    } else {
        h += "<table><tr><th>device time (s)</th><th>action</th><th>detail</th></tr>\n";
        for (const LoggedOperator& o : log.operators)
            h += "<tr><td>" + num(o.timeS, 3) + "</td><td>" + toString(o.action) + "</td><td>" + esc(o.detail) + "</td></tr>\n";
        h += "</table>\n";
    }
    if (log.truncated) page.note("The log ends early: " + esc(log.truncation) + ".");
    for (const std::string& k : log.unknownParameters) page.note("Recorded parameter not known to this vrcm: " + esc(k) + ".");
    if (!log.others.empty())
        page.note(std::to_string(log.others.size()) + " event(s) of types this vrcm does not show are in the log.");
    h += "<p class=\"note\">Session log " + esc(log.path) + ", schema vrcm-session-log " + std::to_string(log.major) + "." +
         std::to_string(log.minor) + ", " + std::to_string(log.lines) + " events.</p>\n";
    h += "</main></body></html>\n";

    std::vector<ReportFile> files{{"report.html", page.html}};
    for (Figure& f : page.figures) files.push_back({f.file, std::move(f.png)});
    return files;
}

}  // namespace vrcm::cli
