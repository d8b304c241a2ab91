// libFuzzer target: the plan file reader (devices/files/PlanFile.h, parsePlanFile; a
// scenario file is read for its plan too). Read or refused with one BadInput line; a plan that
// reads is finite, within the documented range, and writes back to the same plan.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/files/PlanFile.h"
#include "tests/fuzz/FuzzCheck.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const vrcm::Result<vrcm::Plan> p = vrcm::parsePlanFile(text, "fuzz.json");
    if (!p) {
        vrcm::fuzz::expectOneLineRefusal(p.error());
        return 0;
    }
    vrcm::fuzz::expect(p->entryMm.allFinite() && p->targetMm.allFinite(), "a non-finite plan was accepted");
    vrcm::fuzz::expect(p->entryMm.cwiseAbs().maxCoeff() <= 10000 && p->targetMm.cwiseAbs().maxCoeff() <= 10000,
                       "a plan beyond the documented range was accepted");
    const vrcm::Result<vrcm::Plan> again =
        vrcm::parsePlanFile(vrcm::planFileToJson(*p), "again");
    vrcm::fuzz::expect(again.ok(), "an accepted plan does not read back");
    vrcm::fuzz::expect(again->entryMm == p->entryMm && again->targetMm == p->targetMm, "a plan changed on the way back");
    return 0;
}
