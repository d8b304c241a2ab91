#include "devices/phantom/Phantom.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>

#include <Eigen/Geometry>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/StrictJson.h"

namespace vrcm {

namespace {

constexpr double kWidthMm = 180.0;   // R-L
constexpr double kLengthMm = 160.0;  // S-I
constexpr double kMarginMm = 10.0;
const Vector3d kBoxCentreRas(10.0, -15.0, -120.0);
const Vector3d kEntryOffset(12.0, 0.0, -8.0);  // from the anterior face's centre

// Fraction of a voxel inside a surface at signed distance x (positive inside), the voxel
// extending h across it: a linear ramp over the voxel's extent.
double inside(double x, double h) { return std::clamp(0.5 + x / h, 0.0, 1.0); }

}  // namespace

Result<PhantomDesign> designPhantom(const Scenario& s, const PhantomOptions& o) {
    for (int a = 0; a < 3; ++a)
        if (!(o.spacingMm[a] >= 0.2 && o.spacingMm[a] <= 5.0))
            return Error{ErrorKind::BadInput, format("phantom: voxel spacing %s mm is outside 0.2-5 mm",
                                                     shortest(o.spacingMm[a]).c_str())};
    if (!(o.obliqueDeg >= 0.0 && o.obliqueDeg <= 60.0))
        return Error{ErrorKind::BadInput, "phantom: the obliquity must be 0-60 degrees"};
    if (!(o.noiseHu >= 0.0 && o.noiseHu <= 200.0))
        return Error{ErrorKind::BadInput, "phantom: the noise must be 0-200 HU"};

    PhantomDesign d;
    d.scenario = s.name;
    d.options = o;
    const Vector3d path = s.plan.targetMm - s.plan.entryMm;
    const double depth = path.norm();
    const double shallowest = d.skinMm + d.fatMm + d.lesionRadiusMm + 5.0;
    if (!(depth >= shallowest))
        return Error{ErrorKind::BadInput,
                     format("phantom: the plan's target is %.1f mm from the entry; the phantom's skin, fat and lesion "
                            "need at least %.1f mm",
                            depth, shallowest)};
    const double height = std::ceil(std::max(100.0, depth + d.lesionRadiusMm + 25.0) / 5.0) * 5.0;
    if (height > 400.0)
        return Error{ErrorKind::BadInput, format("phantom: the plan is %.1f mm deep; the phantom is at most 400 mm deep "
                                                 "(target within 370 mm of the entry)",
                                                 depth)};
    d.boxCentreRas = kBoxCentreRas;
    d.boxSizeMm = Vector3d(kWidthMm, height, kLengthMm);
    const double top = height / 2.0;
    d.entryRas = kBoxCentreRas + kEntryOffset + Vector3d(0.0, top, 0.0);
    d.targetRas = d.entryRas - Vector3d(0.0, depth, 0.0);
    d.lesionCentreRas = d.targetRas;
    const double hw = kWidthMm / 2.0, hl = kLengthMm / 2.0;
    const Vector3d rel[] = {{-60, top, -50},     {55, top, -45},      {50, top, 55},      {-45, top, 60},
                            {hw, top - 30, 15},  {-hw, top - 45, -20}, {-5, top - 25, hl}};
    for (std::size_t i = 0; i < std::size(rel); ++i)
        d.fiducials.push_back({"F-" + std::to_string(i + 1), kBoxCentreRas + rel[i]});

    // Placement: image anterior -> entry - target; image right -> tracker x made perpendicular.
    const Vector3d up = -path / depth;
    Vector3d right = Vector3d::UnitX() - Vector3d::UnitX().dot(up) * up;
    if (right.norm() < 0.1) right = Vector3d::UnitY() - Vector3d::UnitY().dot(up) * up;
    right.normalize();
    Matrix3d R;
    R.col(0) = right;
    R.col(1) = up;
    R.col(2) = right.cross(up);
    d.imageToTracker = makePose(R, s.plan.targetMm - R * d.targetRas);

    // The acquisition grid, covering the box plus the margin.
    const Matrix3d Q = rotationFromAxisAngleDeg(Vector3d(1.0, 0.5, 0.25), o.obliqueDeg);
    Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    const Vector3d half = d.boxSizeMm / 2.0 + Vector3d::Constant(kMarginMm);
    for (int c = 0; c < 8; ++c) {
        const Vector3d corner = kBoxCentreRas + Vector3d((c & 1) ? half.x() : -half.x(), (c & 2) ? half.y() : -half.y(),
                                                         (c & 4) ? half.z() : -half.z());
        const Vector3d g = Q.transpose() * rasToLps(corner);
        lo = lo.cwiseMin(g);
        hi = hi.cwiseMax(g);
    }
    d.grid.directionLps = Q;
    d.grid.spacingMm = o.spacingMm;
    for (int a = 0; a < 3; ++a)
        d.grid.size[static_cast<std::size_t>(a)] = static_cast<int>(std::ceil((hi[a] - lo[a]) / o.spacingMm[a])) + 1;
    d.grid.originLps = Q * lo;
    d.grid.source.format = "phantom";
    d.grid.source.modality = "CT";
    d.grid.source.storedType = PixelType::Int16;
    return d;
}

Volume renderPhantom(const PhantomDesign& d) {
    Volume v = d.grid;
    v.voxels.assign(v.voxelCount(), 0.0f);
    const Matrix3d& Q = v.directionLps;
    const Vector3d& sp = v.spacingMm;
    // Extent of a voxel across a plane of normal n (LPS): sum over grid axes of |n . axis| s.
    auto extent = [&](const Vector3d& nLps) {
        return std::abs(nLps.dot(Q.col(0))) * sp[0] + std::abs(nLps.dot(Q.col(1))) * sp[1] +
               std::abs(nLps.dot(Q.col(2))) * sp[2];
    };
    const Vector3d faceExtent(extent(Vector3d::UnitX()), extent(Vector3d::UnitY()), extent(Vector3d::UnitZ()));
    const double reach = sp.maxCoeff() * 2.0;
    const Vector3d half = d.boxSizeMm / 2.0;
    const PhantomHu& hu = d.hu;
    std::mt19937_64 rng(d.options.seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
    std::normal_distribution<double> noise(0.0, 1.0);

    auto sphere = [&](const Vector3d& ras, const Vector3d& centre, double radius, double value, double base) {
        const Vector3d r = ras - centre;
        const double dist = r.norm();
        if (dist > radius + reach) return base;
        if (dist < radius - reach) return value;
        const Vector3d nLps = rasToLps(dist > 0 ? Vector3d(r / dist) : Vector3d::UnitX());
        const double f = inside(radius - dist, extent(nLps));
        return base * (1.0 - f) + value * f;
    };

    std::size_t at = 0;
    for (int k = 0; k < v.size[2]; ++k)
        for (int j = 0; j < v.size[1]; ++j)
            for (int i = 0; i < v.size[0]; ++i, ++at) {
                const Vector3d ras = lpsToRas(v.ijkToLps(Vector3d(i, j, k)));
                const Vector3d local = ras - d.boxCentreRas;
                // Depth below the nearest face (negative outside) and the voxel's extent across it.
                int face = 0;
                double depth = std::numeric_limits<double>::infinity();
                for (int a = 0; a < 3; ++a) {
                    const double da = half[a] - std::abs(local[a]);
                    if (da < depth) {
                        depth = da;
                        face = a;
                    }
                }
                const double h = faceExtent[face];
                double value = hu.air + (hu.skin - hu.air) * inside(depth, h) +
                               (hu.fat - hu.skin) * inside(depth - d.skinMm, h) +
                               (hu.tissue - hu.fat) * inside(depth - d.skinMm - d.fatMm, h);
                value = sphere(ras, d.lesionCentreRas, d.lesionRadiusMm, hu.lesion, value);
                for (const PhantomFiducial& f : d.fiducials)
                    value = sphere(ras, f.ras, d.fiducialRadiusMm, hu.fiducial, value);
                if (d.options.noiseHu > 0) value += d.options.noiseHu * noise(rng);
                v.voxels[at] = static_cast<float>(value);
            }
    v.source.description = "vrcm phantom (" + d.scenario + ")";
    return v;
}

std::vector<Vector3d> touchFiducials(const PhantomDesign& d, double touchErrorRmsMm, unsigned long long seed) {
    std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ULL + 0x70C4);
    std::normal_distribution<double> g(0.0, 1.0);
    const double sigma = touchErrorRmsMm / std::sqrt(3.0);
    std::vector<Vector3d> out;
    for (const PhantomFiducial& f : d.fiducials) {
        const Vector3d e(g(rng), g(rng), g(rng));
        out.push_back(d.imageToTracker * f.ras + sigma * e);
    }
    return out;
}

}  // namespace vrcm

namespace vrcm {

std::vector<Vector3d> fiducialsInTracker(const PhantomDesign& d) {
    std::vector<Vector3d> out;
    out.reserve(d.fiducials.size());
    for (const PhantomFiducial& f : d.fiducials) out.push_back(d.imageToTracker * f.ras);
    return out;
}

namespace {

using Json = StrictJsonValue;

// Reads the manifest's members, the first problem kept (later reads are no-ops).
struct ManifestReader {
    std::string origin;
    std::optional<Error> error;

    const Json* at(const Json& parent, const std::string& path, const char* key) {
        if (error) return nullptr;
        if (!parent.is_object() || !parent.contains(key)) {
            fail(jsonPathJoin(path, key), "missing");
            return nullptr;
        }
        return &parent[key];
    }
    void fail(const std::string& path, const std::string& what) {
        if (!error) error = Error{ErrorKind::BadInput, origin + ": " + path + ": " + what};
    }
    double number(const Json& parent, const std::string& path, const char* key) {
        const Json* v = at(parent, path, key);
        if (!v) return 0.0;
        if (!v->is_number() || !std::isfinite(v->get<double>())) {
            fail(jsonPathJoin(path, key), "expected a finite number");
            return 0.0;
        }
        return v->get<double>();
    }
    std::string text(const Json& parent, const std::string& path, const char* key) {
        const Json* v = at(parent, path, key);
        if (!v) return {};
        if (!v->is_string()) {
            fail(jsonPathJoin(path, key), "expected a string");
            return {};
        }
        return v->get<std::string>();
    }
    Vector3d vec(const Json& parent, const std::string& path, const char* key) {
        const Json* v = at(parent, path, key);
        Vector3d out = Vector3d::Zero();
        if (!v) return out;
        if (!v->is_array() || v->size() != 3) {
            fail(jsonPathJoin(path, key), "expected 3 numbers");
            return out;
        }
        for (std::size_t i = 0; i < 3; ++i) {
            if (!(*v)[i].is_number() || !std::isfinite((*v)[i].get<double>())) {
                fail(jsonPathJoin(path, key), "expected 3 finite numbers");
                return Vector3d::Zero();
            }
            out[static_cast<int>(i)] = (*v)[i].get<double>();
        }
        return out;
    }
    const Json& object(const Json& parent, const std::string& path, const char* key) {
        static const Json empty = Json::object();
        const Json* v = at(parent, path, key);
        if (!v) return empty;
        if (!v->is_object()) {
            fail(jsonPathJoin(path, key), "expected an object");
            return empty;
        }
        return *v;
    }
};

}  // namespace

Result<PhantomDesign> parsePhantomManifest(const std::string& text, const std::string& origin) {
    Result<Json> parsed = parseStrictJson(text, origin);
    if (!parsed) return parsed.error();
    const Json& j = *parsed;
    ManifestReader m{origin, std::nullopt};
    if (!j.is_object())
        return Error{ErrorKind::BadInput,
                     origin + ": expected a JSON object (a vrcm phantom.json)"};
    PhantomDesign d;
    d.scenario = m.text(j, "", "scenario");
    const Json* seed = m.at(j, "", "seed");
    if (seed && !seed->is_number_unsigned()) m.fail("seed", "expected a non-negative integer");
    if (seed && seed->is_number_unsigned()) d.options.seed = seed->get<unsigned long long>();
    const Json& opts = m.object(j, "", "options");
    d.options.obliqueDeg = m.number(opts, "options", "oblique_deg");
    d.options.spacingMm = m.vec(opts, "options", "spacing_mm");
    d.options.noiseHu = m.number(opts, "options", "noise_hu");
    const Json& hu = m.object(j, "", "hu");
    d.hu.air = m.number(hu, "hu", "air");
    d.hu.skin = m.number(hu, "hu", "skin");
    d.hu.fat = m.number(hu, "hu", "fat");
    d.hu.tissue = m.number(hu, "hu", "tissue");
    d.hu.lesion = m.number(hu, "hu", "lesion");
    d.hu.fiducial = m.number(hu, "hu", "fiducial");
    const Json& box = m.object(j, "", "box");
    d.boxCentreRas = m.vec(box, "box", "centre_ras_mm");
    d.boxSizeMm = m.vec(box, "box", "size_mm");
    d.skinMm = m.number(box, "box", "skin_mm");
    d.fatMm = m.number(box, "box", "fat_mm");
    const Json& lesion = m.object(j, "", "lesion");
    d.lesionCentreRas = m.vec(lesion, "lesion", "centre_ras_mm");
    d.lesionRadiusMm = m.number(lesion, "lesion", "radius_mm");
    d.fiducialRadiusMm = m.number(j, "", "fiducial_radius_mm");
    if (const Json* fid = m.at(j, "", "fiducials")) {
        if (!fid->is_array()) m.fail("fiducials", "expected an array");
        for (std::size_t i = 0; fid->is_array() && i < fid->size(); ++i) {
            const std::string path = jsonPathIndex("fiducials", i);
            PhantomFiducial f;
            f.label = m.text((*fid)[i], path, "label");
            f.ras = m.vec((*fid)[i], path, "ras_mm");
            d.fiducials.push_back(f);
        }
    }
    const Json& plan = m.object(j, "", "plan");
    d.entryRas = m.vec(plan, "plan", "entry_ras_mm");
    d.targetRas = m.vec(plan, "plan", "target_ras_mm");
    const Json& pose = m.object(j, "", "image_to_tracker");
    const Vector3d t = m.vec(pose, "image_to_tracker", "translation_mm");
    const Json& rot = m.object(pose, "image_to_tracker", "rotation");
    const Vector3d axis = m.vec(rot, "image_to_tracker.rotation", "axis");
    const double angleDeg = m.number(rot, "image_to_tracker.rotation", "angle_deg");
    if (!m.error && axis.norm() == 0.0 && angleDeg != 0.0)
        m.fail("image_to_tracker.rotation.axis", "a zero axis with a non-zero angle");
    const Matrix3d R = axis.norm() > 0.0
                           ? Matrix3d(Eigen::AngleAxisd(degToRad(angleDeg), axis.normalized()))
                           : Matrix3d::Identity();
    d.imageToTracker = makePose(R, t);
    const Json& grid = m.object(j, "", "grid");
    d.grid.spacingMm = m.vec(grid, "grid", "spacing_mm");
    if (const Json* size = m.at(grid, "grid", "size")) {
        if (!size->is_array() || size->size() != 3) m.fail("grid.size", "expected 3 integers");
        for (std::size_t i = 0; !m.error && i < 3; ++i) {
            if (!(*size)[i].is_number_unsigned() || (*size)[i].get<unsigned long long>() > 100000)
                m.fail("grid.size", "expected 3 integers 0-100000");
            else
                d.grid.size[i] = static_cast<int>((*size)[i].get<unsigned long long>());
        }
    }
    if (const Json* ijk = m.at(grid, "grid", "ijk_to_lps")) {
        Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
        if (!ijk->is_array() || ijk->size() != 4)
            m.fail("grid.ijk_to_lps", "expected a 4x4 matrix");
        for (std::size_t r = 0; !m.error && r < 4; ++r) {
            const Json& row = (*ijk)[r];
            if (!row.is_array() || row.size() != 4) {
                m.fail("grid.ijk_to_lps", "expected a 4x4 matrix");
                break;
            }
            for (std::size_t c = 0; c < 4; ++c) {
                if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
                    m.fail("grid.ijk_to_lps", "expected a 4x4 matrix of finite numbers");
                    break;
                }
                M(static_cast<int>(r), static_cast<int>(c)) = row[c].get<double>();
            }
        }
        if (!m.error) {
            for (int c = 0; c < 3; ++c) {
                const double s = d.grid.spacingMm[c];
                if (!(s > 0.0)) {
                    m.fail("grid.spacing_mm", "expected positive spacings");
                    break;
                }
                d.grid.directionLps.col(c) = M.block<3, 1>(0, c) / s;
            }
            d.grid.originLps = M.block<3, 1>(0, 3);
        }
    }
    if (m.error) return *m.error;
    if (!(d.lesionRadiusMm > 0.0))
        return Error{ErrorKind::BadInput,
                     origin + ": lesion.radius_mm: expected a positive number"};
    if (d.fiducials.empty())
        return Error{ErrorKind::BadInput, origin + ": fiducials: the phantom has none"};
    return d;
}

Result<PhantomDesign> readPhantomManifest(const std::string& path) {
    std::error_code ec;
    const bool folder = std::filesystem::is_directory(path, ec);
    const std::string file =
        folder ? (std::filesystem::path(path) / "phantom.json").string() : path;
    Result<std::string> text = readTextFile(file);
    if (!text) return text.error();
    return parsePhantomManifest(*text, file);
}

}  // namespace vrcm
