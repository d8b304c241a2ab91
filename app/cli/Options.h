#pragma once
// A command's options as ONE declarative table: parsing, every refusal message and the
// --help text come from it, so a command states each option once (name, value, help, target)
// and never writes its own loop. Every problem is thrown as a Failure of kind BadInput whose
// message names the option; the command prints it as one line and exits 2 with nothing on
// stdout.
//
//   std::string scenario; long trials = 0; bool json = false;
//   Options o("montecarlo", "Usage: vrcm montecarlo --scenario NAME|FILE --trials N [options]",
//             "N seeded runs of one scenario ...");
//   o.text("--scenario", "S", "built-in scenario name or scenario file", scenario).required();
//   o.integer("--trials", "N", "number of runs", trials, 1, 1000000).required();
//   o.flag("--json", "print one JSON object", json);
//   if (!o.parse(args)) return 0;   // --help was printed
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/Commands.h"
#include "control/geometry/Geometry.h"
#include "control/workflow/RunTypes.h"
#include "devices/studies/Study.h"

namespace vrcm::cli {

// Throws the BadInput Failure every option problem is reported with.
[[noreturn]] void badArgs(const std::string& message);

// Strict value parsers (the whole text, or a BadInput naming `option`).
unsigned long long parseUnsigned(const std::string& option, const std::string& text);
long parseInteger(const std::string& option, const std::string& text, long lo, long hi);
double parseNumber(const std::string& option, const std::string& text);

// --strategy from the strategy registry (control/search/StrategyRegistry.h): the help text
// listing every registered strategy with its label, naming `defaultName` as the default, and
// the parser (a registered name, or a BadInput naming --strategy and the choices).
std::string strategyHelp(const std::string& defaultName);
StrategyName parseStrategy(const std::string& value);

class Options {
public:
    Options(std::string command, std::string usage, std::string about = {});

    // Each adder returns *this; required() and the others then apply to the option just added.
    Options& flag(const char* name, const char* help, bool& target);
    Options& text(const char* name, const char* value, const char* help, std::string& target);
    Options& integer(const char* name, const char* value, const char* help, long& target, long lo,
                     long hi);
    Options& seed(const char* name, const char* value, const char* help,
                  std::optional<unsigned long long>& target);
    Options& number(const char* name, const char* value, const char* help, double& target,
                    double lo, double hi, const char* rangeWords = nullptr);
    Options& number(const char* name, const char* value, const char* help,
                    std::optional<double>& target);
    // Three numbers "x,y,z" (a point or a spacing), each as parseNumber reads it.
    Options& triple(const char* name, const char* value, const char* help, std::optional<Vector3d>& target);
    // Any other option: `apply` parses the value (empty for a flag) and stores it. An option
    // of the same name added before (e.g. by controller()) is replaced; an empty help hides
    // the option from --help (e.g. one that only explains why it is refused).
    Options& custom(const char* name, const char* value, const char* help,
                    std::function<void(const std::string&)> apply);
    // The study commands' shared controller options: --workflow, --strategy, --heuristic,
    // --calibration, --param KEY=VALUE (repeatable).
    Options& controller(RunParameters& params, CalibrationMode& calibration);
    // A word that is not an option (a subcommand, a scenario name), in the order added. With
    // `choices` the word must be one of them (e.g. pivot|spin|stage): "unknown VALUE 'x' (...)",
    // so `value` is a noun such as "calibration" or "subcommand".
    Options& positional(const char* value, const char* help, std::string& target,
                        std::vector<std::string> choices = {});

    Options& required();     // the option just added must be given: "--x is required"
    Options& nonEmpty();     // its value must not be empty: "--x needs a file name"
    Options& alias(const char* shortName);  // e.g. "-o" for "--output"

    // Text printed after the option list (exit codes, notes).
    Options& footer(std::string text);

    // Parses `args`. Returns false when --help/-h was given (the help is printed on stdout);
    // throws a BadInput Failure naming the option on any problem.
    bool parse(const Args& args);
    bool given(const char* name) const;
    std::string helpText() const;

private:
    struct Option {
        std::string name, shortName, value, help;
        std::function<void(const std::string&)> apply;
        bool positional = false, required = false, nonEmpty = false, given = false;
        std::vector<std::string> choices;
    };
    Option& last();
    Option* find(const std::string& name);

    std::string command_, usage_, about_, footer_;
    std::vector<Option> options_;
    std::size_t last_ = 0;  // the option the modifiers apply to
};

}  // namespace vrcm::cli
