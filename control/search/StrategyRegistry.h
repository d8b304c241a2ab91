#pragma once
// The search strategies by name. Each strategy states in ONE place, its registration
// function beside its code, what the rest of the station needs to know of it: its contract
// name (also the prefix of its parameter keys), a label and one line of help for choosers,
// its parameters (key, label, unit, range, default, help), its tolerance rule and how it is
// built. Everything that lists, parses or tunes strategies asks the registry: strategyFromString
// and allStrategies, the parameter table (runParameterInfo, getParameter, setParameter,
// validate), makeStrategy, the GUI's strategy choices, the CLI's --strategy help and parsing.
//
// Built in, in this order: fixed, adaptive (control/search/CoordinateSearch.h), jacobian
// (control/search/JacobianStrategy.h). Adding one: docs/controller.md, "Adding a strategy".
// Registration and lookups may come from any thread; register before the runs that use it.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/search/SearchStrategy.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

struct StrategyInfo {
    std::string name;   // contract name, e.g. "fixed"; its parameter keys are "<name>.<member>"
    std::string label;  // for choosers, e.g. "Fixed increment (article)"
    std::string help;   // one sentence: what it does
    std::vector<ParameterInfo> parameters;
    // The convergence tolerance (deg) the workflow gives it for its verified alignment (the
    // Hybrid coarse phase uses coarseToleranceDeg instead). Empty: 0, the strategy ends by
    // its own rule.
    std::function<double(const RunParameters&)> toleranceDeg;
    // A check across its parameters: success, or BadInput with one message naming the key.
    // May be empty.
    std::function<Status(const RunParameters&)> check;
    // The strategy with the parameter values of `params` and the first phase's tolerance.
    std::function<std::unique_ptr<SearchStrategy>(const RunParameters& params, double toleranceDeg)>
        make;
};

// Adds a strategy. Refused (BadInput, naming the field) for an empty or taken name, no make,
// a parameter key that is not "<name>.<word>" or is listed twice, or a default outside its
// range.
Status registerStrategy(StrategyInfo info);
// Removes a registered strategy that is not built in (a plug-in going away, a test cleaning
// up). A strategy already built keeps working.
Status unregisterStrategy(const std::string& name);

// The registered strategies in registration order (a copy: the registry may grow meanwhile).
std::vector<StrategyInfo> registeredStrategies();
// nullptr when no strategy of that name is registered; the pointer stays valid.
const StrategyInfo* findStrategy(const std::string& name);
// "fixed, adaptive or jacobian" (lastWord "or") / "fixed | adaptive | jacobian" (lastWord "|").
std::string strategyNameList(const char* lastWord);
// The tolerance rule of params.strategy (0 for an unknown strategy or no rule).
double strategyToleranceDeg(const RunParameters& params);

// A strategy's parameter structure P bound to its parameter table: one row per member, the
// default from P{}. infos() gives the registration's parameters, read() the values of a run.
//   const ParameterBinding<FixedParameters> b = ParameterBinding<FixedParameters>("fixed")
//       .real(&FixedParameters::incrementDeg, "incrementDeg", "Fixed increment", "deg", 0.01, 20, "...");
template <class P>
class ParameterBinding {
public:
    explicit ParameterBinding(std::string strategy) : prefix_(std::move(strategy) + ".") {}

    ParameterBinding& real(double P::*member, const char* key, const char* label, const char* unit,
                           double lo, double hi, const char* help) {
        rows_.push_back({ParameterInfo{prefix_ + key, label, unit, lo, hi, P{}.*member, false, help},
                         member, nullptr});
        return *this;
    }
    ParameterBinding& integer(int P::*member, const char* key, const char* label, const char* unit,
                              double lo, double hi, const char* help) {
        rows_.push_back({ParameterInfo{prefix_ + key, label, unit, lo, hi,
                                       static_cast<double>(P{}.*member), true, help},
                         nullptr, member});
        return *this;
    }

    std::vector<ParameterInfo> infos() const {
        std::vector<ParameterInfo> v;
        for (const Row& r : rows_) v.push_back(r.info);
        return v;
    }
    // Each member from getParameter (the value set in params, else the registered default).
    P read(const RunParameters& params) const {
        P p;
        for (const Row& r : rows_) {
            const double v = getParameter(params, r.info.key).value_or(r.info.defaultValue);
            if (r.real) p.*(r.real) = v;
            if (r.integer) p.*(r.integer) = static_cast<int>(v);
        }
        return p;
    }

private:
    struct Row {
        ParameterInfo info;
        double P::*real;
        int P::*integer;
    };
    std::string prefix_;
    std::vector<Row> rows_;
};

}  // namespace vrcm
