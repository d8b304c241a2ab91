#include "control/search/StrategyRegistry.h"

#include <cctype>
#include <deque>
#include <mutex>
#include <set>

#include "control/core/Text.h"
#include "control/search/CoordinateSearch.h"
#include "control/search/JacobianStrategy.h"

namespace vrcm {

namespace {

// The built-in strategies, in display order: a new built-in strategy adds its line here.
std::vector<StrategyInfo> builtinStrategies() {
    return {fixedStrategyInfo(), adaptiveStrategyInfo(), jacobianStrategyInfo()};
}

struct Entry {
    StrategyInfo info;
    bool builtin = false;
    bool active = true;
};

// Entries are never erased (an unregistered one is only marked), so a pointer handed out by
// findStrategy stays valid.
struct Registry {
    std::mutex mutex;
    std::deque<Entry> entries;
    std::vector<std::string> reservedPrefixes;
};

Status check(const StrategyInfo& s, const std::deque<Entry>& entries,
             const std::vector<std::string>& reserved) {
    if (s.name.empty()) return Status::badInput("strategy: the name is empty");
    for (char c : s.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
            return Status::badInput("strategy '" + s.name +
                                    "': a name has letters, digits, '-' and '_' only");
    for (const Entry& e : entries)
        if (e.active && e.info.name == s.name)
            return Status::badInput("strategy '" + s.name + "': already registered");
    for (const std::string& r : reserved)
        if (r == s.name)
            return Status::badInput("strategy '" + s.name + "': the name is taken by the '" + r +
                                    ".' parameters");
    if (!s.make) return Status::badInput("strategy '" + s.name + "': no make function");
    std::set<std::string> keys;
    for (const ParameterInfo& p : s.parameters) {
        const std::string prefix = s.name + ".";
        if (p.key.compare(0, prefix.size(), prefix) != 0 || p.key.size() == prefix.size() ||
            p.key.find('.', prefix.size()) != std::string::npos)
            return Status::badInput("strategy '" + s.name + "': parameter key '" + p.key +
                                    "' is not " + prefix + "NAME");
        if (!keys.insert(p.key).second)
            return Status::badInput("strategy '" + s.name + "': parameter '" + p.key +
                                    "' is listed twice");
        if (!(p.minValue <= p.defaultValue && p.defaultValue <= p.maxValue))
            return Status::badInput("strategy '" + s.name + "': the default of '" + p.key + "' (" +
                                    shortest(p.defaultValue) + ") is outside [" +
                                    shortest(p.minValue) + ", " + shortest(p.maxValue) + "]");
    }
    return {};
}

Registry& registry() {
    static Registry* r = [] {
        auto* reg = new Registry;
        reg->reservedPrefixes = {"sensing"};
        for (StrategyInfo& s : builtinStrategies()) {
            check(s, reg->entries, reg->reservedPrefixes).orThrow();
            reg->entries.push_back({std::move(s), true, true});
        }
        return reg;
    }();
    return *r;
}

}  // namespace

Status registerStrategy(StrategyInfo info) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const Status ok = check(info, r.entries, r.reservedPrefixes);
    if (!ok) return ok;
    r.entries.push_back({std::move(info), false, true});
    return {};
}

Status unregisterStrategy(const std::string& name) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (Entry& e : r.entries) {
        if (!e.active || e.info.name != name) continue;
        if (e.builtin) return Status::badInput("strategy '" + name + "': built in, cannot be removed");
        e.active = false;
        return {};
    }
    return Status::badInput("strategy '" + name + "': not registered");
}

std::vector<StrategyInfo> registeredStrategies() {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<StrategyInfo> v;
    for (const Entry& e : r.entries)
        if (e.active) v.push_back(e.info);
    return v;
}

const StrategyInfo* findStrategy(const std::string& name) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const Entry& e : r.entries)
        if (e.active && e.info.name == name) return &e.info;
    return nullptr;
}

std::string strategyNameList(const char* lastWord) {
    const std::vector<StrategyInfo> all = registeredStrategies();
    const std::string last = lastWord ? lastWord : "or";
    std::string s;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (i > 0) s += i + 1 == all.size() ? " " + last + " " : (last == "|" ? " | " : ", ");
        s += all[i].name;
    }
    return s;
}

double strategyToleranceDeg(const RunParameters& params) {
    const StrategyInfo* s = findStrategy(params.strategy.str());
    return s && s->toleranceDeg ? s->toleranceDeg(params) : 0.0;
}

std::unique_ptr<SearchStrategy> makeStrategy(const RunParameters& params, double toleranceDeg) {
    const StrategyInfo* s = findStrategy(params.strategy.str());
    if (!s) throw Failure(ErrorKind::BadInput, "strategy: '" + params.strategy.str() +
                                                   "' is not " + strategyNameList("or"));
    return s->make(params, toleranceDeg);
}

}  // namespace vrcm
