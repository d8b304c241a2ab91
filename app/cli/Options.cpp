#include "app/cli/Options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "control/core/Error.h"
#include "control/core/Text.h"
#include "control/search/StrategyRegistry.h"

namespace vrcm::cli {

void badArgs(const std::string& message) { throw Failure(ErrorKind::BadInput, message); }

unsigned long long parseUnsigned(const std::string& option, const std::string& text) {
    if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
        badArgs(option + " needs a non-negative integer, not '" + text + "'");
    return std::strtoull(text.c_str(), nullptr, 10);
}

long parseInteger(const std::string& option, const std::string& text, long lo, long hi) {
    const std::string digits = !text.empty() && text[0] == '-' ? text.substr(1) : text;
    if (digits.empty() || digits.size() > 12 || digits.find_first_not_of("0123456789") != std::string::npos)
        badArgs(option + " needs an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                ", not '" + text + "'");
    const long v = std::strtol(text.c_str(), nullptr, 10);
    if (v < lo || v > hi)
        badArgs(option + " needs an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                ", not " + text);
    return v;
}

double parseNumber(const std::string& option, const std::string& text) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v))
        badArgs(option + " needs a finite number, not '" + text + "'");
    return v;
}

namespace {

std::string joinChoices(const std::vector<std::string>& c, const char* lastWord) {
    std::string s;
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (i) s += i + 1 == c.size() ? std::string(" ") + lastWord + " " : ", ";
        s += c[i];
    }
    return s;
}

template <class T>
std::vector<std::string> namesOf(const std::vector<T>& values) {
    std::vector<std::string> n;
    for (const T& v : values) n.push_back(toString(v));
    return n;
}

}  // namespace

Options::Options(std::string command, std::string usage, std::string about)
    : command_(std::move(command)), usage_(std::move(usage)), about_(std::move(about)) {
    custom("--help", "", "this text", [](const std::string&) {});
    alias("-h");
}

Options::Option& Options::last() { return options_[last_]; }

Options::Option* Options::find(const std::string& name) {
    for (Option& o : options_)
        if (!o.positional && (o.name == name || (!o.shortName.empty() && o.shortName == name))) return &o;
    return nullptr;
}

Options& Options::custom(const char* name, const char* value, const char* help,
                         std::function<void(const std::string&)> apply) {
    Option o;
    o.name = name;
    o.value = value ? value : "";
    o.help = help ? help : "";
    o.apply = std::move(apply);
    for (Option& existing : options_) {
        if (!existing.positional && existing.name == o.name) {  // a command's own variant
            existing = std::move(o);
            last_ = static_cast<std::size_t>(&existing - options_.data());
            return *this;
        }
    }
    options_.push_back(std::move(o));
    last_ = options_.size() - 1;
    return *this;
}

Options& Options::flag(const char* name, const char* help, bool& target) {
    return custom(name, "", help, [&target](const std::string&) { target = true; });
}

Options& Options::text(const char* name, const char* value, const char* help, std::string& target) {
    return custom(name, value, help, [&target](const std::string& v) { target = v; });
}

Options& Options::integer(const char* name, const char* value, const char* help, long& target, long lo,
                          long hi) {
    const std::string n = name;
    return custom(name, value, help, [&target, n, lo, hi](const std::string& v) { target = parseInteger(n, v, lo, hi); });
}

Options& Options::seed(const char* name, const char* value, const char* help,
                       std::optional<unsigned long long>& target) {
    const std::string n = name;
    return custom(name, value, help, [&target, n](const std::string& v) { target = parseUnsigned(n, v); });
}

Options& Options::number(const char* name, const char* value, const char* help, double& target, double lo,
                         double hi, const char* rangeWords) {
    const std::string n = name;
    const std::string words = rangeWords ? rangeWords : "";
    return custom(name, value, help, [&target, n, lo, hi, words](const std::string& v) {
        const double x = parseNumber(n, v);
        if (x < lo || x > hi)
            badArgs(n + ": must be within [" + shortest(lo) + ", " + shortest(hi) + "]" +
                    (words.empty() ? "" : " " + words));
        target = x;
    });
}

Options& Options::number(const char* name, const char* value, const char* help, std::optional<double>& target) {
    const std::string n = name;
    return custom(name, value, help, [&target, n](const std::string& v) { target = parseNumber(n, v); });
}

Options& Options::triple(const char* name, const char* value, const char* help, std::optional<Vector3d>& target) {
    const std::string n = name;
    return custom(name, value, help, [&target, n](const std::string& v) {
        Vector3d p;
        std::size_t start = 0;
        for (int k = 0; k < 3; ++k) {
            const std::size_t comma = v.find(',', start);
            if ((k < 2) != (comma != std::string::npos)) badArgs(n + ": expected three numbers x,y,z, got '" + v + "'");
            p[k] = parseNumber(n, v.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
            start = comma + 1;
        }
        target = p;
    });
}

Options& Options::positional(const char* value, const char* help, std::string& target,
                             std::vector<std::string> choices) {
    Option o;
    o.value = value;
    o.help = help ? help : "";
    o.positional = true;
    o.choices = std::move(choices);
    o.apply = [&target](const std::string& v) { target = v; };
    options_.push_back(std::move(o));
    last_ = options_.size() - 1;
    return *this;
}

std::string strategyHelp(const std::string& defaultName) {
    std::string s = strategyNameList("|") + " (default " + defaultName + "):";
    for (const StrategyInfo& i : registeredStrategies()) {
        std::string name = i.name;
        name.resize(std::max<std::size_t>(name.size() + 1, 10), ' ');
        s += "\n  " + name + i.label;
    }
    return s;
}

StrategyName parseStrategy(const std::string& value) {
    const std::optional<StrategyName> s = strategyFromString(value);
    if (!s) badArgs("--strategy: '" + value + "' is not " + strategyNameList("or"));
    return *s;
}

Options& Options::controller(RunParameters& p, CalibrationMode& calibration) {
    custom("--workflow", "W", "align-move | virtual-rcm | hybrid (default hybrid)", [&p](const std::string& v) {
        const auto w = workflowFromString(v);
        if (!w) badArgs("--workflow: '" + v + "' is not " + joinChoices(namesOf(allWorkflows()), "or"));
        p.workflow = *w;
    });
    custom("--strategy", "S", strategyHelp(RunParameters{}.strategy.str()).c_str(),
           [&p](const std::string& v) { p.strategy = parseStrategy(v); });
    custom("--heuristic", "H", "cross | distance (default cross; align-move needs cross)", [&p](const std::string& v) {
        const auto h = heuristicFromString(v);
        if (!h) badArgs("--heuristic: '" + v + "' is not " + joinChoices(namesOf(allHeuristics()), "or"));
        p.heuristic = *h;
    });
    custom("--calibration", "C",
           "simulate (default: pivot, spin and stage calibration in the\n"
           "simulated world first) | ideal (true tool and stage matrix)",
           [&calibration](const std::string& v) {
               const auto c = calibrationFromString(v);
               if (!c) badArgs("--calibration: '" + v + "' is not simulate or ideal");
               calibration = *c;
           });
    custom("--param", "KEY=VALUE",
           "set a controller parameter (repeatable), e.g.\n"
           "--param sensing.finalSamples=500 --param fixed.incrementDeg=1;\n"
           "keys, ranges and defaults: docs/controller.md",
           [&p](const std::string& v) {
               const std::size_t eq = v.find('=');
               if (eq == std::string::npos || eq == 0) badArgs("--param: expected KEY=VALUE, got '" + v + "'");
               const std::string key = v.substr(0, eq);
               const double value = parseNumber("--param " + key, v.substr(eq + 1));
               if (const Status s = setParameter(p, key, value); !s)
                   badArgs("--param " + s.message());
           });
    return *this;
}

Options& Options::required() {
    last().required = true;
    return *this;
}

Options& Options::nonEmpty() {
    last().nonEmpty = true;
    return *this;
}

Options& Options::alias(const char* shortName) {
    last().shortName = shortName;
    return *this;
}

Options& Options::footer(std::string text) {
    footer_ = std::move(text);
    return *this;
}

bool Options::given(const char* name) const {
    for (const Option& o : options_)
        if ((o.positional ? o.value : o.name) == name) return o.given;
    return false;
}

bool Options::parse(const Args& args) {
    std::size_t nextPositional = 0;
    std::vector<Option*> positionals;
    for (Option& o : options_)
        if (o.positional) positionals.push_back(&o);
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--help" || a == "-h" || (i == 0 && a == "help" && !positionals.empty())) {
            std::fputs(helpText().c_str(), stdout);
            return false;
        }
        if (a.rfind("-", 0) != 0 || a == "-") {
            if (nextPositional >= positionals.size()) badArgs("unexpected argument '" + a + "'");
            Option& p = *positionals[nextPositional++];
            if (!p.choices.empty()) {
                bool known = false;
                for (const std::string& c : p.choices) known = known || c == a;
                if (!known) {
                    std::string list;
                    for (const std::string& c : p.choices) list += (list.empty() ? "" : ", ") + c;
                    badArgs("unknown " + p.value + " '" + a + "' (" + list + ")");
                }
            }
            p.given = true;
            p.apply(a);
            continue;
        }
        Option* o = find(a);
        if (!o) badArgs("unknown option '" + a + "' (see 'vrcm " + command_ + " --help')");
        std::string value;
        if (!o->value.empty()) {
            if (i + 1 >= args.size()) badArgs(o->name + " needs a value");
            value = args[++i];
            if (o->nonEmpty && value.empty()) badArgs(o->name + " needs a file name");
        }
        o->given = true;
        o->apply(value);
    }
    for (const Option& o : options_)
        if (o.required && !o.given) badArgs((o.positional ? o.value : o.name) + " is required");
    return true;
}

std::string Options::helpText() const {
    std::string s = usage_ + "\n";
    if (!about_.empty()) s += "\n" + about_ + "\n";
    auto entry = [&s](const std::string& left, const std::string& help) {
        const std::size_t col = 21;
        std::string line = "  " + left;
        std::size_t start = 0;
        bool first = true;
        do {
            const std::size_t nl = help.find('\n', start);
            const std::string part = help.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
            if (first) {
                if (line.size() + 1 > col) {
                    s += line + "\n";
                    line.clear();
                }
                line.resize(col, ' ');
                s += line + part + "\n";
                first = false;
            } else {
                s += std::string(col, ' ') + part + "\n";
            }
            start = nl == std::string::npos ? std::string::npos : nl + 1;
        } while (start != std::string::npos);
    };
    bool anyPositional = false;
    for (const Option& o : options_)
        if (o.positional && !o.help.empty()) anyPositional = true;
    if (anyPositional) {
        s += "\n";
        for (const Option& o : options_) {
            if (!o.positional || o.help.empty()) continue;
            std::size_t start = 0;
            while (start != std::string::npos) {  // a positional's help is its own block
                const std::size_t nl = o.help.find('\n', start);
                s += "  " + o.help.substr(start, nl == std::string::npos ? std::string::npos : nl - start) + "\n";
                start = nl == std::string::npos ? std::string::npos : nl + 1;
            }
        }
    }
    s += "\nOptions:\n";
    for (const Option& o : options_) {
        if (o.positional || o.name == "--help" || o.help.empty()) continue;  // hidden
        std::string left = o.name;
        if (!o.shortName.empty()) left = o.shortName + ", " + left;
        if (!o.value.empty()) left += " " + o.value;
        entry(left, o.help + (o.required ? " (required)" : ""));
    }
    if (!footer_.empty()) s += "\n" + footer_ + (footer_.back() == '\n' ? "" : "\n");
    return s;
}

}  // namespace vrcm::cli
