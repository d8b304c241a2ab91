#pragma once
// Reading and writing scenario files (../shared/contract.md, "Scenario file"). Strict: unknown
// keys, wrong types, NaN, degenerate geometry and out-of-range starts are refused with a
// Failure (control/core/Error.h) of kind BadInput whose message names the field, e.g.
// "robot.stage.axes[2]: axes are coplanar"; a file that cannot be read is an Io Failure.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "devices/files/Scenario.h"

namespace vrcm {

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

// The tracker presets (docs/scenario-format.md): their names in table order, and the tracker
// model a preset sets (latency and dropouts at their defaults, no metal). An unknown name is a
// BadInput Failure listing the known ones.
std::vector<std::string> trackerPresetNames();
TrackerSpec trackerPreset(const std::string& name);

}  // namespace vrcm
