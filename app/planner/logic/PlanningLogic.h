#pragma once
// The Planning module's logic: the plan (entry and target, tracker frame, mm) of the loaded
// scenario and what the station works out about it from the robot's description
// (PlanGeometry.h): whether it is within reach, the search space the Workflow's heuristic
// spans over the rotation stage's range with the right-way solutions, the phantom's skin patch
// and the target plane. Plan files are devices/files/PlanFile.h. Plain C++: the Planning
// panel edits and undoes, this decides and computes.
#include <string>
#include <vector>

#include "app/planner/PlanGeometry.h"
#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"
#include "devices/files/Scenario.h"

namespace vrcm {

// The plan's points as the Data section's point list names them (in the manner of a Slicer
// Markups list: Entry first, then Target).
enum class PlanPoint { Entry = 0, Target = 1 };
const char* toString(PlanPoint p);  // "Entry", "Target"

struct SearchSpace {
    HeuristicMap map;                          // the heuristic over the alpha-beta range
    std::vector<AlignmentSolution> solutions;  // the right-way alignments (up to two)
    std::string title;                         // "cross product, sin θ", ...
    std::string plotTitle;                     // title of the live heuristic plot
};

class PlanningLogic {
public:
    // The scenario's robot and plan; the skin patch goes through its entry, at right angles
    // to its path there (the phantom stays put while the plan is edited).
    void setScenario(const Scenario& scenario);
    bool haveScenario() const { return haveScenario_; }
    const RobotSpec& robot() const { return robot_; }

    const Plan& plan() const { return plan_; }
    void setPlan(const Plan& plan) { plan_ = plan; }

    // "" when the plan is within reach (or no scenario is loaded), else one sentence why not.
    std::string reachProblem(const Plan& plan) const;

    // Locked points (the Data section's Lock boxes, as Slicer's Markups locks): the user's
    // edits (typed in the Planning panel or the point list, picked, dragged) may not move them;
    // a plan that replaces the whole (a plan file, 3D Slicer's, a navigation target) may. A new
    // scenario keeps the locks. lockProblem() is "" when going from the present plan to `plan`
    // moves no locked point, else one sentence naming the point.
    void setLocked(PlanPoint p, bool locked) { locked_[int(p)] = locked; }
    bool locked(PlanPoint p) const { return locked_[int(p)]; }
    std::string lockProblem(const Plan& plan) const;
    // The search space of `heuristic` for the present plan (empty map without a scenario).
    SearchSpace searchSpace(HeuristicKind heuristic) const;

    // The skin patch: a point on it (the scenario's entry) and its unit normal there,
    // pointing out of the body (from the target towards the entry); UnitZ when degenerate.
    Vector3d skinPointMm() const { return skinPointMm_; }
    Vector3d skinNormal() const { return skinNormal_; }
    bool haveSkin() const { return haveSkin_; }
    // Where the stage axes are drawn: beside the entry, on the skin, where the user looks.
    Vector3d stageAxesOriginMm() const;

private:
    bool haveScenario_ = false;
    bool locked_[2] = {false, false};
    RobotSpec robot_;
    Plan plan_;
    bool haveSkin_ = false;
    Vector3d skinPointMm_ = Vector3d::Zero();
    Vector3d skinNormal_ = Vector3d::UnitZ();
};

}  // namespace vrcm
