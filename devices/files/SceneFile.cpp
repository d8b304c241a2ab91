#include "devices/files/SceneFile.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "devices/files/AtomicFile.h"
#include "devices/files/ScenarioFile.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

namespace {

using nlohmann::json;

constexpr double kMaxCoordinateMm = 1e5;  // a camera or plan point beyond 100 m is not a set-up

json vec(const Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

// Every check names the field; `bad` builds the message.
struct Reader {
    std::string origin;
    Error bad(const std::string& path, const std::string& what) const {
        return Error{ErrorKind::BadInput, origin + ": " + path + ": " + what};
    }
    std::optional<Error> keys(const StrictJsonValue& obj, const std::string& path,
                              const std::set<std::string>& allowed) const {
        if (!obj.is_object()) return bad(path.empty() ? "(top level)" : path, "expected an object");
        for (auto it = obj.begin(); it != obj.end(); ++it)
            if (!allowed.count(it.key())) {
                std::string list;
                for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
                return bad(jsonPathJoin(path, it.key()), "unknown key (expected " + list + ")");
            }
        return std::nullopt;
    }
    std::optional<Error> point(const StrictJsonValue& v, const std::string& path,
                               Vector3d& out) const {
        if (!v.is_array() || v.size() != 3) return bad(path, "expected three numbers");
        for (std::size_t i = 0; i < 3; ++i) {
            if (!v[i].is_number()) return bad(path, "expected three numbers");
            out[static_cast<int>(i)] = v[i].get<double>();
        }
        if (!out.allFinite() || out.cwiseAbs().maxCoeff() > kMaxCoordinateMm)
            return bad(path, "must be finite and within [-100000, 100000]");
        return std::nullopt;
    }
    std::optional<Error> text(const StrictJsonValue& obj, const std::string& path, const char* key,
                              std::string& out) const {
        if (!obj.contains(key)) return bad(jsonPathJoin(path, key), "missing");
        if (!obj[key].is_string()) return bad(jsonPathJoin(path, key), "expected a string");
        out = obj[key].get<std::string>();
        return std::nullopt;
    }
    std::optional<Error> flag(const StrictJsonValue& obj, const std::string& path, const char* key,
                              bool& out) const {
        if (!obj.contains(key)) return std::nullopt;  // the default
        if (!obj[key].is_boolean()) return bad(jsonPathJoin(path, key), "expected true or false");
        out = obj[key].get<bool>();
        return std::nullopt;
    }
};

Result<SceneImage> readImage(const Reader& r, const StrictJsonValue& im) {
    SceneImage out;
    if (auto e = r.keys(
            im, "image",
            {"volume", "dicom_series", "sample_phantom", "fiducials", "plan", "registration"}))
        return *e;
    if (im.contains("volume"))
        if (auto e = r.text(im, "image", "volume", out.volume)) return *e;
    if (im.contains("dicom_series"))
        if (auto e = r.text(im, "image", "dicom_series", out.dicomSeries)) return *e;
    if (auto e = r.flag(im, "image", "sample_phantom", out.samplePhantom)) return *e;
    if (out.samplePhantom && !out.volume.empty())
        return r.bad("image", "a sample phantom and a volume file cannot both be set");
    if (im.contains("fiducials")) {
        const StrictJsonValue& list = im["fiducials"];
        if (!list.is_array()) return r.bad("image.fiducials", "expected an array");
        std::set<std::string> labels;
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string path = "image.fiducials[" + std::to_string(i) + "]";
            if (auto e = r.keys(list[i], path, {"label", "ras_mm", "tracker_mm"})) return *e;
            SceneFiducial f;
            if (auto e = r.text(list[i], path, "label", f.label)) return *e;
            if (f.label.empty()) return r.bad(path + ".label", "must not be empty");
            if (!labels.insert(f.label).second)
                return r.bad(path + ".label", "'" + f.label + "' is used twice");
            if (!list[i].contains("ras_mm")) return r.bad(path + ".ras_mm", "missing");
            if (auto e = r.point(list[i]["ras_mm"], path + ".ras_mm", f.ras)) return *e;
            if (list[i].contains("tracker_mm") && !list[i]["tracker_mm"].is_null()) {
                Vector3d t;
                if (auto e = r.point(list[i]["tracker_mm"], path + ".tracker_mm", t)) return *e;
                f.trackerMm = t;
            }
            out.fiducials.push_back(f);
        }
    }
    if (im.contains("plan") && !im["plan"].is_null()) {
        const StrictJsonValue& p = im["plan"];
        if (auto e = r.keys(p, "image.plan", {"entry_ras_mm", "target_ras_mm", "on_image"}))
            return *e;
        for (const char* k : {"entry_ras_mm", "target_ras_mm"})
            if (p.contains(k) && !p[k].is_null()) {
                Vector3d v;
                if (auto e = r.point(p[k], jsonPathJoin("image.plan", k), v)) return *e;
                (std::string(k) == "entry_ras_mm" ? out.entryRas : out.targetRas) = v;
            }
        if (auto e = r.flag(p, "image.plan", "on_image", out.planOnImage)) return *e;
        if (out.entryRas && out.targetRas && (*out.entryRas - *out.targetRas).norm() < 1e-6)
            return r.bad("image.plan", "entry and target coincide");
    }
    if (im.contains("registration") && !im["registration"].is_null()) {
        const StrictJsonValue& g = im["registration"];
        const std::string path = "image.registration";
        if (auto e = r.keys(g, path, {"image_to_tracker", "source", "created", "fre_mm", "points"}))
            return *e;
        SceneRegistration reg;
        if (!g.contains("image_to_tracker")) return r.bad(path + ".image_to_tracker", "missing");
        const StrictJsonValue& m = g["image_to_tracker"];
        const std::string mp = path + ".image_to_tracker";
        if (!m.is_array() || m.size() != 4) return r.bad(mp, "expected 4 rows of 4 numbers");
        Eigen::Matrix4d mat;
        for (std::size_t i = 0; i < 4; ++i) {
            if (!m[i].is_array() || m[i].size() != 4)
                return r.bad(mp, "expected 4 rows of 4 numbers");
            for (std::size_t j = 0; j < 4; ++j) {
                if (!m[i][j].is_number()) return r.bad(mp, "expected 4 rows of 4 numbers");
                mat(int(i), int(j)) = m[i][j].get<double>();
            }
        }
        const Matrix3d R = mat.topLeftCorner<3, 3>();
        if (!mat.allFinite() || mat.topRightCorner<3, 1>().cwiseAbs().maxCoeff() > kMaxCoordinateMm)
            return r.bad(mp, "must be finite, the translation within [-100000, 100000] mm");
        if ((mat.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
            return r.bad(mp, "the last row must be 0 0 0 1");
        if ((R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
            R.determinant() < 0.0)
            return r.bad(mp,
                         "is not a rigid transform (its rotation part must be a rotation to 1e-6)");
        reg.imageToTracker.linear() = R;
        reg.imageToTracker.translation() = mat.topRightCorner<3, 1>();
        if (auto e = r.text(g, path, "source", reg.source)) return *e;
        if (auto e = r.text(g, path, "created", reg.created)) return *e;
        if (g.contains("fre_mm") && !g["fre_mm"].is_null()) {
            if (!g["fre_mm"].is_number() || !(g["fre_mm"].get<double>() >= 0.0) ||
                !std::isfinite(g["fre_mm"].get<double>()))
                return r.bad(path + ".fre_mm", "expected a finite number >= 0");
            reg.freMm = g["fre_mm"].get<double>();
        }
        if (g.contains("points")) {
            if (!g["points"].is_number_integer() || g["points"].get<long long>() < 0 ||
                g["points"].get<long long>() > 10000)
                return r.bad(path + ".points", "expected an integer within [0, 10000]");
            reg.points = int(g["points"].get<long long>());
        }
        out.registration = reg;
    }
    return out;
}

}  // namespace

Result<StationScene> parseSceneFile(const std::string& jsonText, const std::string& origin) {
    const Result<StrictJsonValue> parsed = parseStrictJson(jsonText, origin);
    if (!parsed) return parsed.error();
    const StrictJsonValue& doc = *parsed;
    const Reader r{origin};
    if (auto e = r.keys(doc, "",
                        {"schema", "version", "scenario", "plan", "devices", "calibration",
                         "ideal_calibration", "workflow", "camera", "image"}))
        return *e;
    std::string schema, version;
    if (auto e = r.text(doc, "", "schema", schema)) return *e;
    if (schema != kSceneSchema)
        return r.bad("schema", "'" + schema + "' is not a vrcm scene (expected vrcm-scene)");
    if (auto e = r.text(doc, "", "version", version)) return *e;
    int major = 0, minor = 0;
    char dot = 0;
    std::istringstream vs(version);
    if (!(vs >> major >> dot >> minor) || dot != '.' || !vs.eof() || major < 1)
        return r.bad("version", "'" + version + "' is not MAJOR.MINOR");
    if (major > kSceneMajor)
        return r.bad("version", "version " + version + " is newer than this vrcm reads (" +
                                    std::to_string(kSceneMajor) + ".x): use a newer vrcm");

    StationScene s;
    if (!doc.contains("scenario")) return r.bad("scenario", "missing");
    if (!doc["scenario"].is_object()) return r.bad("scenario", "expected an object");
    try {
        s.scenario = parseScenario(doc["scenario"].dump(), origin + ": scenario");
    } catch (const Failure& f) {
        return f.error();
    } catch (const std::exception& e) {
        return Error{ErrorKind::BadInput, origin + ": scenario: " + e.what()};
    }

    if (!doc.contains("plan")) return r.bad("plan", "missing");
    if (auto e = r.keys(doc["plan"], "plan", {"entry_mm", "target_mm"})) return *e;
    if (!doc["plan"].contains("entry_mm")) return r.bad("plan.entry_mm", "missing");
    if (!doc["plan"].contains("target_mm")) return r.bad("plan.target_mm", "missing");
    if (auto e = r.point(doc["plan"]["entry_mm"], "plan.entry_mm", s.plan.entryMm)) return *e;
    if (auto e = r.point(doc["plan"]["target_mm"], "plan.target_mm", s.plan.targetMm)) return *e;

    if (!doc.contains("devices")) return r.bad("devices", "missing");
    if (auto e = r.keys(doc["devices"], "devices", {"tracker", "robot"})) return *e;
    if (auto e = r.text(doc["devices"], "devices", "tracker", s.trackerUrl)) return *e;
    if (auto e = r.text(doc["devices"], "devices", "robot", s.robotUrl)) return *e;

    if (doc.contains("calibration") && !doc["calibration"].is_null()) {
        if (!doc["calibration"].is_object())
            return r.bad("calibration", "expected an object or null");
        Result<CalibrationFile> c =
            parseCalibrationFile(doc["calibration"].dump(), origin + ": calibration");
        if (!c) return c.error();
        s.calibration = *c;
    }
    if (auto e = r.flag(doc, "", "ideal_calibration", s.idealCalibration)) return *e;

    if (!doc.contains("workflow")) return r.bad("workflow", "missing");
    const StrictJsonValue& w = doc["workflow"];
    if (auto e = r.keys(
            w, "workflow",
            {"workflow", "strategy", "heuristic", "parameters", "insert", "confirm_insertion"}))
        return *e;
    if (auto e = r.text(w, "workflow", "workflow", s.workflow.workflow)) return *e;
    if (auto e = r.text(w, "workflow", "strategy", s.workflow.strategy)) return *e;
    if (auto e = r.text(w, "workflow", "heuristic", s.workflow.heuristic)) return *e;
    if (auto e = r.flag(w, "workflow", "insert", s.workflow.insert)) return *e;
    if (auto e = r.flag(w, "workflow", "confirm_insertion", s.workflow.confirmInsertion)) return *e;
    if (w.contains("parameters")) {
        if (!w["parameters"].is_object()) return r.bad("workflow.parameters", "expected an object");
        for (auto it = w["parameters"].begin(); it != w["parameters"].end(); ++it) {
            const std::string path = jsonPathJoin("workflow.parameters", it.key());
            if (!it.value().is_number() || !std::isfinite(it.value().get<double>()))
                return r.bad(path, "expected a finite number");
            s.workflow.parameters[it.key()] = it.value().get<double>();
        }
    }

    if (doc.contains("camera") && !doc["camera"].is_null()) {
        const StrictJsonValue& c = doc["camera"];
        if (auto e =
                r.keys(c, "camera", {"position_mm", "focal_point_mm", "view_up", "view_angle_deg"}))
            return *e;
        SceneCamera cam;
        for (const char* k : {"position_mm", "focal_point_mm", "view_up"})
            if (!c.contains(k)) return r.bad(jsonPathJoin("camera", k), "missing");
        if (auto e = r.point(c["position_mm"], "camera.position_mm", cam.positionMm)) return *e;
        if (auto e = r.point(c["focal_point_mm"], "camera.focal_point_mm", cam.focalPointMm))
            return *e;
        if (auto e = r.point(c["view_up"], "camera.view_up", cam.viewUp)) return *e;
        if ((cam.positionMm - cam.focalPointMm).norm() < 1e-6)
            return r.bad("camera", "position_mm and focal_point_mm must differ");
        if (cam.viewUp.norm() < 1e-9) return r.bad("camera.view_up", "must not be zero");
        if (c.contains("view_angle_deg")) {
            if (!c["view_angle_deg"].is_number())
                return r.bad("camera.view_angle_deg", "expected a number");
            cam.viewAngleDeg = c["view_angle_deg"].get<double>();
            if (!(cam.viewAngleDeg > 0.0 && cam.viewAngleDeg < 180.0))
                return r.bad("camera.view_angle_deg", "must be within (0, 180)");
        }
        s.camera = cam;
    }
    if (doc.contains("image") && !doc["image"].is_null()) {
        auto image = readImage(r, doc["image"]);
        if (!image) return image.error();
        s.image = *image;
    }
    return s;
}

Result<StationScene> loadSceneFile(const std::string& path) {
    const Result<std::string> text = readTextFile(path);
    if (!text) return text.error();
    return parseSceneFile(*text, std::filesystem::path(path).filename().string());
}

std::string sceneFileToJson(const StationScene& s) {
    nlohmann::ordered_json doc;
    doc["schema"] = kSceneSchema;
    doc["version"] = std::to_string(kSceneMajor) + "." + std::to_string(kSceneMinor);
    doc["scenario"] = nlohmann::ordered_json::parse(scenarioToJson(s.scenario));
    doc["plan"] = {{"entry_mm", vec(s.plan.entryMm)}, {"target_mm", vec(s.plan.targetMm)}};
    doc["devices"] = {{"tracker", s.trackerUrl}, {"robot", s.robotUrl}};
    doc["calibration"] = s.calibration
                             ? nlohmann::ordered_json::parse(calibrationFileToJson(*s.calibration))
                             : nlohmann::ordered_json(nullptr);
    doc["ideal_calibration"] = s.idealCalibration;
    nlohmann::ordered_json w;
    w["workflow"] = s.workflow.workflow;
    w["strategy"] = s.workflow.strategy;
    w["heuristic"] = s.workflow.heuristic;
    w["parameters"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : s.workflow.parameters) w["parameters"][k] = v;
    w["insert"] = s.workflow.insert;
    w["confirm_insertion"] = s.workflow.confirmInsertion;
    doc["workflow"] = w;
    if (s.camera) {
        doc["camera"] = {{"position_mm", vec(s.camera->positionMm)},
                         {"focal_point_mm", vec(s.camera->focalPointMm)},
                         {"view_up", vec(s.camera->viewUp)},
                         {"view_angle_deg", s.camera->viewAngleDeg}};
    }
    if (s.image) {
        const SceneImage& im = *s.image;
        nlohmann::ordered_json j;
        j["volume"] = im.volume;
        if (!im.dicomSeries.empty()) j["dicom_series"] = im.dicomSeries;
        j["sample_phantom"] = im.samplePhantom;
        j["fiducials"] = nlohmann::ordered_json::array();
        for (const auto& f : im.fiducials) {
            nlohmann::ordered_json fj;
            fj["label"] = f.label;
            fj["ras_mm"] = vec(f.ras);
            fj["tracker_mm"] = f.trackerMm ? nlohmann::ordered_json(vec(*f.trackerMm))
                                           : nlohmann::ordered_json(nullptr);
            j["fiducials"].push_back(fj);
        }
        nlohmann::ordered_json p;
        p["entry_ras_mm"] = im.entryRas ? nlohmann::ordered_json(vec(*im.entryRas))
                                        : nlohmann::ordered_json(nullptr);
        p["target_ras_mm"] = im.targetRas ? nlohmann::ordered_json(vec(*im.targetRas))
                                          : nlohmann::ordered_json(nullptr);
        p["on_image"] = im.planOnImage;
        j["plan"] = p;
        if (im.registration) {
            const Eigen::Matrix4d m = im.registration->imageToTracker.matrix();
            nlohmann::ordered_json rows = nlohmann::ordered_json::array();
            for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
            nlohmann::ordered_json g;
            g["image_to_tracker"] = rows;
            g["source"] = im.registration->source;
            g["created"] = im.registration->created;
            g["fre_mm"] = im.registration->freMm ? nlohmann::ordered_json(*im.registration->freMm)
                                                 : nlohmann::ordered_json(nullptr);
            g["points"] = im.registration->points;
            j["registration"] = g;
        } else {
            j["registration"] = nullptr;
        }
        doc["image"] = j;
    }
    return doc.dump(2) + "\n";
}

Status saveSceneFile(const std::string& path, const StationScene& scene) {
    return writeFileAtomically(path, sceneFileToJson(scene));
}

}  // namespace vrcm
