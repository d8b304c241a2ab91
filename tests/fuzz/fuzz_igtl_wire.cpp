// libFuzzer target: OpenIGTLink framing and content decoding (devices/igtl/IgtlWire.h): the
// 58-byte header, the version-2 extended header and metadata, and every content type vrcm
// reads (TRANSFORM, TDATA, STRING, STATUS, POINT; vrcm's exact-pose metadata). Input: one flag
// byte, then a header and a body. With flag bit 0 set the body size and CRC in the header are
// made to match the body, so the fuzzer reaches what lies behind the CRC check. Everything a
// peer can send must decode or be refused with one Protocol line; what decodes re-encodes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <igtl_util.h>

#include "control/core/Text.h"
#include "devices/igtl/IgtlRobotProtocol.h"
#include "devices/igtl/IgtlWire.h"
#include "tests/fuzz/FuzzCheck.h"

using namespace vrcm;

namespace {

void putBigEndian(std::uint8_t* p, std::uint64_t v) {
    for (int i = 7; i >= 0; --i) {
        p[i] = static_cast<std::uint8_t>(v & 0xff);
        v >>= 8;
    }
}

void decodeContent(const IgtlMessage& m) {
    if (m.type == "TRANSFORM") (void)transformOf(m);
    if (m.type == "TDATA") (void)trackingDataOf(m);
    if (m.type == "STRING") (void)stringOf(m);
    if (m.type == "STATUS") {
        const IgtlStatus s = statusOf(m);
        try {
            (void)robotproto::decodeReply(s);
        } catch (const Failure& f) {
            fuzz::expectOneLineRefusal(f.error());
        }
    }
    if (m.type == "POINT") (void)pointsOf(m);
    if (const auto it = m.metadata.find(kMetaVrcmPose); it != m.metadata.end()) {
        std::vector<double> v;
        Pose p;
        if (parseNumbers(it->second, v) && poseFromNumbers(v, p)) fuzz::expect(p.matrix().allFinite(), "non-finite pose");
    }
    if (const auto it = m.metadata.find(kMetaVrcmTime); it != m.metadata.end()) {
        double t = 0;
        (void)parseNumber(it->second, t);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1 + kIgtlHeaderSize) return 0;
    const bool fixFraming = data[0] & 1;
    std::vector<std::uint8_t> header(data + 1, data + 1 + kIgtlHeaderSize);
    std::vector<std::uint8_t> body(data + 1 + kIgtlHeaderSize, data + size);
    if (fixFraming) {
        putBigEndian(header.data() + 42, body.size());
        std::uint64_t crc = crc64(nullptr, 0, 0ULL);
        if (!body.empty()) crc = crc64(body.data(), body.size(), crc);
        putBigEndian(header.data() + 50, crc);
    }
    IgtlMessage m;
    try {
        const IgtlHeaderInfo h = decodeIgtlHeader(header.data(), 1u << 20);
        if (h.bodySize > body.size()) return 0;  // a truncated message: readIgtl's to refuse
        body.resize(static_cast<std::size_t>(h.bodySize));
        m = decodeIgtlBody(h, body);
        decodeContent(m);
    } catch (const Failure& f) {
        fuzz::expectOneLineRefusal(f.error());
        return 0;
    }
    // What decoded encodes again (a server echoes and forwards such messages).
    try {
        (void)encodeIgtl(m);
    } catch (const Failure& f) {
        fuzz::expectOneLineRefusal(f.error());
    }
    return 0;
}
