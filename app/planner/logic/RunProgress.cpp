#include "app/planner/logic/RunProgress.h"

#include <cmath>

#include "app/planner/logic/RunChoices.h"
#include "control/core/Text.h"
#include "control/workflow/WorkflowPhases.h"
#include "devices/session/RunSession.h"

namespace vrcm {

void RunProgress::begin(const Plan& plan, const RunParameters& params) {
    plan_ = plan;
    params_ = params;
    startAlphaDeg_ = startBetaDeg_ = 0.0;
    haveStart_ = startShown_ = false;
    eventsShown_ = 0;
    lastMotions_ = -1;
    last_.reset();
}

void RunProgress::setStart(double startAlphaDeg, double startBetaDeg) {
    startAlphaDeg_ = startAlphaDeg;
    startBetaDeg_ = startBetaDeg;
    haveStart_ = true;
}

ProgressUpdate RunProgress::apply(const StepEvent& e) {
    ProgressUpdate u;
    if (!startShown_) {
        u.pathStartDeg = Eigen::Vector2d(startAlphaDeg_, startBetaDeg_);
        startShown_ = true;
    }
    ++eventsShown_;
    const int motions = e.steps.rotation + e.steps.translation + e.steps.insertion;
    if (e.action == "read" || e.finished) {
        const double angle = e.haveTruth         ? e.trueAngleErrorDeg
                             : e.haveMeasurement ? angleErrorDeg(e.measuredDirection, plan_)
                                                 : NAN;
        // Tip to entry means nothing once the needle goes in: the plot stops there (the view
        // shows the depth instead).
        const bool inserting = e.steps.insertion > 0 || e.depthCommandedMm > 0;
        const double dist = inserting            ? NAN
                            : e.haveTruth        ? e.trueTipToEntryMm
                            : e.haveMeasurement  ? (e.measuredTipMm - plan_.entryMm).norm()
                                                 : NAN;
        u.sample = PlotSample{motions, e.heuristicValue, angle, dist};
    }
    if (e.action == "rotate")
        u.pathPointDeg = Eigen::Vector2d(startAlphaDeg_ + e.alphaCommandedDeg, startBetaDeg_ + e.betaCommandedDeg);
    if (motions != lastMotions_) {
        if (e.haveTruth || e.haveMeasurement) u.trailPointMm = e.haveTruth ? e.trueTipMm : e.measuredTipMm;
        lastMotions_ = motions;
    }
    if (e.depthCommandedMm > 0 || e.phase == "insert") u.insertionDepthMm = e.depthCommandedMm;
    last_ = e;
    return u;
}

std::string RunProgress::stateText(bool paused) const {
    if (!last_) return {};
    const StepEvent& e = *last_;
    if (e.finished) return std::string("Finished: ") + toString(e.status);
    return std::string(paused ? "Paused" : "Running") + ": " + e.phase + " (" + e.action + ")";
}

std::string RunProgress::stepsText() const {
    if (!last_) return {};
    const StepCounts& s = last_->steps;
    return "steps: " + std::to_string(s.rotation) + " rotation · " + std::to_string(s.translation) +
           " translation · " + std::to_string(s.insertion) + " insertion";
}

std::string RunProgress::timeText() const { return last_ ? "t = " + fixed(last_->simTimeS, 2) + " s" : std::string(); }

std::string RunProgress::captionText() const {
    if (!last_) return {};
    const StepEvent& e = *last_;
    std::string text = workflowLabel(params_.workflow) + " · " + toString(params_.strategy) + "\nphase: " + e.phase +
                       "   step " + std::to_string(e.steps.rotation + e.steps.translation + e.steps.insertion);
    if (e.haveTruth) {
        text += "\nangle error " + fixed(e.trueAngleErrorDeg, 2) + "°";
        if (e.steps.insertion == 0) text += "   tip to entry " + fixed(e.trueTipToEntryMm, 2) + " mm";
        else text += "   tip to target " + fixed((e.trueTipMm - plan_.targetMm).norm(), 2) + " mm";
    }
    return text;
}

}  // namespace vrcm
