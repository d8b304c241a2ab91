#pragma once
// The plan file (JSON), as the planner loads and saves a plan (File: Load / Save plan):
//   {"entry_mm": [x, y, z], "target_mm": [x, y, z]}
// entry and target in the tracker frame, mm, and no other key: a key that is not one of them is
// refused naming it ("plan.json: tagret_mm: unknown key (expected entry_mm, target_mm)"), as
// the scenario and calibration files refuse theirs. A scenario file (docs/scenario-format.md)
// is read whole, as a scenario (its refusals name the field), for its "plan". A text that holds
// no plan is refused with one message naming the file ("plan.json: expected entry_mm and
// target_mm, three numbers each"); whether the plan is usable (entry apart from the target,
// within the robot's reach) is the planner's to check. Nothing is returned but a whole plan.
#include <string>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

// `origin` (a file name) prefixes the message. BadInput for content.
Result<Plan> parsePlanFile(const std::string& jsonText, const std::string& origin = "plan");
// Io when the file cannot be read (the message names the path).
Result<Plan> loadPlanFile(const std::string& path);
std::string planFileToJson(const Plan& plan);
// Written whole or not at all (devices/files/AtomicFile.h).
Status savePlanFile(const std::string& path, const Plan& plan);

}  // namespace vrcm
