#include "devices/files/CalibrationFile.h"

#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

namespace {

using Json = nlohmann::ordered_json;

// The documented ranges (docs/calibration-format.md): a tip within a metre of the sensor, an
// axis whose norm cannot overflow, a stage of at most 100 tracker mm per commanded mm (so its
// determinant stays finite), errors up to a metre or a half turn.
constexpr double kMaxTipMm = 1000.0;
constexpr double kMaxAxisComponent = 1e6;
constexpr double kMaxStageEntry = 100.0;
constexpr double kMaxErrorMm = 1000.0;
constexpr double kMaxErrorDeg = 180.0;

Json vec(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// Reads one calibration file; every refusal names the origin and the field.
class Reader {
public:
    explicit Reader(std::string origin) : origin_(std::move(origin)) {}
    Error fail(const std::string& field, const std::string& why) const {
        return Error{ErrorKind::BadInput, origin_ + ": " + (field.empty() ? "" : field + ": ") + why};
    }
    std::optional<Error> known(const Json& j, const std::string& field,
                               std::initializer_list<const char*> keys) const {
        if (!j.is_object()) return fail(field, "expected an object");
        for (auto it = j.begin(); it != j.end(); ++it) {
            bool ok = false;
            std::string list;
            for (const char* k : keys) {
                ok = ok || it.key() == k;
                list += (list.empty() ? "" : ", ") + std::string(k);
            }
            if (!ok) {
                return fail(field.empty() ? it.key() : field + "." + it.key(), "unknown key (expected " + list + ")");
            }
        }
        return std::nullopt;
    }
    // Three finite numbers, each within [-limit, limit].
    Result<Vector3d> vector(const Json& j, const std::string& field, double limit) const {
        if (!j.is_array() || j.size() != 3) return fail(field, "expected three finite numbers");
        Vector3d v;
        for (int i = 0; i < 3; ++i) {
            const Json& x = j[static_cast<std::size_t>(i)];
            if (!x.is_number()) return fail(field, "expected three finite numbers");
            v[i] = x.get<double>();
            if (!std::isfinite(v[i])) return fail(field, "expected three finite numbers");
            if (!(std::abs(v[i]) <= limit)) {
                return fail(field, "must be within [" + significant(-limit, 10) + ", " + significant(limit, 10) +
                                       "], got " + significant(v[i], 10));
            }
        }
        return v;
    }
    // A finite number within [0, limit].
    Result<double> number(const Json& j, const std::string& field, double limit) const {
        if (!j.is_number() || !std::isfinite(j.get<double>())) return fail(field, "expected a finite number");
        const double v = j.get<double>();
        if (!(v >= 0 && v <= limit))
            return fail(field, "must be within [0, " + significant(limit, 10) + "], got " + significant(v, 10));
        return v;
    }
    Result<std::string> text(const Json& j, const std::string& field) const {
        if (!j.is_string()) return fail(field, "expected a string");
        return j.get<std::string>();
    }

private:
    std::string origin_;
};

}  // namespace

Result<CalibrationSet> CalibrationFile::calibrationSet(double nominalNeedleLengthMm) const {
    std::string missing;
    if (!tipInSensorMm) missing = "tool.tip_in_sensor_mm (pivot calibration)";
    else if (!axisInSensor) missing = "tool.axis_in_sensor (spin calibration)";
    else if (!stage) missing = "stage.matrix (stage calibration)";
    if (!missing.empty()) {
        return Error{ErrorKind::BadInput, "the file holds no " + missing + "; a run needs the tool and the stage"};
    }
    CalibrationSet s;
    s.tool = makeToolCalibration(*tipInSensorMm, *axisInSensor, nominalNeedleLengthMm);
    s.stage = *stage;
    return s;
}

Result<CalibrationFile> parseCalibrationFile(const std::string& jsonText, const std::string& origin) {
    const Reader r(origin);
    Result<Json> parsed = parseStrictJson(jsonText, origin);
    if (!parsed) return parsed.error();
    const Json& root = *parsed;
    if (!root.is_object()) return r.fail("", "the file must hold one JSON object");
    if (auto e = r.known(root, "", {"tool", "stage", "provenance"})) return *e;
    CalibrationFile f;
    if (root.contains("tool")) {
        const Json& t = root["tool"];
        if (auto e = r.known(t, "tool", {"tip_in_sensor_mm", "axis_in_sensor"})) return *e;
        if (t.contains("tip_in_sensor_mm")) {
            Result<Vector3d> v = r.vector(t["tip_in_sensor_mm"], "tool.tip_in_sensor_mm", kMaxTipMm);
            if (!v) return v.error();
            f.tipInSensorMm = *v;
        }
        if (t.contains("axis_in_sensor")) {
            Result<Vector3d> v = r.vector(t["axis_in_sensor"], "tool.axis_in_sensor", kMaxAxisComponent);
            if (!v) return v.error();
            if (v->norm() < 1e-9) return r.fail("tool.axis_in_sensor", "zero vector");
            // Normalised unless it is a unit vector already (so a saved axis reads back bit for bit).
            const double n = v->norm();
            f.axisInSensor = std::abs(n - 1.0) <= 4 * std::numeric_limits<double>::epsilon() ? *v : Vector3d(*v / n);
        }
    }
    if (root.contains("stage")) {
        const Json& s = root["stage"];
        if (auto e = r.known(s, "stage", {"matrix"})) return *e;
        if (!s.contains("matrix") || !s["matrix"].is_array() || s["matrix"].size() != 3) {
            return r.fail("stage.matrix", "expected three rows");
        }
        StageCalibration st;
        for (std::size_t i = 0; i < 3; ++i) {
            Result<Vector3d> row = r.vector(s["matrix"][i], "stage.matrix[" + std::to_string(i) + "]", kMaxStageEntry);
            if (!row) return row.error();
            st.matrix.row(static_cast<int>(i)) = row->transpose();
        }
        if (std::abs(st.matrix.determinant()) < 1e-9) return r.fail("stage.matrix", "singular (axes coplanar)");
        f.stage = st;
    }
    if (root.contains("provenance")) {
        const Json& p = root["provenance"];
        if (auto e = r.known(p, "provenance", {"created_utc", "method", "devices", "pivot_rms_error_mm",
                                               "spin_error_deg", "stage_residual_rms_mm"})) {
            return *e;
        }
        for (auto [key, target] : {std::pair<const char*, std::string*>{"created_utc", &f.provenance.createdUtc},
                                   {"method", &f.provenance.method},
                                   {"devices", &f.provenance.devices}}) {
            if (!p.contains(key)) continue;
            Result<std::string> v = r.text(p[key], std::string("provenance.") + key);
            if (!v) return v.error();
            *target = *v;
        }
        for (auto [key, target, limit] :
             {std::tuple<const char*, std::optional<double>*, double>{"pivot_rms_error_mm",
                                                                      &f.provenance.pivotRmsErrorMm, kMaxErrorMm},
              {"spin_error_deg", &f.provenance.spinErrorDeg, kMaxErrorDeg},
              {"stage_residual_rms_mm", &f.provenance.stageResidualRmsMm, kMaxErrorMm}}) {
            if (!p.contains(key)) continue;
            Result<double> v = r.number(p[key], std::string("provenance.") + key, limit);
            if (!v) return v.error();
            *target = *v;
        }
    }
    if (!f.tipInSensorMm && !f.axisInSensor && !f.stage) return r.fail("", "the file holds no calibration");
    return f;
}

Result<CalibrationFile> loadCalibrationFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{ErrorKind::Io, path + ": cannot open file"};
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return Error{ErrorKind::Io, path + ": read error"};
    return parseCalibrationFile(ss.str(), path);
}

std::string calibrationFileToJson(const CalibrationFile& f) {
    Json root = Json::object();
    if (f.tipInSensorMm || f.axisInSensor) {
        Json t = Json::object();
        if (f.tipInSensorMm) t["tip_in_sensor_mm"] = vec(*f.tipInSensorMm);
        if (f.axisInSensor) t["axis_in_sensor"] = vec(*f.axisInSensor);
        root["tool"] = t;
    }
    if (f.stage) {
        Json rows = Json::array();
        for (int r = 0; r < 3; ++r) rows.push_back(vec(f.stage->matrix.row(r).transpose()));
        root["stage"] = Json{{"matrix", rows}};
    }
    const CalibrationProvenance& p = f.provenance;
    if (!p.empty()) {
        Json j = Json::object();
        if (!p.createdUtc.empty()) j["created_utc"] = p.createdUtc;
        if (!p.method.empty()) j["method"] = p.method;
        if (!p.devices.empty()) j["devices"] = p.devices;
        if (p.pivotRmsErrorMm) j["pivot_rms_error_mm"] = *p.pivotRmsErrorMm;
        if (p.spinErrorDeg) j["spin_error_deg"] = *p.spinErrorDeg;
        if (p.stageResidualRmsMm) j["stage_residual_rms_mm"] = *p.stageResidualRmsMm;
        root["provenance"] = j;
    }
    return root.dump(4) + "\n";
}

Status saveCalibrationFile(const std::string& path, const CalibrationFile& f) {
    return writeFileAtomically(path, calibrationFileToJson(f));
}

std::string utcTimestamp() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

}  // namespace vrcm
