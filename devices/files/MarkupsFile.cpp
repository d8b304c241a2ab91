#include "devices/files/MarkupsFile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

const char* const kMarkupsSchemaUrl =
    "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/"
    "markups-schema-v1.0.3.json#";

namespace {

using Json = nlohmann::ordered_json;

// Thrown inside the parser, turned into one BadInput Error at its boundary.
struct Bad {
    std::string message;
};

[[noreturn]] void bad(const std::string& origin, const std::string& path, const std::string& what) {
    throw Bad{origin + ": " + path + ": " + what};
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

const char* const kTypes[] = {"Fiducial", "Line", "Angle", "Curve", "ClosedCurve", "Plane", "ROI"};

std::string stringField(const Json& o, const char* key, const std::string& origin, const std::string& path,
                        const std::string& fallback = {}) {
    if (!o.contains(key)) return fallback;
    if (!o[key].is_string()) bad(origin, path + "." + key, "expected a string");
    return o[key].get<std::string>();
}

bool boolField(const Json& o, const char* key, const std::string& origin, const std::string& path, bool fallback) {
    if (!o.contains(key)) return fallback;
    if (!o[key].is_boolean()) bad(origin, path + "." + key, "expected true or false");
    return o[key].get<bool>();
}

Markups parseMarkup(const Json& m, const std::string& origin, const std::string& path) {
    if (!m.is_object()) bad(origin, path, "expected an object");
    Markups out;
    if (!m.contains("type")) bad(origin, path, "the required \"type\" is missing");
    out.type = stringField(m, "type", origin, path);
    if (std::find(std::begin(kTypes), std::end(kTypes), out.type) == std::end(kTypes))
        bad(origin, path + ".type",
            "unknown markup type '" + out.type + "' (Fiducial, Line, Angle, Curve, ClosedCurve, Plane or ROI)");
    out.name = stringField(m, "name", origin, path);
    const std::string cs = stringField(m, "coordinateSystem", origin, path, "LPS");
    if (cs == "LPS")
        out.coordinates = MarkupsCoordinates::LPS;
    else if (cs == "RAS")
        out.coordinates = MarkupsCoordinates::RAS;
    else
        bad(origin, path + ".coordinateSystem", "'" + cs + "' is neither LPS nor RAS");
    if (m.contains("coordinateUnits")) {
        const Json& u = m["coordinateUnits"];
        std::string unit;
        if (u.is_string())
            unit = u.get<std::string>();
        else if (u.is_array() && u.size() == 3 && u[0].is_string() && u[1].is_string() && u[2].is_string()) {
            if (u[1].get<std::string>() != "UCUM")
                bad(origin, path + ".coordinateUnits", "only UCUM unit codes are supported");
            unit = u[0].get<std::string>();
        } else
            bad(origin, path + ".coordinateUnits", "expected \"mm\" or a [code, \"UCUM\", meaning] triple");
        if (unit != "mm") bad(origin, path + ".coordinateUnits", "'" + unit + "': coordinates must be in mm");
    }
    out.locked = boolField(m, "locked", origin, path, false);

    if (m.contains("controlPoints")) {
        const Json& cps = m["controlPoints"];
        if (!cps.is_array()) bad(origin, path + ".controlPoints", "expected an array");
        for (std::size_t i = 0; i < cps.size(); ++i) {
            const std::string cpath = path + ".controlPoints[" + std::to_string(i) + "]";
            const Json& c = cps[i];
            if (!c.is_object()) bad(origin, cpath, "expected an object");
            MarkupsPoint p;
            p.id = stringField(c, "id", origin, cpath);
            p.label = stringField(c, "label", origin, cpath);
            p.description = stringField(c, "description", origin, cpath);
            stringField(c, "associatedNodeID", origin, cpath);
            const std::string status = stringField(c, "positionStatus", origin, cpath, "defined");
            if (status != "defined" && status != "undefined" && status != "preview")
                bad(origin, cpath + ".positionStatus", "'" + status + "' is not defined, undefined or preview");
            p.defined = status == "defined";
            bool hasPosition = false;
            if (c.contains("position")) {
                const Json& pos = c["position"];
                if (pos.is_string() && pos.get<std::string>().empty()) {
                    hasPosition = false;  // Slicer's form for an undefined point
                } else if (pos.is_array() && pos.size() == 3 &&
                           std::all_of(pos.begin(), pos.end(), [](const Json& x) { return x.is_number(); })) {
                    Vector3d v(pos[0].get<double>(), pos[1].get<double>(), pos[2].get<double>());
                    if (!v.allFinite()) bad(origin, cpath + ".position", "not finite");
                    p.ras = out.coordinates == MarkupsCoordinates::LPS ? Vector3d(-v.x(), -v.y(), v.z()) : v;
                    hasPosition = true;
                } else {
                    bad(origin, cpath + ".position", "expected 3 numbers");
                }
            }
            if (p.defined && !hasPosition) p.defined = false;  // as Slicer: no position, undefined
            if (c.contains("orientation")) {
                const Json& o = c["orientation"];
                if (!o.is_array() || o.size() != 9 ||
                    !std::all_of(o.begin(), o.end(), [](const Json& x) { return x.is_number(); }))
                    bad(origin, cpath + ".orientation", "expected 9 numbers");
            }
            p.selected = boolField(c, "selected", origin, cpath, true);
            p.locked = boolField(c, "locked", origin, cpath, false);
            p.visible = boolField(c, "visibility", origin, cpath, true);
            out.points.push_back(p);
        }
    }
    return out;
}

bool digits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Slicer's schema URL, any prefix: ...markups-schema-v1.<minor>.<patch>.json, then any '#'s,
// case-insensitive. (By hand: std::regex draws GCC -Wmaybe-uninitialized warnings from its own
// headers.)
bool isMarkupsSchema(std::string s) {
    s = lower(s);
    while (!s.empty() && s.back() == '#') s.pop_back();
    const std::string suffix = ".json", stem = "markups-schema-v1.";
    if (s.size() < suffix.size() || s.compare(s.size() - suffix.size(), suffix.size(), suffix) != 0)
        return false;
    s.resize(s.size() - suffix.size());
    const std::size_t at = s.rfind(stem);  // the version holds no letters: only the last can match
    if (at == std::string::npos) return false;
    const std::string version = s.substr(at + stem.size());
    const std::size_t dot = version.find('.');
    return dot != std::string::npos && digits(version.substr(0, dot)) &&
           digits(version.substr(dot + 1));
}

std::vector<Markups> parseDocument(const std::string& text, const std::string& origin) {
    // Strict and bounded like every file of the station (devices/files/StrictJson.h): size, NUL
    // bytes, nesting and duplicate keys are refused before any field is read.
    Result<StrictJsonValue> parsed = parseStrictJson(text, origin);
    if (!parsed) throw Bad{parsed.message()};
    Json j = std::move(parsed).value();
    if (!j.is_object()) throw Bad{origin + ": expected a JSON object (a Slicer markups file)"};
    if (!j.contains("@schema") || !j["@schema"].is_string())
        throw Bad{origin + ": no \"@schema\": not a Slicer markups file"};
    const std::string schema = j["@schema"].get<std::string>();
    if (!isMarkupsSchema(schema))
        throw Bad{origin + ": @schema '" + schema + "' is not a Slicer markups schema (markups-schema-v1.x.y.json)"};
    if (!j.contains("markups")) throw Bad{origin + ": the required \"markups\" array is missing"};
    const Json& ms = j["markups"];
    if (!ms.is_array()) bad(origin, "markups", "expected an array");
    std::vector<Markups> out;
    for (std::size_t i = 0; i < ms.size(); ++i) out.push_back(parseMarkup(ms[i], origin, "markups[" + std::to_string(i) + "]"));
    return out;
}

Result<std::string> slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorKind::Io, "cannot read '" + path + "'"};
    std::ostringstream s;
    s << f.rdbuf();
    if (f.bad()) return Error{ErrorKind::Io, "cannot read '" + path + "'"};
    return s.str();
}

// -0 written as 0 (Slicer writes the same numbers either way; a file should not look odd).
double clean(double v) { return v == 0.0 ? 0.0 : v; }

}  // namespace

std::vector<MarkupsPoint> Markups::definedPoints() const {
    std::vector<MarkupsPoint> d;
    for (const MarkupsPoint& p : points)
        if (p.defined) d.push_back(p);
    return d;
}

Result<std::vector<Markups>> parseMarkupsJson(const std::string& text, const std::string& origin) {
    try {
        return parseDocument(text, origin);
    } catch (const Bad& b) {
        return Error{ErrorKind::BadInput, b.message};
    }
}

Result<std::vector<Markups>> readMarkupsFile(const std::string& path) {
    const Result<std::string> text = slurp(path);
    if (!text) return text.error();
    return parseMarkupsJson(*text, path);
}

std::string markupsToJson(const Markups& m) {
    const bool lps = m.coordinates == MarkupsCoordinates::LPS;
    Json points = Json::array();
    int index = 0;
    for (const MarkupsPoint& p : m.points) {
        ++index;
        Json c;
        c["id"] = p.id.empty() ? std::to_string(index) : p.id;
        c["label"] = p.label;
        c["description"] = p.description;
        c["associatedNodeID"] = "";
        if (p.defined)
            c["position"] = lps ? Json::array({clean(-p.ras.x()), clean(-p.ras.y()), clean(p.ras.z())})
                                : Json::array({clean(p.ras.x()), clean(p.ras.y()), clean(p.ras.z())});
        else
            c["position"] = "";
        // The identity orientation in RAS, as Slicer writes it in the file's system.
        const double s = lps ? -1.0 : 1.0;
        c["orientation"] = Json::array({s, 0.0, 0.0, 0.0, s, 0.0, 0.0, 0.0, 1.0});
        c["selected"] = p.selected;
        c["locked"] = p.locked;
        c["visibility"] = p.visible;
        c["positionStatus"] = p.defined ? "defined" : "undefined";
        points.push_back(c);
    }
    Json markup;
    markup["type"] = m.type;
    if (!m.name.empty()) markup["name"] = m.name;
    markup["coordinateSystem"] = lps ? "LPS" : "RAS";
    markup["coordinateUnits"] = "mm";
    markup["locked"] = m.locked;
    markup["fixedNumberOfControlPoints"] = false;
    markup["labelFormat"] = "%N-%d";
    markup["lastUsedControlPointNumber"] = index;
    markup["controlPoints"] = points;
    markup["measurements"] = Json::array();
    Json doc;
    doc["@schema"] = kMarkupsSchemaUrl;
    doc["markups"] = Json::array({markup});
    return doc.dump(4) + "\n";
}

Status writeMarkupsFile(const std::string& path, const Markups& m) { return writeFileAtomically(path, markupsToJson(m)); }

Result<Markups> readFiducialList(const std::string& path) {
    const Result<std::vector<Markups>> doc = readMarkupsFile(path);
    if (!doc) return doc.error();
    for (const Markups& m : *doc)
        if (m.type == "Fiducial") {
            Markups d = m;
            d.points = m.definedPoints();
            return d;
        }
    return Error{ErrorKind::BadInput, path + ": no fiducial list (a markup of type \"Fiducial\") in the file"};
}

Result<FiducialPairs> pairFiducialLists(const Markups& image, const Markups& tracker) {
    const std::vector<MarkupsPoint> a = image.definedPoints(), b = tracker.definedPoints();
    auto uniqueLabels = [](const std::vector<MarkupsPoint>& p) {
        std::vector<std::string> l;
        for (const MarkupsPoint& x : p) {
            if (x.label.empty()) return false;
            l.push_back(x.label);
        }
        std::sort(l.begin(), l.end());
        return std::adjacent_find(l.begin(), l.end()) == l.end();
    };
    FiducialPairs out;
    if (uniqueLabels(a) && uniqueLabels(b)) {
        for (const MarkupsPoint& x : a)
            for (const MarkupsPoint& y : b)
                if (x.label == y.label) {
                    out.labels.push_back(x.label);
                    out.imageRas.push_back(x.ras);
                    out.tracker.push_back(y.ras);
                }
        if (out.labels.size() >= 3) {
            out.method = "label";
            for (const MarkupsPoint& x : a)
                if (std::none_of(b.begin(), b.end(), [&](const MarkupsPoint& y) { return y.label == x.label; }))
                    out.notes.push_back("'" + x.label + "' is only in the image fiducials: not used");
            for (const MarkupsPoint& y : b)
                if (std::none_of(a.begin(), a.end(), [&](const MarkupsPoint& x) { return y.label == x.label; }))
                    out.notes.push_back("'" + y.label + "' is only in the tracker fiducials: not used");
            return out;
        }
        if (!out.labels.empty())
            return Error{ErrorKind::BadInput,
                         format("only %zu fiducial label(s) in common between the image and tracker lists; a "
                                "registration needs 3",
                                out.labels.size())};
    }
    if (a.size() != b.size())
        return Error{ErrorKind::BadInput,
                     format("%zu image fiducials and %zu tracker fiducials, and their labels do not pair them",
                            a.size(), b.size())};
    out = FiducialPairs{};
    out.method = "order";
    for (std::size_t i = 0; i < a.size(); ++i) {
        out.labels.push_back(a[i].label.empty() ? "#" + std::to_string(i + 1) : a[i].label);
        out.imageRas.push_back(a[i].ras);
        out.tracker.push_back(b[i].ras);
    }
    out.notes.push_back("the labels do not pair the fiducials: paired by order");
    return out;
}

Result<ImagePlan> imagePlanFromMarkups(const std::vector<Markups>& markups, const std::string& origin) {
    auto finish = [&](const Vector3d& e, const Vector3d& t) -> Result<ImagePlan> {
        if ((e - t).norm() < 1e-9) return Error{ErrorKind::BadInput, origin + ": the entry and the target coincide"};
        return ImagePlan{e, t};
    };
    for (const Markups& m : markups) {
        if (m.type != "Line") continue;
        const std::vector<MarkupsPoint> d = m.definedPoints();
        if (d.size() != 2) continue;
        const bool reversed = lower(d[0].label) == "target" && lower(d[1].label) == "entry";
        return reversed ? finish(d[1].ras, d[0].ras) : finish(d[0].ras, d[1].ras);
    }
    for (const Markups& m : markups) {
        if (m.type != "Fiducial") continue;
        const MarkupsPoint *e = nullptr, *t = nullptr;
        for (const MarkupsPoint& p : m.points) {
            if (!p.defined) continue;
            const std::string l = lower(p.label);
            if (l == "entry") {
                if (e) return Error{ErrorKind::BadInput, origin + ": two points are labelled 'entry'"};
                e = &p;
            } else if (l == "target") {
                if (t) return Error{ErrorKind::BadInput, origin + ": two points are labelled 'target'"};
                t = &p;
            }
        }
        if (e && t) return finish(e->ras, t->ras);
    }
    return Error{ErrorKind::BadInput,
                 origin + ": no plan: expected a Line markup with two defined points (entry, target) or a point "
                          "list with points labelled 'entry' and 'target'"};
}

Result<ImagePlan> readImagePlan(const std::string& path) {
    const Result<std::vector<Markups>> doc = readMarkupsFile(path);
    if (!doc) return doc.error();
    return imagePlanFromMarkups(*doc, path);
}

Plan trackerPlan(const ImagePlan& plan, const Pose& imageToTracker) {
    Plan p;
    p.entryMm = imageToTracker * plan.entryRas;
    p.targetMm = imageToTracker * plan.targetRas;
    return p;
}

Markups markupsFromImagePlan(const ImagePlan& plan, const std::string& name, MarkupsCoordinates coordinates) {
    Markups m;
    m.type = "Line";
    m.name = name;
    m.coordinates = coordinates;
    MarkupsPoint e, t;
    e.label = "entry";
    e.ras = plan.entryRas;
    t.label = "target";
    t.ras = plan.targetRas;
    m.points = {e, t};
    return m;
}

}  // namespace vrcm
