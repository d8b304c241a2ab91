#pragma once
// What the station shows of a run while it goes on, worked out from the controller's step
// events (control/workflow/RunTypes.h StepEvent), one event at a time in order:
//   - one plot sample per tracker reading: the heuristic, the angle error (true in simulation,
//     else from the reading) and the tip-to-entry distance (none once insertion starts),
//     against the number of robot motions so far;
//   - the search path: the commanded alpha, beta (from the start) after each rotation;
//   - the tip's trail: one point per robot motion;
//   - the insertion depth while the needle goes in;
//   - the status texts (controller state, step counts, device time, the view's caption).
// Plain C++: the display applies the updates, tests check them.
#include <optional>
#include <string>

#include "control/workflow/RunTypes.h"

namespace vrcm {

struct PlotSample {
    int motions = 0;             // robot motions so far (the x axis)
    double heuristic = 0.0;      // NaN: no point
    double angleErrorDeg = 0.0;  // NaN: no point
    double tipToEntryMm = 0.0;   // NaN: no point
};

struct ProgressUpdate {
    std::optional<PlotSample> sample;
    std::optional<Eigen::Vector2d> pathPointDeg;  // (alpha, beta), true angles
    std::optional<Vector3d> trailPointMm;
    std::optional<double> insertionDepthMm;       // commanded so far (of plannedDepthMm())
    std::optional<Eigen::Vector2d> pathStartDeg;  // the first update of a run: where it began
};

class RunProgress {
public:
    // A new run: its plan and parameters. The rotation stage's angles at its start come once
    // the session has started (setStart(), before the first event is applied).
    void begin(const Plan& plan, const RunParameters& params);
    void setStart(double startAlphaDeg, double startBetaDeg);
    bool hasStart() const { return haveStart_; }
    ProgressUpdate apply(const StepEvent& e);

    const Plan& plan() const { return plan_; }
    const RunParameters& parameters() const { return params_; }
    double plannedDepthMm() const { return plan_.depthMm(); }
    Eigen::Vector2d startDeg() const { return {startAlphaDeg_, startBetaDeg_}; }
    int eventsShown() const { return eventsShown_; }
    const std::optional<StepEvent>& last() const { return last_; }
    // Insertion commanded so far (0 before the first event).
    double depthCommandedMm() const { return last_ ? last_->depthCommandedMm : 0.0; }

    // Texts of the last event (empty before one): "Running: coarse (rotate)" or
    // "Finished: ok"; "steps: 9 rotation · 3 translation · 1 insertion"; "t = 0.52 s"; and
    // the view's caption (workflow, strategy, phase, step; true errors in simulation).
    std::string stateText(bool paused) const;
    std::string stepsText() const;
    std::string timeText() const;
    std::string captionText() const;

private:
    Plan plan_;
    RunParameters params_;
    double startAlphaDeg_ = 0.0, startBetaDeg_ = 0.0;
    bool haveStart_ = false, startShown_ = false;
    int eventsShown_ = 0;
    int lastMotions_ = -1;
    std::optional<StepEvent> last_;
};

}  // namespace vrcm
