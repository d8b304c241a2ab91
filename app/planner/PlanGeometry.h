#pragma once
// What the station works out from the robot's description (the scenario's RobotSpec, the
// contract's kinematics) for planning and display; none of it is given to the controller:
//   - the rotation-stage angles that point the needle along a plan (the heuristic's two
//     right-way minima) and the stage position that then puts the tip on the entry;
//   - whether a plan is within reach: some alignment inside the rotation limits whose stage
//     position is inside the stage limits, and the depth inside the insertion range;
//   - the heuristic sampled over the alpha-beta grid (the heat map), from the true kinematics
//     (computed by control/heuristic/HeuristicMap, as `vrcm landscape` does).
// Units: mm and degrees; points in the tracker frame.
#include <string>
#include <vector>

#include "control/heuristic/HeuristicMap.h"
#include "control/workflow/RunTypes.h"
#include "devices/GroundTruth.h"
#include "devices/files/Scenario.h"

namespace vrcm {

struct AlignmentSolution {
    double alphaDeg = 0.0;          // true rotation-stage angles, in (-180, 180]
    double betaDeg = 0.0;
    Vector3d stageMm = Vector3d::Zero();  // stage coordinates putting the tip on the entry
    bool withinRotationLimits = false;
    bool withinStageLimits = false;
};

// The (up to two) angle pairs with R_base R_arm Rx(alpha) Ry(beta) u = plan direction, u the
// needle axis in the RCM frame, each with the stage position that puts the tip (depth 0) on
// the entry. Empty when no rotation about x then y can do it.
std::vector<AlignmentSolution> alignmentSolutions(const RobotSpec& robot, const Plan& plan);

// "" when the plan is within reach, else a sentence saying what is out of reach and by how
// much: the insertion range (a path longer than it, named as too deep or too far to the side
// by the path's parts along and across the needle's axis with the rotation stage at zero,
// plus the rotation limits when those are exceeded too), the rotation stage's limits, or the
// stage axis.
std::string planReachProblem(const RobotSpec& robot, const Plan& plan);

// The search space of the planner's heat map: the heuristic over the rotation stage's whole
// range (its limits), from the true kinematics, with the tip held on the entry (the Virtual
// RCM condition; control/heuristic/HeuristicMap.h, TipHeld::AtEntry): cross = sin of the
// angle between needle and path, distance = d_normal, the target's distance from the needle
// line through the entry; the minima are the alignment solutions. About one sample per
// degree, at most `maxSamples` per axis, at least 2.
HeuristicMap heuristicMap(const RobotSpec& robot, const Plan& plan, HeuristicKind kind, int maxSamples = 181);

}  // namespace vrcm
