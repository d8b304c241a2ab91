#pragma once
// What a run is asked to be: the workflow, the search strategy and the heuristic by their
// contract names, the parameters the user changed, and the two insertion switches; and the
// choices as the Workflow panel offers them (key, label, tooltip), from control/'s tables
// (the strategies from the strategy registry, control/search/StrategyRegistry.h; the
// workflows' labels and help from control/workflow/WorkflowPhases.h).
// Plain C++.
#include <map>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

struct RunChoice {
    std::string workflow = "hybrid";
    std::string strategy = "jacobian";
    std::string heuristic = "cross";
    std::map<std::string, double> parameters;  // dotted key -> value; absent keys keep defaults
    bool insert = true;                        // insert after alignment
    bool confirmInsertion = true;              // ask the operator before the first insertion
};

// The run parameters a choice names: an error naming the unknown choice or the parameter
// (key, range), or the combination validate() refuses.
Result<RunParameters> runParametersFor(const RunChoice& choice);

struct ChoiceInfo {
    std::string key;      // contract name, e.g. "hybrid"
    std::string label;    // e.g. "Hybrid"
    std::string tooltip;
};
std::vector<ChoiceInfo> workflowChoices();
std::vector<ChoiceInfo> strategyChoices();
std::vector<ChoiceInfo> heuristicChoices();

// "" when `key` is one of `choices`, else "unknown <what> 'key' (a, b, c)".
std::string unknownChoice(const std::vector<ChoiceInfo>& choices, const std::string& what, const std::string& key);

}  // namespace vrcm
