// libFuzzer target: the scenario reader (devices/files/ScenarioFile.h). Any input must be
// read or refused with one BadInput line; nothing else may happen (no crash, no other
// exception, no sanitizer report). A scenario that reads must export and read back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/files/ScenarioFile.h"
#include "tests/fuzz/FuzzCheck.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    vrcm::Scenario s;
    try {
        s = vrcm::parseScenario(text, "fuzz.json");
    } catch (const vrcm::Failure& f) {
        vrcm::fuzz::expectOneLineRefusal(f.error());
        return 0;
    }
    // Accepted: the writer's text reads back (every field in range, nothing lost).
    try {
        (void)vrcm::parseScenario(vrcm::scenarioToJson(s), "export");
    } catch (const vrcm::Failure& f) {
        vrcm::fuzz::fail("an accepted scenario does not read back: " + f.error().message);
    }
    vrcm::fuzz::expect(vrcm::checkScenarioRanges(s).ok(), "an accepted scenario is out of range");
    return 0;
}
