// Strict scenario reader/writer (../shared/contract.md, "Scenario file"; docs/scenario-format.md).
// Every object is read through a Reader that knows its field path, so any message names the
// exact field ("robot.stage.axes[2]: axes are coplanar"), and every key of every object is
// checked against the set of known keys before any value is used.
#include "devices/files/ScenarioFile.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "control/core/Text.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

namespace {

using Json = nlohmann::ordered_json;

struct TrackerPreset {
    const char* name;
    double positionRmsMm;       // jitter
    double orientationRmsDeg;
    double rateHz;
    double jitterCorrelationS;  // 0: white jitter
    // Static field (distortion); no field when both RMS values are 0.
    double fieldPositionRmsMm;
    double fieldOrientationRmsDeg;
    double fieldCorrelationLengthMm;
};

// The contract's table "Tracker presets" (white noise, no field), then the -field presets of
// docs/scenario-format.md ("Tracker error models": sources, and which figures are modelling
// assumptions). A -field preset's distortion covers a 300 mm cube centred at the origin.
constexpr TrackerPreset kPresets[] = {
    {"ideal", 0.0, 0.0, 100.0, 0.0, 0.0, 0.0, 0.0},
    {"fob-2004", 2.54, 0.5, 100.0, 0.0, 0.0, 0.0, 0.0},
    {"aurora-6dof", 0.48, 0.30, 40.0, 0.0, 0.0, 0.0, 0.0},
    {"polaris-vega", 0.12, 0.10, 60.0, 0.0, 0.0, 0.0, 0.0},
    {"fob-2004-field", 0.5, 0.1, 100.0, 0.05, 2.54, 0.5, 80.0},
    {"aurora-6dof-field", 0.1, 0.05, 40.0, 0.05, 0.48, 0.30, 100.0},
    {"polaris-vega-field", 0.05, 0.02, 60.0, 0.02, 0.12, 0.05, 200.0},
};

const TrackerPreset* findPreset(const std::string& name) {
    for (const auto& p : kPresets)
        if (name == p.name) return &p;
    return nullptr;
}

void applyPreset(const TrackerPreset& p, TrackerSpec& t) {
    t.preset = p.name;
    t.positionRmsMm = p.positionRmsMm;
    t.orientationRmsDeg = p.orientationRmsDeg;
    t.rateHz = p.rateHz;
    t.jitterCorrelationS = p.jitterCorrelationS;
    t.distortion.reset();
    if (p.fieldPositionRmsMm > 0 || p.fieldOrientationRmsDeg > 0) {
        DistortionSpec d;
        d.positionRmsMm = p.fieldPositionRmsMm;
        d.orientationRmsDeg = p.fieldOrientationRmsDeg;
        d.correlationLengthMm = p.fieldCorrelationLengthMm;
        t.distortion = d;
    }
}

std::string presetList() {
    std::string s;
    for (const auto& p : kPresets) {
        if (!s.empty()) s += ", ";
        s += p.name;
    }
    return s;
}

// Every number a scenario holds and its documented range (docs/scenario-format.md, "Ranges";
// tests/devices/files/test_input_hardening.cpp checks that the page shows this very table). `[]`
// stands for every element of an array. A number is refused outside its range, and a number
// whose field has no row here is refused too (fail closed): a new field adds its row.
// The ranges keep every computation finite (no overflow in a norm, a cast or a sample count)
// and the simulator's work per motion bounded (rate_hz x step_time_s samples at most 60,000).
const std::vector<ScenarioFieldRange> kRanges = {
    {"robot.base.translation_mm[]", -10000, 10000, "mm"},
    {"robot.base.rotation.axis[]", -1e6, 1e6, ""},
    {"robot.base.rotation.angle_deg", -360, 360, "deg"},
    {"robot.stage.axes[][]", -1e6, 1e6, ""},
    {"robot.stage.scale[]", 0.001, 1000, "mm/mm"},
    {"robot.stage.limits_mm[][]", -10000, 10000, "mm"},
    {"robot.stage.execution_error", 0, 1, ""},
    {"robot.stage.start_mm[]", -10000, 10000, "mm"},
    {"robot.passive_arm.translation_mm[]", -10000, 10000, "mm"},
    {"robot.passive_arm.rotation.axis[]", -1e6, 1e6, ""},
    {"robot.passive_arm.rotation.angle_deg", -360, 360, "deg"},
    {"robot.rotation_stage.limits_deg.alpha[]", -360, 360, "deg"},
    {"robot.rotation_stage.limits_deg.beta[]", -360, 360, "deg"},
    {"robot.rotation_stage.scale[]", 0.001, 1000, "deg/deg"},
    {"robot.rotation_stage.execution_error", 0, 1, ""},
    {"robot.rotation_stage.start_deg.alpha", -360, 360, "deg"},
    {"robot.rotation_stage.start_deg.beta", -360, 360, "deg"},
    {"robot.needle.tip_mm[]", -1000, 1000, "mm"},
    {"robot.needle.base_mm[]", -1000, 1000, "mm"},
    {"robot.sensor.translation_mm[]", -1000, 1000, "mm"},
    {"robot.sensor.rotation.axis[]", -1e6, 1e6, ""},
    {"robot.sensor.rotation.angle_deg", -360, 360, "deg"},
    {"robot.insertion.limits_mm[]", -1000, 1000, "mm"},
    {"robot.insertion.scale", 0.001, 1000, "mm/mm"},
    {"robot.step_time_s", 0, 60, "s"},
    {"tracker.position_rms_mm", 0, 100, "mm"},
    {"tracker.orientation_rms_deg", 0, 90, "deg"},
    {"tracker.rate_hz", 0.1, 1000, "Hz"},
    {"tracker.latency_ms", 0, 10000, "ms"},
    {"tracker.dropout_probability", 0, 1, ""},
    {"tracker.jitter_correlation_s", 0, 1, "s"},
    {"tracker.distortion.position_rms_mm", 0, 100, "mm"},
    {"tracker.distortion.orientation_rms_deg", 0, 90, "deg"},
    {"tracker.distortion.correlation_length_mm", 1, 10000, "mm"},
    {"tracker.distortion.volume_center_mm[]", -10000, 10000, "mm"},
    {"tracker.distortion.volume_size_mm", 1, 10000, "mm"},
    {"tracker.metal.position_mm[]", -10000, 10000, "mm"},
    {"tracker.metal.reference_distance_mm", 1, 10000, "mm"},
    {"tracker.metal.position_error_mm", 0, 100, "mm"},
    {"tracker.metal.orientation_error_deg", 0, 90, "deg"},
    {"tracker.metal.orientation_axis[]", -1e6, 1e6, ""},
    {"tracker.metal.core_radius_mm", 0.1, 1000, "mm"},
    {"plan.entry_mm[]", -10000, 10000, "mm"},
    {"plan.target_mm[]", -10000, 10000, "mm"},
    {"faults[].at_motion", 0, 100000, "motions"},
    {"faults[].count", 0, 100000, "samples"},
    {"faults[].size_mm", 0, 1000, "mm"},
    {"faults[].size_s", 0, 60, "s"},
    {"faults[].fraction", 0, 1, ""},
};

// "robot.stage.axes[2][0]" -> "robot.stage.axes[][]".
std::string rangeKey(const std::string& path) {
    std::string k;
    for (std::size_t i = 0; i < path.size(); ++i) {
        if (path[i] == '[' && i + 1 < path.size() && std::isdigit(static_cast<unsigned char>(path[i + 1]))) {
            std::size_t j = i + 1;
            while (j < path.size() && std::isdigit(static_cast<unsigned char>(path[j]))) ++j;
            if (j < path.size() && path[j] == ']') {
                k += "[]";
                i = j;
                continue;
            }
        }
        k += path[i];
    }
    return k;
}

const ScenarioFieldRange* rangeOf(const std::string& path) {
    const std::string key = rangeKey(path);
    for (const auto& r : kRanges)
        if (r.path == key) return &r;
    return nullptr;
}

// A view of one JSON value together with its path, for messages that name the field.
class Reader {
public:
    Reader(const Json& j, std::string path, const std::string& origin)
        : j_(j), path_(std::move(path)), origin_(origin) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Failure(ErrorKind::BadInput, origin_ + ": " + (path_.empty() ? std::string("(top level)") : path_) +
                            ": " + what);
    }

    const std::string& path() const { return path_; }
    const Json& json() const { return j_; }

    // Requires an object and refuses any key not in `known`.
    void requireObject(std::initializer_list<const char*> known) const {
        if (!j_.is_object()) fail("expected an object, got " + typeName());
        for (auto it = j_.begin(); it != j_.end(); ++it) {
            bool ok = false;
            for (const char* k : known)
                if (it.key() == k) ok = true;
            if (!ok) {
                std::string list;
                for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
                child(it.key()).fail("unknown key (expected one of: " + list + ")");
            }
        }
    }

    bool has(const char* key) const { return j_.is_object() && j_.contains(key); }

    Reader child(const std::string& key) const {
        return Reader(j_.at(key), jsonPathJoin(path_, key), origin_);
    }
    Reader element(std::size_t i) const {
        return Reader(j_.at(i), jsonPathIndex(path_, i), origin_);
    }

    std::string typeName() const {
        if (j_.is_null()) return "null";
        if (j_.is_boolean()) return "a boolean";
        if (j_.is_number()) return "a number";
        if (j_.is_string()) return "a string";
        if (j_.is_array()) return "an array";
        if (j_.is_object()) return "an object";
        return "an unsupported value";
    }

    // A finite number within its field's documented range (kRanges).
    double number() const { return inRange(finiteNumber()); }

    double finiteNumber() const {
        if (!j_.is_number()) fail("expected a number, got " + typeName());
        const double v = j_.get<double>();
        if (!std::isfinite(v)) fail("not a finite number");
        return v;
    }

    double inRange(double v) const {
        const ScenarioFieldRange* r = rangeOf(path_);
        if (!r) fail("no documented range for this field (docs/scenario-format.md)");
        if (!(v >= r->min && v <= r->max)) {
            fail("must be within [" + significant(r->min, 10) + ", " + significant(r->max, 10) + "]" +
                 (r->unit.empty() ? std::string() : " " + r->unit) + ", got " + significant(v, 10));
        }
        return v;
    }

    std::string string() const {
        if (!j_.is_string()) fail("expected a string, got " + typeName());
        return j_.get<std::string>();
    }

    unsigned long long unsignedInteger() const {
        if (j_.is_number_unsigned()) return j_.get<unsigned long long>();
        if (j_.is_number_integer()) fail("must not be negative");
        if (j_.is_number_float()) {
            const double v = j_.get<double>();
            if (std::isfinite(v) && v >= 0 && v == std::floor(v) && v < 1.8e19)
                return static_cast<unsigned long long>(v);
            fail("expected a non-negative integer, got " + significant(v, 10));
        }
        fail("expected a non-negative integer, got " + typeName());
    }

    void requireArray(std::size_t n) const {
        if (!j_.is_array()) fail("expected an array of " + std::to_string(n) + ", got " + typeName());
        if (j_.size() != n)
            fail("expected " + std::to_string(n) + " elements, got " + std::to_string(j_.size()));
    }

    Vector3d vec3() const {
        requireArray(3);
        // In order, so that a refusal names the first element out of range.
        const double x = element(0).number();
        const double y = element(1).number();
        const double z = element(2).number();
        return Vector3d(x, y, z);
    }

    Range range() const {
        requireArray(2);
        Range r{element(0).number(), element(1).number()};
        if (!(r.min < r.max)) fail("the lower limit must be below the upper limit");
        return r;
    }

private:
    const Json& j_;
    std::string path_;
    const std::string& origin_;
};

Matrix3d readRotation(const Reader& r) {
    r.requireObject({"axis", "angle_deg"});
    Vector3d axis = Vector3d::UnitZ();
    double angle = 0.0;
    if (r.has("axis")) axis = r.child("axis").vec3();
    if (r.has("angle_deg")) angle = r.child("angle_deg").number();
    if (axis.norm() < 1e-12) {
        if (angle != 0.0) r.child("axis").fail("zero rotation axis with a non-zero angle");
        return Matrix3d::Identity();
    }
    return rotationFromAxisAngleDeg(axis, angle);
}

Pose readPose(const Reader& r) {
    r.requireObject({"translation_mm", "rotation"});
    Vector3d t = Vector3d::Zero();
    Matrix3d R = Matrix3d::Identity();
    if (r.has("translation_mm")) t = r.child("translation_mm").vec3();
    if (r.has("rotation")) R = readRotation(r.child("rotation"));
    return makePose(R, t);
}

double positive(const Reader& r) {
    const double v = r.finiteNumber();
    if (!(v > 0)) r.fail("must be > 0, got " + significant(v, 10));
    return r.inRange(v);
}

double nonNegative(const Reader& r) {
    const double v = r.finiteNumber();
    if (!(v >= 0)) r.fail("must be >= 0, got " + significant(v, 10));
    return r.inRange(v);
}

void readStage(const Reader& r, StageSpec& s) {
    r.requireObject({"axes", "scale", "limits_mm", "execution_error", "start_mm"});
    if (r.has("axes")) {
        const Reader a = r.child("axes");
        a.requireArray(3);
        for (std::size_t i = 0; i < 3; ++i) {
            const Reader ai = a.element(i);
            const Vector3d v = ai.vec3();
            if (v.norm() < 1e-9) ai.fail("zero axis");
            s.axes[i] = v.normalized();
        }
        for (std::size_t i = 1; i < 3; ++i)
            for (std::size_t k = 0; k < i; ++k)
                if (s.axes[i].cross(s.axes[k]).norm() < 1e-6)
                    a.element(i).fail("parallel to axes[" + std::to_string(k) + "]");
        Matrix3d A;
        A << s.axes[0], s.axes[1], s.axes[2];
        if (std::abs(A.determinant()) < 1e-6) a.element(2).fail("axes are coplanar");
    }
    if (r.has("scale")) {
        const Reader sc = r.child("scale");
        sc.requireArray(3);
        for (std::size_t i = 0; i < 3; ++i) s.scale[static_cast<int>(i)] = positive(sc.element(i));
    }
    if (r.has("limits_mm")) {
        const Reader l = r.child("limits_mm");
        l.requireArray(3);
        for (std::size_t i = 0; i < 3; ++i) s.limitsMm[i] = l.element(i).range();
    }
    if (r.has("execution_error")) s.executionError = nonNegative(r.child("execution_error"));
    if (r.has("start_mm")) s.startMm = r.child("start_mm").vec3();
    for (int i = 0; i < 3; ++i) {
        const Range& lim = s.limitsMm[static_cast<std::size_t>(i)];
        if (!lim.contains(s.startMm[i])) {
            const Reader where = r.has("start_mm") ? r.child("start_mm").element(static_cast<std::size_t>(i)) : r;
            where.fail("start " + significant(s.startMm[i], 10) + " outside the limits [" + significant(lim.min, 10) + ", " +
                       significant(lim.max, 10) + "] of axis " + std::to_string(i + 1));
        }
    }
}

void readRotationStage(const Reader& r, RotationStageSpec& s) {
    r.requireObject({"limits_deg", "scale", "execution_error", "start_deg"});
    if (r.has("limits_deg")) {
        const Reader l = r.child("limits_deg");
        l.requireObject({"alpha", "beta"});
        if (l.has("alpha")) s.alphaLimitsDeg = l.child("alpha").range();
        if (l.has("beta")) s.betaLimitsDeg = l.child("beta").range();
    }
    if (r.has("scale")) {
        const Reader sc = r.child("scale");
        sc.requireArray(2);
        s.scale[0] = positive(sc.element(0));
        s.scale[1] = positive(sc.element(1));
    }
    if (r.has("execution_error")) s.executionError = nonNegative(r.child("execution_error"));
    if (r.has("start_deg")) {
        const Reader st = r.child("start_deg");
        st.requireObject({"alpha", "beta"});
        if (st.has("alpha")) s.startAlphaDeg = st.child("alpha").number();
        if (st.has("beta")) s.startBetaDeg = st.child("beta").number();
    }
    auto check = [&](const char* name, double v, const Range& lim) {
        if (lim.contains(v)) return;
        const Reader where = r.has("start_deg") && r.child("start_deg").has(name)
                                 ? r.child("start_deg").child(name)
                                 : r;
        where.fail(std::string("start ") + significant(v, 10) + " outside the " + name + " limits [" +
                   significant(lim.min, 10) + ", " + significant(lim.max, 10) + "]");
    };
    check("alpha", s.startAlphaDeg, s.alphaLimitsDeg);
    check("beta", s.startBetaDeg, s.betaLimitsDeg);
}

void readNeedle(const Reader& r, NeedleSpec& n) {
    r.requireObject({"tip_mm", "base_mm"});
    if (r.has("tip_mm")) n.tipMm = r.child("tip_mm").vec3();
    if (r.has("base_mm")) n.baseMm = r.child("base_mm").vec3();
    if ((n.tipMm - n.baseMm).norm() < 1e-6)
        (r.has("base_mm") ? r.child("base_mm") : r).fail("needle tip and base coincide");
}

void readInsertion(const Reader& r, InsertionSpec& s) {
    r.requireObject({"limits_mm", "scale"});
    if (r.has("limits_mm")) {
        s.limitsMm = r.child("limits_mm").range();
        if (!s.limitsMm.contains(0.0))
            r.child("limits_mm").fail("the depth starts at 0, outside [" + significant(s.limitsMm.min, 10) +
                                      ", " + significant(s.limitsMm.max, 10) + "]");
    }
    if (r.has("scale")) s.scale = positive(r.child("scale"));
}

void readRobot(const Reader& r, RobotSpec& s) {
    r.requireObject({"base", "stage", "passive_arm", "rotation_stage", "needle", "sensor",
                     "insertion", "step_time_s"});
    if (r.has("base")) s.baseToTracker = readPose(r.child("base"));
    if (r.has("stage")) readStage(r.child("stage"), s.stage);
    if (r.has("passive_arm")) s.rcmToCarriage = readPose(r.child("passive_arm"));
    if (r.has("rotation_stage")) readRotationStage(r.child("rotation_stage"), s.rotationStage);
    if (r.has("needle")) readNeedle(r.child("needle"), s.needle);
    if (r.has("sensor")) s.sensorToRcm = readPose(r.child("sensor"));
    if (r.has("insertion")) readInsertion(r.child("insertion"), s.insertion);
    if (r.has("step_time_s")) s.stepTimeS = nonNegative(r.child("step_time_s"));
}

void readDistortion(const Reader& r, DistortionSpec& d) {
    r.requireObject({"position_rms_mm", "orientation_rms_deg", "correlation_length_mm", "volume_center_mm",
                     "volume_size_mm", "seed"});
    if (r.has("position_rms_mm")) d.positionRmsMm = nonNegative(r.child("position_rms_mm"));
    if (r.has("orientation_rms_deg")) d.orientationRmsDeg = nonNegative(r.child("orientation_rms_deg"));
    if (r.has("correlation_length_mm")) d.correlationLengthMm = positive(r.child("correlation_length_mm"));
    if (r.has("volume_center_mm")) d.volumeCenterMm = r.child("volume_center_mm").vec3();
    if (r.has("volume_size_mm")) d.volumeSizeMm = positive(r.child("volume_size_mm"));
    if (r.has("seed")) d.seed = r.child("seed").unsignedInteger();
}

void readMetal(const Reader& r, MetalSpec& m) {
    r.requireObject({"position_mm", "reference_distance_mm", "position_error_mm", "orientation_error_deg",
                     "orientation_axis", "core_radius_mm"});
    if (!r.has("position_mm")) r.fail("missing required key 'position_mm'");
    m.positionMm = r.child("position_mm").vec3();
    if (r.has("reference_distance_mm")) m.referenceDistanceMm = positive(r.child("reference_distance_mm"));
    if (r.has("position_error_mm")) m.positionErrorMm = nonNegative(r.child("position_error_mm"));
    if (r.has("orientation_error_deg")) m.orientationErrorDeg = nonNegative(r.child("orientation_error_deg"));
    if (r.has("orientation_axis")) {
        const Vector3d a = r.child("orientation_axis").vec3();
        if (a.norm() < 1e-9) r.child("orientation_axis").fail("zero axis");
        m.orientationAxis = a.normalized();
    }
    if (r.has("core_radius_mm")) m.coreRadiusMm = positive(r.child("core_radius_mm"));
}

void readTracker(const Reader& r, TrackerSpec& t) {
    r.requireObject({"preset", "position_rms_mm", "orientation_rms_deg", "rate_hz", "latency_ms",
                     "dropout_probability", "jitter_correlation_s", "distortion", "metal"});
    if (r.has("preset")) t.preset = r.child("preset").string();
    const TrackerPreset* p = findPreset(t.preset);
    if (!p) r.child("preset").fail("unknown preset '" + t.preset + "' (known: " + presetList() + ")");
    applyPreset(*p, t);
    if (r.has("position_rms_mm")) t.positionRmsMm = nonNegative(r.child("position_rms_mm"));
    if (r.has("orientation_rms_deg")) t.orientationRmsDeg = nonNegative(r.child("orientation_rms_deg"));
    if (r.has("rate_hz")) t.rateHz = positive(r.child("rate_hz"));
    if (r.has("latency_ms")) t.latencyMs = nonNegative(r.child("latency_ms"));
    if (r.has("dropout_probability")) t.dropoutProbability = r.child("dropout_probability").number();
    if (r.has("jitter_correlation_s")) t.jitterCorrelationS = nonNegative(r.child("jitter_correlation_s"));
    if (r.has("distortion")) {
        // Keys given override the preset's field (or the defaults when the preset has none).
        DistortionSpec d = t.distortion.value_or(DistortionSpec{});
        readDistortion(r.child("distortion"), d);
        t.distortion = d;
    }
    if (r.has("metal")) {
        MetalSpec m;
        readMetal(r.child("metal"), m);
        t.metal = m;
    }
}

int wholeNumber(const Reader& r) {
    const double v = r.number();
    if (v != std::floor(v)) r.fail("expected a whole number, got " + significant(v, 10));
    return static_cast<int>(v);
}

FaultSpec readFault(const Reader& r) {
    r.requireObject({"kind", "at_motion", "count", "size_mm", "size_s", "fraction"});
    if (!r.has("kind")) r.fail("missing required key 'kind'");
    const std::string name = r.child("kind").string();
    const std::optional<FaultSpec::Kind> kind = faultKindFromString(name);
    if (!kind) {
        std::string list;
        for (FaultSpec::Kind k : allFaultKinds())
            list += (list.empty() ? "" : ", ") + std::string(toString(k));
        r.child("kind").fail("unknown fault kind '" + name + "' (known: " + list + ")");
    }
    // Fields not given keep the fault catalogue's size for the kind.
    FaultSpec f = defaultFault(*kind);
    if (r.has("at_motion")) f.atMotion = wholeNumber(r.child("at_motion"));
    if (r.has("count")) f.count = wholeNumber(r.child("count"));
    if (r.has("size_mm")) f.sizeMm = r.child("size_mm").number();
    if (r.has("size_s")) f.sizeS = r.child("size_s").number();
    if (r.has("fraction")) f.fraction = r.child("fraction").number();
    return f;
}

void readFaults(const Reader& r, std::vector<FaultSpec>& faults) {
    if (!r.json().is_array()) r.fail("expected an array of faults, got " + r.typeName());
    if (r.json().size() > 16) r.fail("at most 16 faults, got " + std::to_string(r.json().size()));
    for (std::size_t i = 0; i < r.json().size(); ++i) faults.push_back(readFault(r.element(i)));
}

void readPlan(const Reader& r, PlanSpec& p) {
    r.requireObject({"entry_mm", "target_mm", "frame"});
    if (r.has("frame")) {
        const std::string f = r.child("frame").string();
        if (f == "world")
            p.frame = PlanFrame::World;
        else if (f == "tracker")
            p.frame = PlanFrame::Tracker;
        else
            r.child("frame").fail("expected \"world\" or \"tracker\", got '" + f + "'");
    }
    if (!r.has("entry_mm")) r.fail("missing required key 'entry_mm'");
    if (!r.has("target_mm")) r.fail("missing required key 'target_mm'");
    p.entryMm = r.child("entry_mm").vec3();
    p.targetMm = r.child("target_mm").vec3();
    if ((p.entryMm - p.targetMm).norm() < 1e-6) r.child("target_mm").fail("target equals the entry point");
}

Json rotationJson(const Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    double angle = radToDeg(aa.angle());
    Vector3d axis = aa.axis();
    if (std::abs(angle) < 1e-12) {
        angle = 0.0;
        axis = Vector3d::UnitZ();
    }
    // The reader normalises the axis, so write it with its largest component at +-1: a
    // hand-typed axis such as [0.1, -0.2, 1] comes back as typed.
    Eigen::Index big = 0;
    axis.cwiseAbs().maxCoeff(&big);
    axis /= std::abs(axis[big]);
    return Json{{"axis", {axis.x(), axis.y(), axis.z()}}, {"angle_deg", angle}};
}

Json vecJson(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json poseJson(const Pose& p) {
    return Json{{"translation_mm", vecJson(p.translation())}, {"rotation", rotationJson(p.linear())}};
}

Json rangeJson(const Range& r) { return Json::array({r.min, r.max}); }

// Pretty printing with arrays of scalars kept on one line, so files stay readable.
void prettyPrint(const Json& j, int indent, std::string& out) {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    const std::string padIn(static_cast<std::size_t>(indent + 2), ' ');
    if (j.is_object()) {
        if (j.empty()) {
            out += "{}";
            return;
        }
        out += "{\n";
        bool first = true;
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!first) out += ",\n";
            first = false;
            out += padIn + Json(it.key()).dump() + ": ";
            prettyPrint(it.value(), indent + 2, out);
        }
        out += "\n" + pad + "}";
    } else if (j.is_array()) {
        bool scalars = true;
        for (const auto& e : j)
            if (e.is_structured()) scalars = false;
        bool shortArrays = !scalars;
        for (const auto& e : j)
            if (!(e.is_array() && e.size() <= 3)) shortArrays = false;
        if (scalars || shortArrays) {
            out += "[";
            for (std::size_t i = 0; i < j.size(); ++i) {
                if (i) out += ", ";
                prettyPrint(j[i], indent, out);
            }
            out += "]";
            return;
        }
        out += "[\n";
        for (std::size_t i = 0; i < j.size(); ++i) {
            if (i) out += ",\n";
            out += padIn;
            prettyPrint(j[i], indent + 2, out);
        }
        out += "\n" + pad + "]";
    } else if (j.is_number_float()) {
        // 12 significant digits: exact for every value typed by hand, and 1e-12 relative for
        // computed ones (axis-angle from a matrix), which keeps exported files readable.
        char buf[32];
        const double v = j.get<double>();
        std::snprintf(buf, sizeof buf, "%.12g", v == 0.0 ? 0.0 : v);
        out += buf;
    } else {
        out += j.dump();
    }
}

std::string resourceDir() {
    if (const char* env = std::getenv("VRCM_RESOURCE_DIR"); env && *env) return env;
    return VRCM_RESOURCE_DIR;
}

}  // namespace

const char* toString(PlanFrame f) { return f == PlanFrame::Tracker ? "tracker" : "world"; }

Scenario parseScenario(const std::string& jsonText, const std::string& origin) {
    const Json j = parseStrictJson(jsonText, origin).value();
    Scenario s;
    const Reader top(j, "", origin);
    top.requireObject({"name", "seed", "robot", "tracker", "plan", "faults"});
    if (!top.has("name")) top.fail("missing required key 'name'");
    s.name = top.child("name").string();
    if (s.name.empty()) top.child("name").fail("must not be empty");
    if (top.has("seed")) s.seed = top.child("seed").unsignedInteger();
    if (top.has("robot")) readRobot(top.child("robot"), s.robot);
    {
        // The tracker block is optional; its preset defaults still apply.
        const Json empty = Json::object();
        const Reader tr = top.has("tracker") ? top.child("tracker") : Reader(empty, "tracker", origin);
        readTracker(tr, s.tracker);
    }
    if (!top.has("plan")) top.fail("missing required key 'plan'");
    readPlan(top.child("plan"), s.plan);
    if (top.has("faults")) readFaults(top.child("faults"), s.faults);
    return s;
}

Scenario loadScenario(const std::string& nameOrPath) {
    namespace fs = std::filesystem;
    fs::path path;
    std::error_code ec;
    const bool looksLikePath = nameOrPath.find('/') != std::string::npos ||
                               (nameOrPath.size() > 5 &&
                                nameOrPath.compare(nameOrPath.size() - 5, 5, ".json") == 0);
    if (looksLikePath || fs::is_regular_file(nameOrPath, ec)) {
        path = nameOrPath;
    } else {
        path = fs::path(resourceDir()) / "scenarios" / (nameOrPath + ".json");
        if (!fs::is_regular_file(path, ec)) {
            std::string list;
            for (const auto& n : builtinScenarioNames()) list += (list.empty() ? "" : ", ") + n;
            throw Failure(ErrorKind::BadInput, "scenario '" + nameOrPath +
                                "': no such file and no built-in scenario of that name (built-in: " +
                                list + ")");
        }
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Failure(ErrorKind::Io, path.string() + ": cannot open file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Failure(ErrorKind::Io, path.string() + ": read error");
    return parseScenario(text.str(), path.string());
}

namespace {
// The document scenarioToJson writes, every field filled in.
Json scenarioDocument(const Scenario& s) {
    const RobotSpec& r = s.robot;
    Json axes = Json::array();
    Json limits = Json::array();
    for (std::size_t i = 0; i < 3; ++i) {
        axes.push_back(vecJson(r.stage.axes[i]));
        limits.push_back(rangeJson(r.stage.limitsMm[i]));
    }
    Json j;
    j["name"] = s.name;
    j["seed"] = s.seed;
    j["robot"] = Json{
        {"base", poseJson(r.baseToTracker)},
        {"stage", Json{{"axes", axes},
                       {"scale", vecJson(r.stage.scale)},
                       {"limits_mm", limits},
                       {"execution_error", r.stage.executionError},
                       {"start_mm", vecJson(r.stage.startMm)}}},
        {"passive_arm", poseJson(r.rcmToCarriage)},
        {"rotation_stage",
         Json{{"limits_deg", Json{{"alpha", rangeJson(r.rotationStage.alphaLimitsDeg)},
                                  {"beta", rangeJson(r.rotationStage.betaLimitsDeg)}}},
              {"scale", Json::array({r.rotationStage.scale[0], r.rotationStage.scale[1]})},
              {"execution_error", r.rotationStage.executionError},
              {"start_deg", Json{{"alpha", r.rotationStage.startAlphaDeg},
                                 {"beta", r.rotationStage.startBetaDeg}}}}},
        {"needle", Json{{"tip_mm", vecJson(r.needle.tipMm)}, {"base_mm", vecJson(r.needle.baseMm)}}},
        {"sensor", poseJson(r.sensorToRcm)},
        {"insertion", Json{{"limits_mm", rangeJson(r.insertion.limitsMm)}, {"scale", r.insertion.scale}}},
        {"step_time_s", r.stepTimeS}};
    j["tracker"] = Json{{"preset", s.tracker.preset},
                        {"position_rms_mm", s.tracker.positionRmsMm},
                        {"orientation_rms_deg", s.tracker.orientationRmsDeg},
                        {"rate_hz", s.tracker.rateHz},
                        {"latency_ms", s.tracker.latencyMs},
                        {"dropout_probability", s.tracker.dropoutProbability}};
    // The error-model extensions are written only when they are in use, so a scenario of
    // today's presets exports (and hashes) exactly as before they existed.
    if (s.tracker.jitterCorrelationS > 0) j["tracker"]["jitter_correlation_s"] = s.tracker.jitterCorrelationS;
    if (const std::optional<DistortionSpec>& d = s.tracker.distortion) {
        Json dj{{"position_rms_mm", d->positionRmsMm},
                {"orientation_rms_deg", d->orientationRmsDeg},
                {"correlation_length_mm", d->correlationLengthMm},
                {"volume_center_mm", vecJson(d->volumeCenterMm)},
                {"volume_size_mm", d->volumeSizeMm}};
        if (d->seed) dj["seed"] = *d->seed;
        j["tracker"]["distortion"] = dj;
    }
    if (const std::optional<MetalSpec>& m = s.tracker.metal) {
        j["tracker"]["metal"] = Json{{"position_mm", vecJson(m->positionMm)},
                                     {"reference_distance_mm", m->referenceDistanceMm},
                                     {"position_error_mm", m->positionErrorMm},
                                     {"orientation_error_deg", m->orientationErrorDeg},
                                     {"orientation_axis", vecJson(m->orientationAxis)},
                                     {"core_radius_mm", m->coreRadiusMm}};
    }
    j["plan"] = Json{{"entry_mm", vecJson(s.plan.entryMm)}, {"target_mm", vecJson(s.plan.targetMm)}};
    if (s.plan.frame != PlanFrame::World) j["plan"]["frame"] = toString(s.plan.frame);
    if (!s.faults.empty()) {
        // Every field, whether the kind uses it or not: a re-read gives the same faults.
        Json faults = Json::array();
        for (const FaultSpec& f : s.faults) {
            faults.push_back(Json{{"kind", toString(f.kind)},
                                  {"at_motion", f.atMotion},
                                  {"count", f.count},
                                  {"size_mm", f.sizeMm},
                                  {"size_s", f.sizeS},
                                  {"fraction", f.fraction}});
        }
        j["faults"] = faults;
    }
    return j;
}
}  // namespace

std::string scenarioToJson(const Scenario& s) {
    std::string out;
    prettyPrint(scenarioDocument(s), 0, out);
    return out + "\n";
}

const std::vector<ScenarioFieldRange>& scenarioFieldRanges() { return kRanges; }

namespace {
// Every number in a document, with its path, through the ranges table.
void checkNumbers(const Json& j, const std::string& path, const std::string& origin) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) checkNumbers(it.value(), jsonPathJoin(path, it.key()), origin);
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i) checkNumbers(j[i], jsonPathIndex(path, i), origin);
    } else if (j.is_number()) {
        if (path == "seed" || path == "tracker.distortion.seed") return;  // integers, read as such
        const Reader r(j, path, origin);
        r.inRange(r.finiteNumber());
    }
}
}  // namespace

Status checkScenarioRanges(const Scenario& s) {
    try {
        // The writer's document holds every field, as the struct has it (NaN included).
        checkNumbers(scenarioDocument(s), "", "scenario '" + s.name + "'");
    } catch (const Failure& f) {
        return Status::failure(f.error());
    }
    return Status::success();
}

std::vector<std::string> builtinScenarioNames() {
    namespace fs = std::filesystem;
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(fs::path(resourceDir()) / "scenarios", ec), end; !ec && it != end;
         it.increment(ec)) {
        if (it->path().extension() == ".json") names.push_back(it->path().stem().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

std::vector<std::string> trackerPresetNames() {
    std::vector<std::string> names;
    for (const auto& p : kPresets) names.push_back(p.name);
    return names;
}

TrackerSpec trackerPreset(const std::string& name) {
    const TrackerPreset* p = findPreset(name);
    if (!p) throw Failure(ErrorKind::BadInput, "unknown tracker preset '" + name + "' (known: " + presetList() + ")");
    TrackerSpec t;
    applyPreset(*p, t);
    return t;
}

std::string scenarioHash(const std::string& scenarioJson) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : scenarioJson) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace vrcm
