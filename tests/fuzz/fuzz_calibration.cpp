// libFuzzer target: the calibration file reader (devices/files/CalibrationFile.h). Read or
// refused with one BadInput line; a file that reads writes back to a file that reads the same.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/files/CalibrationFile.h"
#include "tests/fuzz/FuzzCheck.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const vrcm::Result<vrcm::CalibrationFile> f = vrcm::parseCalibrationFile(text, "fuzz.json");
    if (!f) {
        vrcm::fuzz::expectOneLineRefusal(f.error());
        return 0;
    }
    const vrcm::Result<vrcm::CalibrationFile> again = vrcm::parseCalibrationFile(vrcm::calibrationFileToJson(*f), "again");
    vrcm::fuzz::expect(again.ok(), "an accepted calibration does not read back: " +
                                       (again.ok() ? std::string() : again.message()));
    if (f->stage) vrcm::fuzz::expect(f->stage->matrix.allFinite(), "a non-finite stage matrix was accepted");
    if (f->axisInSensor) vrcm::fuzz::expect(f->axisInSensor->allFinite(), "a non-finite axis was accepted");
    return 0;
}
