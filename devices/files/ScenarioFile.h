#pragma once
// Reading and writing scenario files (../shared/contract.md, "Scenario file"). Strict: unknown
// keys, wrong types, NaN, degenerate geometry and out-of-range starts are refused with a
// ScenarioError whose message names the field, e.g. "robot.stage.axes[2]: axes are coplanar".
#include <stdexcept>
#include <string>
#include <vector>

#include "devices/files/Scenario.h"

namespace vrcm {

class ScenarioError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Parses scenario JSON text. `origin` (a file name) prefixes messages.
Scenario parseScenario(const std::string& jsonText, const std::string& origin = "scenario");
// Loads a built-in scenario by name (resources/scenarios/NAME.json) or a file by path.
Scenario loadScenario(const std::string& nameOrPath);
// Serialises every field (defaults included) so the file can be edited and read back.
std::string scenarioToJson(const Scenario& s);
// A scenario's identity as a simulator reports it (vrcm-sim-server's HELLO, SimulatorInfo):
// FNV-1a 64 of scenarioToJson's text, 16 hex digits.
std::string scenarioHash(const std::string& scenarioJson);
// Names of the built-in scenarios.
std::vector<std::string> builtinScenarioNames();

}  // namespace vrcm
