#include "devices/igtl/IgtlWire.h"

#include <igtlMessageHeader.h>
#include <igtlPointMessage.h>
#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtlTrackingDataMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>
#include <igtl_point.h>
#include <igtl_string.h>
#include <igtl_tdata.h>
#include <igtl_transform.h>
#include <igtl_util.h>

#include <Eigen/SVD>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "control/core/Text.h"

namespace vrcm {

namespace {

constexpr std::size_t kStatusHeaderSize = 30;  // code u16, subcode i64, error name char[20]

std::string quoted(const IgtlMessage& m) { return m.type + " '" + m.deviceName + "'"; }

// A fixed-size name field: printable ASCII, then NUL padding only.
std::string nameField(const char* p, std::size_t n, const char* what, bool mustBeNonEmpty) {
    std::size_t len = 0;
    while (len < n && p[len] != '\0') ++len;
    for (std::size_t i = 0; i < len; ++i) {
        const unsigned char c = static_cast<unsigned char>(p[i]);
        if (c < 0x20 || c > 0x7e) {
            throw Failure(ErrorKind::Protocol, std::string("malformed OpenIGTLink header: ") + what +
                            " contains a non-printable byte");
        }
    }
    for (std::size_t i = len; i < n; ++i) {
        if (p[i] != '\0') {
            throw Failure(ErrorKind::Protocol, std::string("malformed OpenIGTLink header: ") + what +
                            " has bytes after its terminating NUL");
        }
    }
    if (mustBeNonEmpty && len == 0) {
        throw Failure(ErrorKind::Protocol, std::string("malformed OpenIGTLink header: empty ") + what);
    }
    return std::string(p, len);
}

std::string boundedString(const char* p, std::size_t n) {
    std::size_t len = 0;
    while (len < n && p[len] != '\0') ++len;
    return std::string(p, len);
}

std::uint64_t crcOf(const std::uint8_t* data, std::size_t n) {
    std::uint64_t crc = crc64(nullptr, 0, 0ULL);
    if (n > 0) crc = crc64(const_cast<unsigned char*>(data), n, crc);
    return crc;
}

void putU16(std::vector<std::uint8_t>& v, std::uint16_t x) {
    v.push_back(static_cast<std::uint8_t>(x >> 8));
    v.push_back(static_cast<std::uint8_t>(x & 0xff));
}
void putU32(std::vector<std::uint8_t>& v, std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>((x >> s) & 0xff));
}
std::uint16_t getU16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
std::uint32_t getU32(const std::uint8_t* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
           std::uint32_t(p[3]);
}

// Content packed by a library message class (header-version-1 body).
std::vector<std::uint8_t> packedContent(igtl::MessageBase* msg) {
    msg->Pack();
    const auto* body = static_cast<const std::uint8_t*>(msg->GetPackBodyPointer());
    return std::vector<std::uint8_t>(body, body + msg->GetPackBodySize());
}

IgtlMessage withContent(const char* type, const std::string& device,
                        std::vector<std::uint8_t> content) {
    if (device.size() > 20) {
        throw Failure(ErrorKind::Protocol, "device name '" + device + "' is longer than 20 characters");
    }
    IgtlMessage m;
    m.type = type;
    m.deviceName = device;
    m.content = std::move(content);
    return m;
}

void requireType(const IgtlMessage& m, const char* type) {
    if (m.type != type) throw Failure(ErrorKind::Protocol, "expected a " + std::string(type) + ", got " + quoted(m));
}

// Converts 12 wire floats (rotation column-major, then translation) into a rigid pose.
// Float rounding is removed by projecting onto the nearest rotation; a matrix that is not a
// rotation within float tolerance (or not finite) is refused.
Pose poseFromFloats(const igtl_float32 f[12], const std::string& what) {
    for (int i = 0; i < 12; ++i) {
        if (!std::isfinite(f[i])) throw Failure(ErrorKind::Protocol, what + ": non-finite matrix element");
    }
    Matrix3d r;
    for (int c = 0; c < 3; ++c)
        for (int row = 0; row < 3; ++row) r(row, c) = f[c * 3 + row];
    const Matrix3d gram = r.transpose() * r - Matrix3d::Identity();
    if (gram.cwiseAbs().maxCoeff() > 1e-3 || r.determinant() < 0.0) {
        throw Failure(ErrorKind::Protocol, what + ": the rotation part is not a rotation matrix");
    }
    Eigen::JacobiSVD<Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Matrix3d proper = svd.matrixU() * svd.matrixV().transpose();
    return makePose(proper, Vector3d(f[9], f[10], f[11]));
}

void poseToMatrix(const Pose& p, igtl::Matrix4x4& m) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[r][c] = (r == c) ? 1.0f : 0.0f;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m[r][c] = static_cast<float>(p.linear()(r, c));
        m[r][3] = static_cast<float>(p.translation()(r));
    }
}

}  // namespace

// ---- IgtlMessage --------------------------------------------------------------------------

double IgtlMessage::timestampS() const {
    return static_cast<double>(timeSec) + static_cast<double>(timeFrac) / 4294967296.0;
}

void IgtlMessage::setTimestampS(double t) {
    if (!(t >= 0.0) || !std::isfinite(t) || t >= 4294967296.0) {
        timeSec = 0;
        timeFrac = 0;
        return;
    }
    double whole = std::floor(t);
    double frac = std::round((t - whole) * 4294967296.0);
    if (frac >= 4294967296.0) {
        whole += 1.0;
        frac = 0.0;
    }
    timeSec = static_cast<std::uint32_t>(whole);
    timeFrac = static_cast<std::uint32_t>(frac);
}

// ---- framing ------------------------------------------------------------------------------

IgtlHeaderInfo decodeIgtlHeader(const std::uint8_t* bytes, std::uint64_t maxBody) {
    igtl_header h;
    std::memcpy(&h, bytes, kIgtlHeaderSize);
    igtl_header_convert_byte_order(&h);
    IgtlHeaderInfo info;
    info.version = h.version;
    if (h.version != 1 && h.version != 2) {
        throw Failure(ErrorKind::Protocol, "malformed OpenIGTLink header: unsupported header version " +
                        std::to_string(h.version) + " (1 or 2 expected)");
    }
    info.type = nameField(h.name, IGTL_HEADER_TYPE_SIZE, "message type", true);
    // The device name is the sender's label, compared, never parsed: any bytes up to the first
    // NUL (a peer may use UTF-8, or leave bytes after the NUL), so that another tool's name
    // never closes a link on which this client only skips that tool's messages.
    {
        std::size_t len = 0;
        while (len < IGTL_HEADER_NAME_SIZE && h.device_name[len] != '\0') ++len;
        info.deviceName.assign(h.device_name, len);
    }
    info.timeSec = static_cast<std::uint32_t>(h.timestamp >> 32);
    info.timeFrac = static_cast<std::uint32_t>(h.timestamp & 0xffffffffULL);
    info.bodySize = h.body_size;
    info.crc = h.crc;
    if (info.bodySize > maxBody) {
        throw Failure(ErrorKind::Protocol, info.type + " '" + info.deviceName + "': body size " +
                        std::to_string(info.bodySize) + " bytes exceeds the limit of " +
                        std::to_string(maxBody) + " bytes");
    }
    return info;
}

IgtlMessage decodeIgtlBody(const IgtlHeaderInfo& h, std::vector<std::uint8_t> body) {
    IgtlMessage m;
    m.headerVersion = h.version;
    m.type = h.type;
    m.deviceName = h.deviceName;
    m.timeSec = h.timeSec;
    m.timeFrac = h.timeFrac;
    if (crcOf(body.data(), body.size()) != h.crc) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": CRC mismatch (the body is corrupt)");
    }
    if (h.version == 1) {
        m.content = std::move(body);
        return m;
    }
    // Header version 2: extended header, content, metadata header, metadata.
    const std::size_t n = body.size();
    if (n < kIgtlExtendedHeaderSize) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": body too short for the version-2 extended header");
    }
    const std::uint8_t* b = body.data();
    const std::size_t extSize = getU16(b);
    const std::size_t mdHeaderSize = getU16(b + 2);
    const std::size_t mdSize = getU32(b + 4);
    m.messageId = getU32(b + 8);
    if (extSize < kIgtlExtendedHeaderSize || extSize > n) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": extended header size " + std::to_string(extSize) +
                        " is invalid");
    }
    if (mdHeaderSize + mdSize > n - extSize) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata sizes exceed the body");
    }
    const std::size_t contentSize = n - extSize - mdHeaderSize - mdSize;
    m.content.assign(b + extSize, b + extSize + contentSize);
    if (mdHeaderSize == 0) {
        if (mdSize != 0) throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata without a metadata header");
        return m;
    }
    const std::uint8_t* mh = b + extSize + contentSize;
    if (mdHeaderSize < 2) throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata header too short");
    const std::size_t count = getU16(mh);
    if (2 + 8 * count != mdHeaderSize) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata index count " + std::to_string(count) +
                        " does not match the metadata header size");
    }
    const std::uint8_t* md = mh + mdHeaderSize;
    std::size_t used = 0;
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint8_t* e = mh + 2 + 8 * i;
        const std::size_t keySize = getU16(e);
        const std::size_t valueSize = getU32(e + 4);
        if (keySize + valueSize > mdSize - used) {
            throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata entry " + std::to_string(i) +
                            " exceeds the metadata size");
        }
        std::string key(reinterpret_cast<const char*>(md + used), keySize);
        used += keySize;
        std::string value(reinterpret_cast<const char*>(md + used), valueSize);
        used += valueSize;
        m.metadata[key] = value;
    }
    if (used != mdSize) throw Failure(ErrorKind::Protocol, quoted(m) + ": metadata size does not match its entries");
    return m;
}

std::vector<std::uint8_t> encodeIgtl(const IgtlMessage& m) {
    if (m.type.empty() || m.type.size() > IGTL_HEADER_TYPE_SIZE) {
        throw Failure(ErrorKind::Protocol, "message type '" + m.type + "' must have 1 to 12 characters");
    }
    if (m.deviceName.size() > IGTL_HEADER_NAME_SIZE) {
        throw Failure(ErrorKind::Protocol, "device name '" + m.deviceName + "' is longer than 20 characters");
    }
    std::vector<std::uint8_t> body;
    if (m.headerVersion == 1) {
        body = m.content;
    } else if (m.headerVersion == 2) {
        std::uint32_t mdSize = 0;
        for (const auto& [k, v] : m.metadata) {
            if (k.size() > 0xffff) throw Failure(ErrorKind::Protocol, "metadata key longer than 65535 bytes");
            mdSize += static_cast<std::uint32_t>(k.size() + v.size());
        }
        const std::size_t mdHeaderSize = 2 + 8 * m.metadata.size();
        body.reserve(kIgtlExtendedHeaderSize + m.content.size() + mdHeaderSize + mdSize);
        putU16(body, static_cast<std::uint16_t>(kIgtlExtendedHeaderSize));
        putU16(body, static_cast<std::uint16_t>(mdHeaderSize));
        putU32(body, mdSize);
        putU32(body, m.messageId);
        body.insert(body.end(), m.content.begin(), m.content.end());
        putU16(body, static_cast<std::uint16_t>(m.metadata.size()));
        for (const auto& [k, v] : m.metadata) {
            putU16(body, static_cast<std::uint16_t>(k.size()));
            putU16(body, 3);  // IANA MIBenum 3: US-ASCII
            putU32(body, static_cast<std::uint32_t>(v.size()));
        }
        for (const auto& [k, v] : m.metadata) {
            body.insert(body.end(), k.begin(), k.end());
            body.insert(body.end(), v.begin(), v.end());
        }
    } else {
        throw Failure(ErrorKind::Protocol, "cannot send header version " + std::to_string(m.headerVersion));
    }
    igtl_header h;
    std::memset(&h, 0, sizeof h);
    h.version = m.headerVersion;
    std::memcpy(h.name, m.type.data(), m.type.size());
    std::memcpy(h.device_name, m.deviceName.data(), m.deviceName.size());
    h.timestamp = (static_cast<igtl_uint64>(m.timeSec) << 32) | m.timeFrac;
    h.body_size = body.size();
    h.crc = crcOf(body.data(), body.size());
    igtl_header_convert_byte_order(&h);
    std::vector<std::uint8_t> out(kIgtlHeaderSize + body.size());
    std::memcpy(out.data(), &h, kIgtlHeaderSize);
    if (!body.empty()) std::memcpy(out.data() + kIgtlHeaderSize, body.data(), body.size());
    return out;
}

IgtlRead readIgtl(TcpConnection& c, double idleTimeoutS, double messageTimeoutS,
                  std::uint64_t maxBody, IgtlMessage& out) {
    if (!c.waitReadable(idleTimeoutS)) return IgtlRead::Idle;
    std::uint8_t header[kIgtlHeaderSize];
    std::size_t got = 0;
    const Deadline deadline = deadlineIn(messageTimeoutS);
    ReadStatus st = c.readExact(header, kIgtlHeaderSize, deadline, got);
    if (st == ReadStatus::Closed && got == 0) return IgtlRead::Closed;
    if (st == ReadStatus::Timeout && got == 0) return IgtlRead::Idle;
    if (st != ReadStatus::Ok) {
        throw Failure(ErrorKind::Protocol, "truncated OpenIGTLink header from " + c.peer() + ": " +
                        std::to_string(got) + " of 58 bytes, then " +
                        (st == ReadStatus::Closed ? "the connection closed" : "nothing more"));
    }
    const IgtlHeaderInfo h = decodeIgtlHeader(header, maxBody);
    std::vector<std::uint8_t> body(static_cast<std::size_t>(h.bodySize));
    if (!body.empty()) {
        st = c.readExact(body.data(), body.size(), deadline, got);
        if (st != ReadStatus::Ok) {
            throw Failure(ErrorKind::Protocol, "truncated " + h.type + " '" + h.deviceName + "' from " + c.peer() +
                            ": " + std::to_string(got) + " of " + std::to_string(h.bodySize) +
                            " body bytes, then " +
                            (st == ReadStatus::Closed ? "the connection closed" : "nothing more"));
        }
    }
    out = decodeIgtlBody(h, std::move(body));
    return IgtlRead::Message;
}

void sendIgtl(TcpConnection& c, const IgtlMessage& m, double timeoutS) {
    const std::vector<std::uint8_t> bytes = encodeIgtl(m);
    c.sendAll(bytes.data(), bytes.size(), deadlineIn(timeoutS));
}

// ---- TRANSFORM ----------------------------------------------------------------------------

IgtlMessage makeTransform(const std::string& device, const Pose& childToParent) {
    igtl::TransformMessage::Pointer msg = igtl::TransformMessage::New();
    msg->SetDeviceName(device.c_str());
    igtl::Matrix4x4 m;
    poseToMatrix(childToParent, m);
    msg->SetMatrix(m);
    return withContent("TRANSFORM", device, packedContent(msg));
}

Pose transformOf(const IgtlMessage& m) {
    requireType(m, "TRANSFORM");
    if (m.content.size() != IGTL_TRANSFORM_SIZE) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": content is " + std::to_string(m.content.size()) +
                        " bytes, a TRANSFORM has 48");
    }
    igtl_float32 f[12];
    std::memcpy(f, m.content.data(), sizeof f);
    igtl_transform_convert_byte_order(f);
    return poseFromFloats(f, quoted(m));
}

// ---- TDATA --------------------------------------------------------------------------------

IgtlMessage makeTrackingData(const std::string& device,
                             const std::vector<IgtlTrackingElement>& elements) {
    igtl::TrackingDataMessage::Pointer msg = igtl::TrackingDataMessage::New();
    msg->SetDeviceName(device.c_str());
    for (const auto& e : elements) {
        if (e.name.size() > IGTL_TDATA_LEN_NAME) {
            throw Failure(ErrorKind::Protocol, "TDATA element name '" + e.name + "' is longer than 20 characters");
        }
        igtl::TrackingDataElement::Pointer el = igtl::TrackingDataElement::New();
        el->SetName(e.name.c_str());
        el->SetType(static_cast<igtlUint8>(e.type));
        igtl::Matrix4x4 m;
        poseToMatrix(e.pose, m);
        el->SetMatrix(m);
        msg->AddTrackingDataElement(el);
    }
    return withContent("TDATA", device, packedContent(msg));
}

std::vector<IgtlTrackingElement> trackingDataOf(const IgtlMessage& m) {
    requireType(m, "TDATA");
    if (m.content.size() % IGTL_TDATA_ELEMENT_SIZE != 0) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": content of " + std::to_string(m.content.size()) +
                        " bytes is not a whole number of 70-byte elements");
    }
    const std::size_t n = m.content.size() / IGTL_TDATA_ELEMENT_SIZE;
    std::vector<igtl_tdata_element> raw(n);
    if (n > 0) std::memcpy(raw.data(), m.content.data(), m.content.size());
    igtl_tdata_convert_byte_order(raw.data(), static_cast<int>(n));
    std::vector<IgtlTrackingElement> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        IgtlTrackingElement e;
        e.name = boundedString(raw[i].name, IGTL_TDATA_LEN_NAME);
        e.type = raw[i].type;
        igtl_float32 f[12];  // the packed struct's floats are not aligned: copy them out
        std::memcpy(f, raw[i].transform, sizeof f);
        try {
            e.pose = poseFromFloats(f, quoted(m) + " element '" + e.name + "'");
        } catch (const Failure& err) {
            e.problem = err.what();
        }
        out.push_back(e);
    }
    return out;
}

IgtlMessage makeStartTrackingData(const std::string& device, int resolutionMs,
                                  const std::string& coordinateName) {
    igtl::StartTrackingDataMessage::Pointer msg = igtl::StartTrackingDataMessage::New();
    msg->SetDeviceName(device.c_str());
    msg->SetResolution(resolutionMs);
    msg->SetCoordinateName(coordinateName.c_str());
    return withContent("STT_TDATA", device, packedContent(msg));
}

IgtlMessage makeStopTrackingData(const std::string& device) {
    igtl::StopTrackingDataMessage::Pointer msg = igtl::StopTrackingDataMessage::New();
    msg->SetDeviceName(device.c_str());
    return withContent("STP_TDATA", device, packedContent(msg));
}

IgtlMessage makeGetTransform(const std::string& device) {
    igtl::GetTransformMessage::Pointer msg = igtl::GetTransformMessage::New();
    msg->SetDeviceName(device.c_str());
    return withContent("GET_TRANS", device, packedContent(msg));
}

// ---- STRING -------------------------------------------------------------------------------

IgtlMessage makeString(const std::string& device, const std::string& text) {
    if (text.size() > 0xffff) throw Failure(ErrorKind::Protocol, "STRING longer than 65535 bytes");
    igtl::StringMessage::Pointer msg = igtl::StringMessage::New();
    msg->SetDeviceName(device.c_str());
    msg->SetEncoding(3);
    msg->SetString(text.c_str());
    return withContent("STRING", device, packedContent(msg));
}

std::string stringOf(const IgtlMessage& m) {
    requireType(m, "STRING");
    if (m.content.size() < IGTL_STRING_HEADER_SIZE) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": content shorter than the 4-byte STRING header");
    }
    igtl_string_header h;
    std::memcpy(&h, m.content.data(), IGTL_STRING_HEADER_SIZE);
    igtl_string_convert_byte_order(&h);
    if (IGTL_STRING_HEADER_SIZE + static_cast<std::size_t>(h.length) > m.content.size()) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": string length " + std::to_string(h.length) +
                        " exceeds the content");
    }
    return std::string(reinterpret_cast<const char*>(m.content.data()) + IGTL_STRING_HEADER_SIZE,
                       h.length);
}

// ---- STATUS -------------------------------------------------------------------------------

IgtlMessage makeStatus(const std::string& device, const IgtlStatus& s) {
    igtl::StatusMessage::Pointer msg = igtl::StatusMessage::New();
    msg->SetDeviceName(device.c_str());
    msg->SetCode(s.code);
    msg->SetSubCode(s.subCode);
    const std::string name = s.errorName.substr(0, 20);
    msg->SetErrorName(name.c_str());
    msg->SetStatusString(s.text.c_str());
    return withContent("STATUS", device, packedContent(msg));
}

IgtlStatus statusOf(const IgtlMessage& m) {
    requireType(m, "STATUS");
    const std::size_t n = m.content.size();
    if (n <= kStatusHeaderSize) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": content of " + std::to_string(n) +
                        " bytes is too short for a STATUS (at least 31)");
    }
    if (m.content.back() != 0) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": status string is not NUL-terminated");
    }
    // The content is complete and terminated: the library's unpacker reads within it.
    igtl::MessageHeader::Pointer hdr = igtl::MessageHeader::New();
    hdr->InitPack();
    igtl_header h;
    std::memset(&h, 0, sizeof h);
    h.version = 1;
    std::memcpy(h.name, "STATUS", 6);
    std::memcpy(h.device_name, m.deviceName.data(), m.deviceName.size());
    h.body_size = n;
    h.crc = crcOf(m.content.data(), n);
    igtl_header_convert_byte_order(&h);
    std::memcpy(hdr->GetPackPointer(), &h, kIgtlHeaderSize);
    hdr->Unpack();
    igtl::StatusMessage::Pointer msg = igtl::StatusMessage::New();
    msg->SetMessageHeader(hdr);
    msg->AllocatePack();
    std::memcpy(msg->GetPackBodyPointer(), m.content.data(), n);
    if (!(msg->Unpack(1) & igtl::MessageHeader::UNPACK_BODY)) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": the library could not unpack the STATUS");
    }
    IgtlStatus s;
    s.code = msg->GetCode();
    s.subCode = msg->GetSubCode();
    s.errorName = boundedString(msg->GetErrorName(), 20);
    s.text = msg->GetStatusString();
    return s;
}

// ---- POINT --------------------------------------------------------------------------------

IgtlMessage makePoints(const std::string& device, const std::vector<IgtlPoint>& points) {
    igtl::PointMessage::Pointer msg = igtl::PointMessage::New();
    msg->SetDeviceName(device.c_str());
    for (const auto& p : points) {
        igtl::PointElement::Pointer el = igtl::PointElement::New();
        el->SetName(p.name.substr(0, IGTL_POINT_LEN_NAME).c_str());
        el->SetGroupName(p.group.substr(0, IGTL_POINT_LEN_GROUP_NAME).c_str());
        el->SetRGBA(p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]);
        el->SetPosition(static_cast<float>(p.positionMm.x()), static_cast<float>(p.positionMm.y()),
                        static_cast<float>(p.positionMm.z()));
        el->SetRadius(static_cast<float>(p.radiusMm));
        el->SetOwner(p.owner.substr(0, IGTL_POINT_LEN_OWNER).c_str());
        msg->AddPointElement(el);
    }
    return withContent("POINT", device, packedContent(msg));
}

std::vector<IgtlPoint> pointsOf(const IgtlMessage& m) {
    requireType(m, "POINT");
    if (m.content.size() % IGTL_POINT_ELEMENT_SIZE != 0) {
        throw Failure(ErrorKind::Protocol, quoted(m) + ": content is not a whole number of 136-byte elements");
    }
    const std::size_t n = m.content.size() / IGTL_POINT_ELEMENT_SIZE;
    std::vector<igtl_point_element> raw(n);
    if (n > 0) std::memcpy(raw.data(), m.content.data(), m.content.size());
    igtl_point_convert_byte_order(raw.data(), static_cast<int>(n));
    std::vector<IgtlPoint> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        out[i].name = boundedString(raw[i].name, IGTL_POINT_LEN_NAME);
        out[i].group = boundedString(raw[i].group_name, IGTL_POINT_LEN_GROUP_NAME);
        std::memcpy(out[i].rgba, raw[i].rgba, 4);
        out[i].positionMm = Vector3d(raw[i].position[0], raw[i].position[1], raw[i].position[2]);
        out[i].radiusMm = raw[i].radius;
        out[i].owner = boundedString(raw[i].owner, IGTL_POINT_LEN_OWNER);
    }
    return out;
}

}  // namespace vrcm

// ---- numbers as text ----------------------------------------------------------------------

namespace vrcm {

std::vector<double> poseNumbers(const Pose& p) {
    std::vector<double> v;
    v.reserve(12);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) v.push_back(p.linear()(r, c));
    for (int r = 0; r < 3; ++r) v.push_back(p.translation()(r));
    return v;
}

bool poseFromNumbers(const std::vector<double>& v, Pose& out) {
    if (v.size() != 12) return false;
    Matrix3d r;
    for (int c = 0; c < 3; ++c)
        for (int row = 0; row < 3; ++row) r(row, c) = v[c * 3 + row];
    const Matrix3d gram = r.transpose() * r - Matrix3d::Identity();
    if (!(gram.cwiseAbs().maxCoeff() <= 1e-9) || r.determinant() < 0.0) return false;
    out = makePose(r, Vector3d(v[9], v[10], v[11]));
    return true;
}

}  // namespace vrcm
