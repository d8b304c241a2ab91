#pragma once
// OpenIGTLink messages on a TcpConnection, coded by Debian's OpenIGTLink library (1.11,
// protocol 2). That library predates header version 2 (the extended header and key/value
// metadata PLUS uses for TransformStatus), so this layer adds exactly that framing around
// the library: the 12-byte extended header and the metadata index/body are split off or
// added here, the content itself and the CRC-64 are always the library's.
//
// Every check a hostile or broken peer needs is made before the library sees a byte:
// header version, printable type and device names, a body-size limit (no allocation of an
// absurd size), the CRC, the extended header's sizes, and each content type's exact size.
// Violations throw a Failure of kind Protocol (control/core/Error.h) with a message that names the message and the problem.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/geometry/Geometry.h"
#include "devices/igtl/IgtlSocket.h"

namespace vrcm {

using IgtlMetadata = std::map<std::string, std::string>;

constexpr std::size_t kIgtlHeaderSize = 58;
constexpr std::size_t kIgtlExtendedHeaderSize = 12;
constexpr std::uint64_t kIgtlDefaultMaxBody = 16u << 20;  // 16 MiB

// One received (or to-be-sent) message, with the header-version-2 parts separated.
struct IgtlMessage {
    std::uint16_t headerVersion = 1;
    std::string type;        // e.g. "TRANSFORM"
    std::string deviceName;  // e.g. "NeedleToTracker"
    std::uint32_t timeSec = 0;
    std::uint32_t timeFrac = 0;        // 2^-32 s units, as on the wire
    std::vector<std::uint8_t> content;  // the body without extended header and metadata
    IgtlMetadata metadata;              // header version 2 only
    std::uint32_t messageId = 0;        // header version 2 only

    double timestampS() const;  // 0 when the sender left it unset
    bool hasTimestamp() const { return timeSec != 0 || timeFrac != 0; }
    void setTimestampS(double t);
};

// Parsed 58-byte header (the library's igtl_header, byte order converted).
struct IgtlHeaderInfo {
    std::uint16_t version = 1;
    std::string type;
    std::string deviceName;
    std::uint32_t timeSec = 0;
    std::uint32_t timeFrac = 0;
    std::uint64_t bodySize = 0;
    std::uint64_t crc = 0;
};

// Validates and decodes a header. Throws a Protocol Failure (bad version, unprintable names, body
// larger than maxBody).
IgtlHeaderInfo decodeIgtlHeader(const std::uint8_t* bytes, std::uint64_t maxBody);
// Checks the CRC, splits a version-2 body into extended header, content and metadata.
IgtlMessage decodeIgtlBody(const IgtlHeaderInfo& h, std::vector<std::uint8_t> body);
// Serialises a message (header + body), computing body size and CRC with the library.
std::vector<std::uint8_t> encodeIgtl(const IgtlMessage& m);

enum class IgtlRead { Message, Idle, Closed };

// Waits up to idleTimeoutS for a message to begin; once begun, the whole message must arrive
// within messageTimeoutS. Idle: nothing arrived. Closed: the peer closed between messages.
// Throws a Protocol Failure on malformed input, a truncated message or a peer closing mid-message.
IgtlRead readIgtl(TcpConnection& c, double idleTimeoutS, double messageTimeoutS,
                  std::uint64_t maxBody, IgtlMessage& out);
void sendIgtl(TcpConnection& c, const IgtlMessage& m, double timeoutS);

// ---- typed content (the library packs and unpacks; sizes checked first) ------------------

// TRANSFORM: 12 float32, rotation column-major then translation in mm.
IgtlMessage makeTransform(const std::string& device, const Pose& childToParent);
Pose transformOf(const IgtlMessage& m);

// TDATA: named 4x4 matrices (the rotation/translation part).
struct IgtlTrackingElement {
    std::string name;
    int type = 2;  // IGTL_TDATA_TYPE_6D
    Pose pose = Pose::Identity();
    std::string problem;  // non-empty when the matrix is not a rigid transform (pose unusable)
};
IgtlMessage makeTrackingData(const std::string& device,
                             const std::vector<IgtlTrackingElement>& elements);
// Throws on a content size that is not whole elements; a bad matrix only sets `problem`.
std::vector<IgtlTrackingElement> trackingDataOf(const IgtlMessage& m);
// STT_TDATA (start streaming, resolution in ms) and STP_TDATA.
IgtlMessage makeStartTrackingData(const std::string& device, int resolutionMs,
                                  const std::string& coordinateName);
IgtlMessage makeStopTrackingData(const std::string& device);

// GET_TRANS: header-only query for one transform.
IgtlMessage makeGetTransform(const std::string& device);

// STRING: text (US-ASCII / UTF-8 encoding 3).
IgtlMessage makeString(const std::string& device, const std::string& text);
std::string stringOf(const IgtlMessage& m);

// STATUS: code (igtl STATUS_* values), sub code, error name (<= 20 chars), status text.
struct IgtlStatus {
    int code = 1;  // STATUS_OK
    std::int64_t subCode = 0;
    std::string errorName;
    std::string text;
};
IgtlMessage makeStatus(const std::string& device, const IgtlStatus& s);
IgtlStatus statusOf(const IgtlMessage& m);

// POINT: named points with colour and radius, in mm.
struct IgtlPoint {
    std::string name;
    std::string group;
    std::uint8_t rgba[4] = {255, 255, 255, 255};
    Vector3d positionMm = Vector3d::Zero();
    double radiusMm = 0.0;
    std::string owner;
};
IgtlMessage makePoints(const std::string& device, const std::vector<IgtlPoint>& points);
std::vector<IgtlPoint> pointsOf(const IgtlMessage& m);

// Metadata keys (PLUS's names) and their values.
constexpr const char* kMetaTransformStatus = "TransformStatus";
constexpr const char* kMetaTransformValid = "TransformValid";
// vrcm's own keys (other peers ignore them): the exact double-precision pose (12 numbers in
// TRANSFORM order: rotation column-major, then translation) and device time of a sample, so
// that a simulation served over the network reproduces the in-process run bit for bit; and a
// poll request's timeout on the device clock.
constexpr const char* kMetaVrcmPose = "vrcm.PoseF64";
constexpr const char* kMetaVrcmTime = "vrcm.TimeS";
constexpr const char* kMetaVrcmTimeout = "vrcm.TimeoutS";

// The 12 TRANSFORM-order numbers of a pose, and back (false unless 12 finite numbers that
// form a rotation to 1e-9).
std::vector<double> poseNumbers(const Pose& p);
bool poseFromNumbers(const std::vector<double>& v, Pose& out);

}  // namespace vrcm
