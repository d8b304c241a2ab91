// libFuzzer target: the station's scene file reader (devices/files/SceneFile.h, parseSceneFile;
// it embeds a scenario and a calibration file, read by their own readers). Read or refused with
// one BadInput line; a scene that reads has a finite plan and camera within the documented
// ranges and writes back to a scene that reads the same.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/files/SceneFile.h"
#include "tests/fuzz/FuzzCheck.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const vrcm::Result<vrcm::StationScene> s = vrcm::parseSceneFile(text, "fuzz.vrcm-scene.json");
    if (!s) {
        vrcm::fuzz::expectOneLineRefusal(s.error());
        return 0;
    }
    vrcm::fuzz::expect(s->plan.entryMm.allFinite() && s->plan.targetMm.allFinite(),
                       "a non-finite plan was accepted");
    if (s->camera) {
        vrcm::fuzz::expect(s->camera->positionMm.allFinite() && s->camera->focalPointMm.allFinite(),
                           "a non-finite camera was accepted");
        vrcm::fuzz::expect(s->camera->viewAngleDeg > 0 && s->camera->viewAngleDeg < 180,
                           "a view angle outside (0, 180) was accepted");
    }
    const vrcm::Result<vrcm::StationScene> again =
        vrcm::parseSceneFile(vrcm::sceneFileToJson(*s), "again");
    vrcm::fuzz::expect(again.ok(), "an accepted scene does not read back");
    vrcm::fuzz::expect(again->plan.entryMm == s->plan.entryMm &&
                           again->plan.targetMm == s->plan.targetMm &&
                           again->trackerUrl == s->trackerUrl && again->robotUrl == s->robotUrl &&
                           again->workflow.parameters == s->workflow.parameters,
                       "a scene changed on the way back");
    return 0;
}
