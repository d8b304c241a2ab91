#include "devices/files/SequenceFile.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"

namespace vrcm {

namespace {

constexpr const char* kFramePrefix = "Seq_Frame";

std::string trim(const std::string& s) {
    const std::size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return {};
    const std::size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::string frameName(std::size_t i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%04zu_", kFramePrefix, i);
    return buf;
}

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::string matrixText(const Pose& p) {
    const Eigen::Matrix4d m = p.matrix();
    std::vector<double> v;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) v.push_back(r == 3 ? (c == 3 ? 1.0 : 0.0) : m(r, c));
    return shortest(v);
}

bool parseMatrixText(const std::string& text, Pose& out) {
    std::vector<double> v;
    if (!parseNumbers(trim(text), v) || v.size() != 16) return false;
    Pose p = Pose::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) p.linear()(r, c) = v[static_cast<std::size_t>(4 * r + c)];
        p.translation()(r) = v[static_cast<std::size_t>(4 * r + 3)];
    }
    out = p;
    return true;
}

std::string sequenceMetafileText(const SequenceFile& file) {
    std::string out;
    const auto field = [&out](const std::string& name, const std::string& value) { out += name + " = " + value + "\n"; };
    field("ObjectType", "Image");
    field("NDims", "3");
    field("AnatomicalOrientation", "RAI");
    field("BinaryData", "True");
    field("BinaryDataByteOrderMSB", "False");
    field("CenterOfRotation", "0 0 0");
    field("CompressedData", "False");
    field("DimSize", "0 0 " + std::to_string(file.frames.size()));
    field("ElementSpacing", "1 1 1");
    field("ElementType", "MET_UCHAR");
    field("Kinds", "domain domain list");
    field("Offset", "0 0 0");
    field("TransformMatrix", "1 0 0 0 1 0 0 0 1");
    for (const auto& [name, value] : file.fields) field(name, value);
    for (std::size_t i = 0; i < file.frames.size(); ++i) {
        const SequenceFrame& f = file.frames[i];
        const std::string prefix = frameName(i);
        for (const SequenceTransform& t : f.transforms) {
            field(prefix + t.name + "Transform", matrixText(t.pose));
            field(prefix + t.name + "TransformStatus", t.status);
        }
        for (const auto& [name, value] : f.fields) field(prefix + name, value);
        field(prefix + "Timestamp", shortest(f.timestampS));
    }
    field("ElementDataFile", "LOCAL");
    return out;
}

Result<SequenceFile> parseSequenceMetafile(const std::string& text, const std::string& origin) {
    SequenceFile file;
    std::map<long, SequenceFrame> frames;
    std::istringstream in(text);
    std::string line;
    int lineNo = 0;
    long dimFrames = -1;
    bool sawEnd = false, first = true;
    const auto bad = [&](const std::string& what) {
        return Error{ErrorKind::BadInput, origin + ":" + std::to_string(lineNo) + ": " + what};
    };
    while (std::getline(in, line)) {
        ++lineNo;
        if (trim(line).empty()) continue;
        const std::size_t eq = line.find('=');
        if (eq == std::string::npos) return bad("not NAME = VALUE");
        const std::string name = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
        if (first) {
            if (name != "ObjectType" || value != "Image") return bad("not a sequence metafile (ObjectType = Image first)");
            first = false;
            continue;
        }
        if (name == "ElementDataFile") {
            sawEnd = true;
            break;
        }
        if (name.compare(0, 9, kFramePrefix) != 0) {
            if (name == "NDims" && value != "3") return bad("NDims = " + value + ": only 3 is read");
            if (name == "DimSize") {
                std::vector<double> d;
                if (!parseNumbers(value, d) || d.size() != 3) return bad("DimSize is not three numbers");
                dimFrames = static_cast<long>(d[2]);
            }
            static const char* metaio[] = {"NDims", "AnatomicalOrientation", "BinaryData", "BinaryDataByteOrderMSB",
                                           "CenterOfRotation", "CompressedData", "DimSize", "ElementSpacing",
                                           "ElementType", "Kinds", "Offset", "TransformMatrix"};
            bool standard = false;
            for (const char* m : metaio) standard = standard || name == m;
            if (!standard) file.fields.emplace_back(name, value);
            continue;
        }
        const std::string rest = name.substr(9);  // 0000_NeedleToTrackerTransform
        const std::size_t us = rest.find('_');
        if (us == std::string::npos || us == 0) return bad("frame field '" + name + "' has no frame number");
        double number = 0;
        if (!parseNumber(rest.substr(0, us), number) || number < 0 || number != std::floor(number))
            return bad("frame field '" + name + "': '" + rest.substr(0, us) + "' is not a frame number");
        SequenceFrame& f = frames[static_cast<long>(number)];
        const std::string key = rest.substr(us + 1);
        if (key == "Timestamp") {
            if (!parseNumber(value, f.timestampS)) return bad("'" + name + "' is not a number");
        } else if (endsWith(key, "TransformStatus")) {
            const std::string t = key.substr(0, key.size() - 15);
            bool found = false;
            for (SequenceTransform& x : f.transforms)
                if (x.name == t) {
                    x.status = value;
                    found = true;
                }
            if (!found) f.transforms.push_back({t, Pose::Identity(), value});
        } else if (endsWith(key, "Transform")) {
            const std::string t = key.substr(0, key.size() - 9);
            Pose p;
            if (!parseMatrixText(value, p)) return bad("'" + name + "' is not 16 numbers");
            bool found = false;
            for (SequenceTransform& x : f.transforms)
                if (x.name == t) {
                    x.pose = p;
                    found = true;
                }
            if (!found) f.transforms.push_back({t, p, "OK"});
        } else {
            f.fields.emplace_back(key, value);
        }
    }
    if (first) return Error{ErrorKind::BadInput, origin + ": empty, not a sequence metafile"};
    if (!sawEnd) return Error{ErrorKind::BadInput, origin + ": no ElementDataFile line (the header is cut short)"};
    long expect = 0;
    for (auto& [number, frame] : frames) {
        if (number != expect++) return Error{ErrorKind::BadInput, origin + ": frame " + std::to_string(expect - 1) + " is missing"};
        file.frames.push_back(std::move(frame));
    }
    if (dimFrames >= 0 && dimFrames != static_cast<long>(file.frames.size()))
        return Error{ErrorKind::BadInput, origin + ": DimSize says " + std::to_string(dimFrames) + " frames, the file has " +
                                              std::to_string(file.frames.size())};
    return file;
}

Status saveSequenceMetafile(const std::string& path, const SequenceFile& file) {
    return writeFileAtomically(path, sequenceMetafileText(file));
}

Result<SequenceFile> loadSequenceMetafile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorKind::Io, "cannot read '" + path + "'"};
    std::ostringstream s;
    s << f.rdbuf();
    return parseSequenceMetafile(s.str(), path);
}

}  // namespace vrcm
