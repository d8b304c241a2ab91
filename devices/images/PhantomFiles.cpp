#include "devices/images/PhantomFiles.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <unistd.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"
#include "devices/images/VolumeIo.h"

namespace vrcm {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

Json vec(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json poseJson(const Pose& p) {
    const Eigen::AngleAxisd aa(p.linear());
    const bool none = std::abs(aa.angle()) < 1e-15;
    return Json{{"translation_mm", vec(p.translation())},
                {"rotation", {{"axis", none ? vec(Vector3d::UnitX()) : vec(aa.axis())},
                              {"angle_deg", none ? 0.0 : radToDeg(aa.angle())}}}};
}

// FNV-1a, 64 bits, from a chosen offset basis.
std::uint64_t fnv(const std::string& s, std::uint64_t h) {
    for (unsigned char c : s) {
        h ^= c;
        h *= 0x100000001B3ULL;
    }
    return h;
}

// "2.25." followed by the decimal value of a 128-bit number (ISO/IEC 9834-8 UUID-derived UID).
std::string uid(const std::string& key) {
    const std::uint64_t hi = fnv(key, 0xCBF29CE484222325ULL), lo = fnv(key + "#", 0x84222325CBF29CE4ULL);
    std::array<std::uint32_t, 4> limb{static_cast<std::uint32_t>(hi >> 32), static_cast<std::uint32_t>(hi),
                                      static_cast<std::uint32_t>(lo >> 32), static_cast<std::uint32_t>(lo)};
    std::string digits;
    auto zero = [&] { return limb[0] == 0 && limb[1] == 0 && limb[2] == 0 && limb[3] == 0; };
    do {
        std::uint64_t rem = 0;
        for (std::uint32_t& l : limb) {
            const std::uint64_t cur = (rem << 32) | l;
            l = static_cast<std::uint32_t>(cur / 10);
            rem = cur % 10;
        }
        digits.insert(digits.begin(), static_cast<char>('0' + rem));
    } while (!zero());
    return "2.25." + digits;
}

std::string designKey(const PhantomDesign& d) {
    const PhantomOptions& o = d.options;
    return "vrcm-phantom|" + d.scenario + "|" + std::to_string(o.seed) + "|" + shortest(o.obliqueDeg) + "|" +
           shortest(o.spacingMm.x()) + "," + shortest(o.spacingMm.y()) + "," + shortest(o.spacingMm.z()) + "|" +
           shortest(o.noiseHu);
}

Markups fiducialMarkups(const PhantomDesign& d) {
    Markups m;
    m.type = "Fiducial";
    m.name = "F";
    for (const PhantomFiducial& f : d.fiducials) {
        MarkupsPoint p;
        p.label = f.label;
        p.ras = f.ras;
        m.points.push_back(p);
    }
    return m;
}

}  // namespace

std::string phantomManifestJson(const PhantomDesign& d, double touchErrorRmsMm) {
    const PhantomFileNames names;
    const std::vector<Vector3d> touched = touchFiducials(d, touchErrorRmsMm, d.options.seed);
    Json fiducials = Json::array();
    for (std::size_t i = 0; i < d.fiducials.size(); ++i)
        fiducials.push_back(Json{{"label", d.fiducials[i].label},
                                 {"ras_mm", vec(d.fiducials[i].ras)},
                                 {"tracker_mm", vec(d.imageToTracker * d.fiducials[i].ras)},
                                 {"touched_mm", vec(touched[i])}});
    Json ijk = Json::array();
    const Eigen::Matrix4d m = d.grid.ijkToLps();
    for (int r = 0; r < 4; ++r) ijk.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
    const PhantomHu& hu = d.hu;
    Json j{{"scenario", d.scenario},
           {"seed", d.options.seed},
           {"options",
            {{"oblique_deg", d.options.obliqueDeg},
             {"spacing_mm", vec(d.options.spacingMm)},
             {"noise_hu", d.options.noiseHu},
             {"touch_error_rms_mm", touchErrorRmsMm}}},
           {"hu",
            {{"air", hu.air}, {"skin", hu.skin}, {"fat", hu.fat}, {"tissue", hu.tissue}, {"lesion", hu.lesion},
             {"fiducial", hu.fiducial}}},
           {"box",
            {{"centre_ras_mm", vec(d.boxCentreRas)},
             {"size_mm", vec(d.boxSizeMm)},
             {"skin_mm", d.skinMm},
             {"fat_mm", d.fatMm}}},
           {"lesion",
            {{"centre_ras_mm", vec(d.lesionCentreRas)},
             {"centre_mm", vec(d.imageToTracker * d.lesionCentreRas)},
             {"radius_mm", d.lesionRadiusMm}}},
           {"fiducial_radius_mm", d.fiducialRadiusMm},
           {"fiducials", fiducials},
           {"plan",
            {{"entry_ras_mm", vec(d.entryRas)},
             {"target_ras_mm", vec(d.targetRas)},
             {"entry_mm", vec(d.imageToTracker * d.entryRas)},
             {"target_mm", vec(d.imageToTracker * d.targetRas)}}},
           {"image_to_tracker", poseJson(d.imageToTracker)},
           {"grid",
            {{"size", Json::array({d.grid.size[0], d.grid.size[1], d.grid.size[2]})},
             {"spacing_mm", vec(d.grid.spacingMm)},
             {"ijk_to_lps", ijk},
             {"obliquity_deg", d.grid.obliquityDeg()}}},
           {"files",
            {{"nrrd", names.nrrd},
             {"nifti", names.nifti},
             {"dicom", names.dicom},
             {"fiducials", names.fiducials},
             {"plan", names.plan},
             {"tracker_fiducials", names.trackerFiducials},
             {"image_to_tracker", names.imageToTracker}}}};
    return j.dump(2) + "\n";
}

Status writePhantomFiles(const PhantomDesign& d, const Volume& volume, const std::string& folder,
                         double touchErrorRmsMm) {
    fs::path target = fs::path(folder).lexically_normal();
    if (target.has_filename() == false) target = target.parent_path();
    if (target.empty() || target.filename() == "." || target.filename() == "..")
        return Status::badInput("--out '" + folder + "': name a folder for the phantom");
    const PhantomFileNames names;
    std::error_code ec;
    const bool exists = fs::exists(target, ec);
    if (exists) {
        if (!fs::is_directory(target, ec)) return Status::badInput(folder + ": exists and is not a folder");
        if (!fs::is_empty(target, ec) && !fs::exists(target / names.manifest, ec))
            return Status::badInput(folder + ": the folder exists and holds other files (not a vrcm phantom)");
    }
    fs::path parent = target.parent_path();
    if (parent.empty()) parent = ".";
    const std::string pid = std::to_string(static_cast<long>(::getpid()));
    const fs::path tmp = parent / ("." + target.filename().string() + ".partial-" + pid);
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    if (ec) return Status::failure(ErrorKind::Io, "cannot create '" + tmp.string() + "'");

    auto fail = [&](Status s) {
        std::error_code e2;
        fs::remove_all(tmp, e2);
        return s;
    };
    if (Status s = writeVolume(volume, (tmp / names.nrrd).string(), PixelType::Int16); !s) return fail(s);
    if (Status s = writeVolume(volume, (tmp / names.nifti).string(), PixelType::Int16); !s) return fail(s);
    const std::string key = designKey(d);
    DicomSeriesWriteOptions dicom;
    dicom.patientId = "VRCM-PHANTOM-" + d.scenario;
    dicom.studyUid = uid(key + "|study");
    dicom.seriesUid = uid(key + "|series");
    dicom.frameOfReferenceUid = uid(key + "|frame-of-reference");
    dicom.instanceUidRoot = uid(key + "|instance");
    dicom.seriesDescription = "vrcm phantom CT (" + d.scenario + ")";
    if (Status s = writeDicomSeries(volume, (tmp / names.dicom).string(), dicom); !s) return fail(s);
    if (Status s = writeMarkupsFile((tmp / names.fiducials).string(), fiducialMarkups(d)); !s) return fail(s);
    if (Status s = writeMarkupsFile((tmp / names.plan).string(), markupsFromImagePlan({d.entryRas, d.targetRas})); !s)
        return fail(s);
    Markups touched = fiducialMarkups(d);
    touched.name = "TrackerF";
    touched.coordinates = MarkupsCoordinates::RAS;  // tracker coordinates, as Slicer's world shows them
    const std::vector<Vector3d> t = touchFiducials(d, touchErrorRmsMm, d.options.seed);
    for (std::size_t i = 0; i < t.size(); ++i) {
        touched.points[i].ras = t[i];
        touched.points[i].description = "touched with a tracked pointer (simulated, error " +
                                        shortest(touchErrorRmsMm) + " mm RMS)";
    }
    if (Status s = writeMarkupsFile((tmp / names.trackerFiducials).string(), touched); !s) return fail(s);
    if (Status s = writeRigidTransformFile((tmp / names.imageToTracker).string(), d.imageToTracker,
                                           {"vrcm phantom: true ImageToTracker of scenario " + d.scenario +
                                            " (image RAS to tracker)"});
        !s)
        return fail(s);
    if (Status s = writeFileAtomically((tmp / names.manifest).string(), phantomManifestJson(d, touchErrorRmsMm)); !s)
        return fail(s);

    if (exists) {
        const fs::path old = parent / ("." + target.filename().string() + ".old-" + pid);
        fs::remove_all(old, ec);
        fs::rename(target, old, ec);
        if (ec) return fail(Status::failure(ErrorKind::Io, "cannot replace '" + folder + "'"));
        fs::rename(tmp, target, ec);
        if (ec) {
            std::error_code e2;
            fs::rename(old, target, e2);
            return fail(Status::failure(ErrorKind::Io, "cannot replace '" + folder + "'"));
        }
        fs::remove_all(old, ec);
    } else {
        fs::rename(tmp, target, ec);
        if (ec) return fail(Status::failure(ErrorKind::Io, "cannot write '" + folder + "'"));
    }
    return Status::success();
}

}  // namespace vrcm
