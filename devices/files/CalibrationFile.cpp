#include "devices/files/CalibrationFile.h"

#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "devices/files/AtomicFile.h"

namespace vrcm {

namespace {

using Json = nlohmann::ordered_json;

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
    Result<Vector3d> vector(const Json& j, const std::string& field) const {
        if (!j.is_array() || j.size() != 3) return fail(field, "expected three finite numbers");
        Vector3d v;
        for (int i = 0; i < 3; ++i) {
            const Json& x = j[static_cast<std::size_t>(i)];
            if (!x.is_number()) return fail(field, "expected three finite numbers");
            v[i] = x.get<double>();
            if (!std::isfinite(v[i])) return fail(field, "expected three finite numbers");
        }
        return v;
    }
    Result<double> number(const Json& j, const std::string& field) const {
        if (!j.is_number() || !std::isfinite(j.get<double>())) return fail(field, "expected a finite number");
        return j.get<double>();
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
    Json root;
    try {
        root = Json::parse(jsonText);
    } catch (const nlohmann::json::parse_error& e) {
        return r.fail("", std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) return r.fail("", "the file must hold one JSON object");
    if (auto e = r.known(root, "", {"tool", "stage", "provenance"})) return *e;
    CalibrationFile f;
    if (root.contains("tool")) {
        const Json& t = root["tool"];
        if (auto e = r.known(t, "tool", {"tip_in_sensor_mm", "axis_in_sensor"})) return *e;
        if (t.contains("tip_in_sensor_mm")) {
            Result<Vector3d> v = r.vector(t["tip_in_sensor_mm"], "tool.tip_in_sensor_mm");
            if (!v) return v.error();
            f.tipInSensorMm = *v;
        }
        if (t.contains("axis_in_sensor")) {
            Result<Vector3d> v = r.vector(t["axis_in_sensor"], "tool.axis_in_sensor");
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
            Result<Vector3d> row = r.vector(s["matrix"][i], "stage.matrix[" + std::to_string(i) + "]");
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
        for (auto [key, target] :
             {std::pair<const char*, std::optional<double>*>{"pivot_rms_error_mm", &f.provenance.pivotRmsErrorMm},
              {"spin_error_deg", &f.provenance.spinErrorDeg},
              {"stage_residual_rms_mm", &f.provenance.stageResidualRmsMm}}) {
            if (!p.contains(key)) continue;
            Result<double> v = r.number(p[key], std::string("provenance.") + key);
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
