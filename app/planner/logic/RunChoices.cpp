#include "app/planner/logic/RunChoices.h"

#include "control/search/StrategyRegistry.h"
#include "control/workflow/WorkflowPhases.h"

namespace vrcm {

std::vector<ChoiceInfo> workflowChoices() {
    std::vector<ChoiceInfo> out;
    for (WorkflowKind k : allWorkflows()) out.push_back({toString(k), workflowLabel(k), workflowHelp(k)});
    return out;
}

std::vector<ChoiceInfo> strategyChoices() {
    std::vector<ChoiceInfo> out;
    for (const StrategyInfo& s : registeredStrategies()) out.push_back({s.name, s.label, s.help});
    return out;
}

std::vector<ChoiceInfo> heuristicChoices() {
    std::vector<ChoiceInfo> out;
    for (HeuristicKind k : allHeuristics())
        out.push_back({toString(k), k == HeuristicKind::Cross ? "Cross product (sin θ)" : "Distance metric (d, d_normal)", {}});
    return out;
}

std::string unknownChoice(const std::vector<ChoiceInfo>& choices, const std::string& what, const std::string& key) {
    std::string names;
    for (const ChoiceInfo& c : choices) {
        if (c.key == key) return {};
        names += (names.empty() ? "" : ", ") + c.key;
    }
    return "unknown " + what + " '" + key + "' (" + names + ")";
}

Result<RunParameters> runParametersFor(const RunChoice& c) {
    RunParameters p;
    const auto wf = workflowFromString(c.workflow);
    const auto st = strategyFromString(c.strategy);
    const auto he = heuristicFromString(c.heuristic);
    if (!wf || !st || !he) return Error{ErrorKind::BadInput, "choose a workflow, a strategy and a heuristic"};
    p.workflow = *wf;
    p.strategy = *st;
    p.heuristic = *he;
    for (const auto& [key, value] : c.parameters)
        if (const Status s = setParameter(p, key, value); !s) return s.error();
    p.insert = c.insert;
    if (const Status s = validate(p); !s) return s.error();
    return p;
}

}  // namespace vrcm
