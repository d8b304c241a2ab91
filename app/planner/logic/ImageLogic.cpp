#include "app/planner/logic/ImageLogic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "control/image/FiducialDetection.h"
#include "devices/files/CalibrationFile.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"
#include "devices/images/VolumeIo.h"
#include "devices/session/ImagePlanFigures.h"

namespace vrcm {

namespace {

std::string mm(double v, int decimals = 1) {
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

std::string point(const Vector3d& p) {
    return "(" + mm(p.x()) + ", " + mm(p.y()) + ", " + mm(p.z()) + ")";
}

// The largest n of labels "F-n" (0 when none).
int largestFiducialNumber(const std::vector<ImageFiducial>& list) {
    int n = 0;
    for (const auto& f : list) {
        int k = 0;
        if (std::sscanf(f.label.c_str(), "F-%d", &k) == 1) n = std::max(n, k);
    }
    return n;
}

Markups fiducialMarkups(const std::vector<ImageFiducial>& list, bool tracker) {
    Markups m;
    m.type = "Fiducial";
    m.name = tracker ? "TrackerFiducials" : "ImageFiducials";
    m.coordinates = tracker ? MarkupsCoordinates::RAS : MarkupsCoordinates::LPS;
    int id = 0;
    for (const auto& f : list) {
        if (tracker && !f.trackerMm) continue;
        MarkupsPoint p;
        p.id = std::to_string(++id);
        p.label = f.label;
        p.ras = tracker ? *f.trackerMm : f.ras;
        m.points.push_back(p);
    }
    return m;
}

}  // namespace

ImageLogic::ImageLogic(LogSink log, QObject* parent) : QObject(parent), log_(std::move(log)) {}
ImageLogic::~ImageLogic() = default;

void ImageLogic::say(LogLevel level, const std::string& text) const {
    if (log_) log_(level, text);
}

void ImageLogic::resetImageState() {
    entry_.reset();
    target_.reset();
    planOnImage_ = false;
    fiducials_.clear();
    registration_.reset();
    lastFleMm_.reset();
}

void ImageLogic::setVolume(Volume v, std::optional<PhantomDesign> phantom) {
    const bool hadRegistration = registration_.has_value();
    resetImageState();
    volume_ = std::make_shared<const Volume>(std::move(v));
    phantom_ = std::move(phantom);
    if (phantom_) {  // the sample phantom comes with its fiducials and suggested plan
        for (const auto& f : phantom_->fiducials)
            fiducials_.push_back({f.label, f.ras, std::nullopt, ""});
        entry_ = phantom_->entryRas;
        target_ = phantom_->targetRas;
        planOnImage_ = true;
    }
    // One emission per part, once everything is in place (the views centre on the plan).
    emit volumeChanged();
    emit imagePlanChanged();
    emit fiducialsChanged();
    if (hadRegistration) emit registrationChanged();
}

Status ImageLogic::openVolume(const std::string& path, const std::string& dicomSeries) {
    VolumeReadOptions options;
    options.dicomSeries = dicomSeries;
    auto v = readVolume(path, options);
    if (!v) {
        say(LogLevel::Error, "Volume not opened: " + v.message());
        return v.status();
    }
    setVolume(std::move(v).value(), std::nullopt);
    say(LogLevel::Info, "Volume opened: " + volumeDescription());
    return Status::success();
}

Status ImageLogic::openSamplePhantom(const Scenario& scenario, const PhantomOptions& options) {
    auto design = designPhantom(scenario, options);
    if (!design) {
        say(LogLevel::Error, "Sample phantom not made: " + design.message());
        return design.status();
    }
    Volume v = renderPhantom(*design);
    v.source.path = "sample phantom of scenario " + scenario.name;
    v.source.format = "generated";
    v.source.modality = "CT";
    v.source.description = "vrcm CT box phantom";
    setVolume(std::move(v), *design);
    say(LogLevel::Info,
        "Sample phantom opened: " + volumeDescription() + "; " + std::to_string(fiducials_.size()) +
            " fiducials and the suggested plan (lesion centre as target). Register it to the "
            "tracker (touch the fiducials) before a run.");
    return Status::success();
}

Result<std::vector<ImageLogic::DicomSeriesChoice>> ImageLogic::dicomSeriesIn(
    const std::string& path) const {
    namespace fs = std::filesystem;
    std::error_code ec;
    std::string folder;
    if (fs::is_directory(path, ec))
        folder = path;
    else if (fs::path(path).extension() == ".dcm" || fs::path(path).extension() == ".DCM")
        folder = fs::path(path).parent_path().string();
    if (folder.empty()) return std::vector<DicomSeriesChoice>{};
    auto list = listDicomSeries(folder);
    if (!list) return list.status();
    std::vector<DicomSeriesChoice> out;
    int n = 0;
    for (const auto& s : *list) {
        std::string text = std::to_string(++n) + ": " + (s.modality.empty() ? "?" : s.modality);
        if (!s.description.empty()) text += ", " + s.description;
        if (s.seriesNumber >= 0) text += " (series " + std::to_string(s.seriesNumber) + ")";
        text += ", " + std::to_string(s.files) + " files";
        out.push_back({s.uid, text});
    }
    return out;
}

void ImageLogic::closeVolume() {
    if (!volume_) return;
    const bool hadRegistration = registration_.has_value();
    resetImageState();
    volume_.reset();
    phantom_.reset();
    emit volumeChanged();
    emit imagePlanChanged();
    emit fiducialsChanged();
    if (hadRegistration) emit registrationChanged();
    say(LogLevel::Info, "Volume closed (its plan, fiducials and registration with it).");
}

std::string ImageLogic::volumeDescription() const {
    if (!volume_) return "no volume";
    const Volume& v = *volume_;
    std::ostringstream s;
    const std::string name = v.source.path.empty() ? "volume" : v.source.path;
    s << name << ": " << v.size[0] << " x " << v.size[1] << " x " << v.size[2] << " voxels, "
      << mm(v.spacingMm.x(), 2) << " x " << mm(v.spacingMm.y(), 2) << " x "
      << mm(v.spacingMm.z(), 2) << " mm";
    if (!v.source.modality.empty()) s << ", " << v.source.modality;
    const double ob = v.obliquityDeg();
    s << (ob > 0.01 ? ", oblique (" + mm(ob) + " deg)" : ", axial grid");
    return s.str();
}

// ---- the image plan ------------------------------------------------------------------------

void ImageLogic::setImageEntry(const Vector3d& ras) {
    entry_ = ras;
    planOnImage_ = true;
    emit imagePlanChanged();
}

void ImageLogic::setImageTarget(const Vector3d& ras) {
    target_ = ras;
    planOnImage_ = true;
    emit imagePlanChanged();
}

Status ImageLogic::loadImagePlan(const std::string& path) {
    auto plan = readImagePlan(path);
    if (!plan) {
        say(LogLevel::Error, "Image plan not loaded: " + plan.message());
        return plan.status();
    }
    entry_ = plan->entryRas;
    target_ = plan->targetRas;
    planOnImage_ = true;
    emit imagePlanChanged();
    say(LogLevel::Info, "Image plan loaded from " + path + ": entry " + point(*entry_) +
                            ", target " + point(*target_) + " mm (image RAS).");
    return Status::success();
}

Status ImageLogic::saveImagePlan(const std::string& path) const {
    if (!haveImagePlan()) return Status::refused("There is no plan on the image to save.");
    ImagePlan p{*entry_, *target_};
    Status s = writeMarkupsFile(path, markupsFromImagePlan(p));
    say(s.ok() ? LogLevel::Info : LogLevel::Error,
        s.ok() ? "Image plan saved: " + path : "Image plan not saved: " + s.message());
    return s;
}

std::optional<Plan> ImageLogic::stationPlan() const {
    if (!haveImagePlan() || !registration_) return std::nullopt;
    return trackerPlan(ImagePlan{*entry_, *target_}, registration_->imageToTracker);
}

void ImageLogic::followStationPlan(const Plan& plan) {
    if (!planOnImage_) return;
    if (registration_) {
        const auto now = stationPlan();
        if (now && (now->entryMm - plan.entryMm).norm() < 1e-9 &&
            (now->targetMm - plan.targetMm).norm() < 1e-9)
            return;
        const Pose inv = registration_->imageToTracker.inverse();
        entry_ = inv * plan.entryMm;
        target_ = inv * plan.targetMm;
        emit imagePlanChanged();
        return;
    }
    planOnImage_ = false;
    emit imagePlanChanged();
    say(LogLevel::Info,
        "The station's plan was set in the tracker frame: it is no longer the plan on the image.");
}

// ---- fiducials -----------------------------------------------------------------------------

int ImageLogic::addFiducial(const Vector3d& ras) {
    fiducials_.push_back(
        {"F-" + std::to_string(largestFiducialNumber(fiducials_) + 1), ras, std::nullopt, ""});
    emit fiducialsChanged();
    return int(fiducials_.size()) - 1;
}

void ImageLogic::moveFiducial(int index, const Vector3d& ras) {
    if (index < 0 || index >= int(fiducials_.size())) return;
    auto& f = fiducials_[std::size_t(index)];
    f.ras = ras;
    emit fiducialsChanged();
}

void ImageLogic::removeFiducial(int index) {
    if (index < 0 || index >= int(fiducials_.size())) return;
    fiducials_.erase(fiducials_.begin() + index);
    emit fiducialsChanged();
}

void ImageLogic::clearFiducials() {
    if (fiducials_.empty()) return;
    fiducials_.clear();
    emit fiducialsChanged();
}

Status ImageLogic::loadFiducials(const std::string& path) {
    auto list = readFiducialList(path);
    if (!list) {
        say(LogLevel::Error, "Fiducials not loaded: " + list.message());
        return list.status();
    }
    std::vector<ImageFiducial> next;
    int n = 0;
    for (const auto& p : list->definedPoints()) {
        std::string label = p.label.empty() ? "F-" + std::to_string(n + 1) : p.label;
        ++n;
        for (const auto& f : next)
            if (f.label == label)
                return Status::badInput(path + ": two fiducials are labelled " + label);
        next.push_back({label, p.ras, std::nullopt, ""});
    }
    if (next.empty()) return Status::badInput(path + ": the point list holds no defined point");
    fiducials_ = std::move(next);
    emit fiducialsChanged();
    say(LogLevel::Info,
        "Fiducials loaded from " + path + ": " + std::to_string(fiducials_.size()) + " points.");
    return Status::success();
}

Status ImageLogic::saveFiducials(const std::string& path) const {
    if (fiducials_.empty()) return Status::refused("There are no fiducials to save.");
    Status s = writeMarkupsFile(path, fiducialMarkups(fiducials_, false));
    say(s.ok() ? LogLevel::Info : LogLevel::Error,
        s.ok() ? "Fiducials saved: " + path : "Fiducials not saved: " + s.message());
    return s;
}

Result<int> ImageLogic::detectFiducials() {
    if (!volume_) return Status::refused("Open a volume first.");
    auto found = detectSphericalFiducials(*volume_);
    if (!found) {
        say(LogLevel::Error, "Fiducial detection failed: " + found.message());
        return found.status();
    }
    int added = 0, rejected = 0;
    for (const auto& c : found->candidates) {
        if (!c.accepted) {
            ++rejected;
            continue;
        }
        bool near = false;
        for (const auto& f : fiducials_) near = near || (f.ras - c.ras).norm() < 3.0;
        if (near) continue;
        fiducials_.push_back({"F-" + std::to_string(largestFiducialNumber(fiducials_) + 1), c.ras,
                              std::nullopt, "detected"});
        ++added;
    }
    if (added > 0) emit fiducialsChanged();
    say(LogLevel::Info, "Fiducial detection: " + std::to_string(added) + " new marker(s) added, " +
                            std::to_string(rejected) +
                            " bright component(s) rejected (size or shape). Check each.");
    return added;
}

void ImageLogic::setTrackerPoint(int index, const std::optional<Vector3d>& trackerMm,
                                 const std::string& source) {
    if (index < 0 || index >= int(fiducials_.size())) return;
    auto& f = fiducials_[std::size_t(index)];
    f.trackerMm = trackerMm;
    f.trackerSource = trackerMm ? source : "";
    emit fiducialsChanged();
}

Status ImageLogic::loadTrackerFiducials(const std::string& path) {
    if (fiducials_.empty())
        return Status::refused("List the image fiducials first, then load their tracker points.");
    auto list = readFiducialList(path);
    if (!list) {
        say(LogLevel::Error, "Tracker fiducials not loaded: " + list.message());
        return list.status();
    }
    auto pairs = pairFiducialLists(fiducialMarkups(fiducials_, false), *list);
    if (!pairs) {
        say(LogLevel::Error, "Tracker fiducials not loaded: " + pairs.message());
        return pairs.status();
    }
    // pairFiducialLists returns the image side's points as the list had them: match them back.
    int matched = 0;
    for (std::size_t i = 0; i < pairs->imageRas.size(); ++i)
        for (auto& f : fiducials_)
            if ((f.ras - pairs->imageRas[i]).norm() < 1e-6 &&
                (pairs->method != "label" || f.label == pairs->labels[i])) {
                f.trackerMm = pairs->tracker[i];
                f.trackerSource = "file " + path;
                ++matched;
                break;
            }
    emit fiducialsChanged();
    std::string notes;
    for (const auto& n : pairs->notes) notes += " " + n;
    say(LogLevel::Info, "Tracker fiducials loaded from " + path + ": " + std::to_string(matched) +
                            " paired by " + pairs->method + "." + notes);
    return Status::success();
}

std::optional<Vector3d> ImageLogic::simulatedTouchPoint(int index) const {
    if (!phantom_ || index < 0 || index >= int(fiducials_.size())) return std::nullopt;
    const Vector3d ras = fiducials_[std::size_t(index)].ras;
    const PhantomFiducial* best = nullptr;
    for (const auto& f : phantom_->fiducials)
        if (!best || (f.ras - ras).norm() < (best->ras - ras).norm()) best = &f;
    if (!best || (best->ras - ras).norm() > 10.0) return std::nullopt;
    return phantom_->imageToTracker * best->ras;
}

// ---- registration --------------------------------------------------------------------------

Result<RegistrationProposal> ImageLogic::computeRegistration() const {
    std::vector<Vector3d> image, tracker;
    RegistrationProposal p;
    for (const auto& f : fiducials_)
        if (f.trackerMm) {
            image.push_back(f.ras);
            tracker.push_back(*f.trackerMm);
            p.labels.push_back(f.label);
        }
    if (image.size() < 3)
        return Status::refused(
            "Registration needs at least 3 fiducials touched in the tracker frame (" +
            std::to_string(image.size()) + " so far).");
    auto r = registerPointsRigid(image, tracker, {}, p.labels);
    if (!r) return r.status();
    p.result = *r;
    if (target_ && image.size() > 3)
        p.treAtTargetMm =
            expectedTreMm(r->configuration, int(image.size()), *target_, r->fleEstimateMm);
    return p;
}

Status ImageLogic::registerFiducials() {
    auto p = computeRegistration();
    if (!p) {
        say(LogLevel::Error, "Not registered: " + p.message());
        return p.status();
    }
    StationRegistration r;
    r.imageToTracker = p->result.movingToFixed;
    r.points = int(p->labels.size());
    r.freMm = p->result.freMm;
    r.source = "fiducial registration (" + std::to_string(r.points) + " points)";
    r.created = utcTimestamp();
    lastFleMm_ = p->result.fleEstimateMm;
    registration_ = r;
    std::string text =
        "Registered: " + std::to_string(r.points) + " fiducials, FRE " + mm(*r.freMm, 2) + " mm";
    if (p->treAtTargetMm)
        text += ", expected TRE at the target " + mm(*p->treAtTargetMm, 2) + " mm";
    say(LogLevel::Info, text + ".");
    for (const auto& w : p->result.warnings) say(LogLevel::Warning, "Registration: " + w.message);
    emit registrationChanged();
    return Status::success();
}

void ImageLogic::setRegistration(const StationRegistration& registration) {
    registration_ = registration;
    if (registration.points == 0) lastFleMm_.reset();
    emit registrationChanged();
}

void ImageLogic::clearRegistration(const std::string& why) {
    if (!registration_) return;
    registration_.reset();
    lastFleMm_.reset();
    emit registrationChanged();
    say(LogLevel::Info, "Registration cleared: " + why);
}

Status ImageLogic::loadRegistration(const std::string& path) {
    auto pose = readRigidTransformFile(path);
    if (!pose) {
        say(LogLevel::Error, "Registration not loaded: " + pose.message());
        return pose.status();
    }
    StationRegistration r;
    r.imageToTracker = *pose;
    r.source = "file " + path;
    r.created = utcTimestamp();
    setRegistration(r);
    say(LogLevel::Info, "Registration loaded from " + path + " (ImageToTracker).");
    return Status::success();
}

Status ImageLogic::saveRegistration(const std::string& path) const {
    if (!registration_) return Status::refused("There is no registration to save.");
    std::vector<std::string> comments = {"ImageToTracker written by vrcm-planner",
                                         "source: " + registration_->source,
                                         "created: " + registration_->created};
    if (registration_->freMm) comments.push_back("FRE mm: " + mm(*registration_->freMm, 3));
    Status s = writeRigidTransformFile(path, registration_->imageToTracker, comments);
    say(s.ok() ? LogLevel::Info : LogLevel::Error,
        s.ok() ? "Registration saved: " + path : "Registration not saved: " + s.message());
    return s;
}

std::vector<std::optional<double>> ImageLogic::residualsMm() const {
    std::vector<std::optional<double>> out;
    for (const auto& f : fiducials_) {
        if (registration_ && f.trackerMm)
            out.emplace_back((registration_->imageToTracker * f.ras - *f.trackerMm).norm());
        else
            out.emplace_back(std::nullopt);
    }
    return out;
}

std::optional<double> ImageLogic::expectedTreAtTargetMm() const {
    if (!registration_ || !lastFleMm_ || !target_ || registration_->points <= 3)
        return std::nullopt;
    std::vector<Vector3d> image;
    for (const auto& f : fiducials_)
        if (f.trackerMm) image.push_back(f.ras);
    if (int(image.size()) != registration_->points) return std::nullopt;
    return expectedTreMm(analyseConfiguration(image), int(image.size()), *target_, *lastFleMm_);
}

std::optional<SceneImage> ImageLogic::sceneImage() const {
    if (!volume_ && fiducials_.empty() && !registration_ && !entry_ && !target_)
        return std::nullopt;
    SceneImage im;
    if (phantom_)
        im.samplePhantom = true;
    else if (volume_) {
        im.volume = volume_->source.path;
        im.dicomSeries = volume_->source.format == "DICOM" ? volume_->source.seriesUid : "";
    }
    for (const auto& f : fiducials_) im.fiducials.push_back({f.label, f.ras, f.trackerMm});
    im.entryRas = entry_;
    im.targetRas = target_;
    im.planOnImage = planOnImage_;
    if (registration_)
        im.registration =
            SceneRegistration{registration_->imageToTracker, registration_->source,
                              registration_->created, registration_->freMm, registration_->points};
    return im;
}

Result<ImageLogic::PreparedScene> ImageLogic::prepareScene(const SceneImage& image,
                                                           const Scenario& scenario) const {
    PreparedScene p;
    p.image = image;
    if (image.samplePhantom) {
        auto design = designPhantom(scenario);
        if (!design) return Status::badInput("image.sample_phantom: " + design.message());
        p.phantom = *design;
        p.volume = renderPhantom(*design);
        p.volume->source.path = "sample phantom of scenario " + scenario.name;
        p.volume->source.format = "generated";
        p.volume->source.modality = "CT";
    } else if (!image.volume.empty()) {
        VolumeReadOptions o;
        o.dicomSeries = image.dicomSeries;
        auto v = readVolume(image.volume, o);
        if (!v) return Status::failure(v.error().kind, "image.volume: " + v.message());
        p.volume = std::move(v).value();
    }
    return p;
}

void ImageLogic::applyScene(PreparedScene prepared, const std::string& source) {
    const bool hadRegistration = registration_.has_value();
    resetImageState();
    volume_ =
        prepared.volume ? std::make_shared<const Volume>(std::move(*prepared.volume)) : nullptr;
    phantom_ = std::move(prepared.phantom);
    const SceneImage& im = prepared.image;
    for (const auto& f : im.fiducials)
        fiducials_.push_back({f.label, f.ras, f.trackerMm, f.trackerMm ? "scene " + source : ""});
    entry_ = im.entryRas;
    target_ = im.targetRas;
    planOnImage_ = im.planOnImage;
    if (im.registration) {
        StationRegistration r;
        r.imageToTracker = im.registration->imageToTracker;
        r.source = im.registration->source + ", from scene " + source;
        r.created = im.registration->created;
        r.freMm = im.registration->freMm;
        r.points = im.registration->points;
        registration_ = r;
    }
    emit volumeChanged();
    emit imagePlanChanged();
    emit fiducialsChanged();
    if (hadRegistration || registration_) emit registrationChanged();
    if (registration_)
        say(LogLevel::Warning,
            "Registration restored from scene " + source + " (" + im.registration->source +
                ", made " + registration_->created +
                "): it holds only if the patient or phantom has not moved relative to the tracker "
                "since; touch a fiducial to check it, or register again.");
}

void ImageLogic::newWorld() {
    if (phantom_) {
        closeVolume();
        return;
    }
    clearRegistration("another scenario is another set-up");
    if (planOnImage_) {
        planOnImage_ = false;
        emit imagePlanChanged();
    }
}

std::string ImageLogic::finalTipReport(const std::optional<StepEvent>& lastEvent,
                                       const std::optional<Vector3d>& trueTipMm) const {
    if (!volume_ || !registration_ || !haveImagePlan()) return "";
    // The same figures as `vrcm run --plan` reports (devices/session/ImagePlanFigures.h).
    const ImagePlanFigures f =
        imagePlanFigures(ImagePlan{*entry_, *target_}, registration_->imageToTracker, lastEvent,
                         phantom_ ? &*phantom_ : nullptr, trueTipMm);
    if (!f.finalTipRas) return "";
    const Vector3d& tip = *f.finalTipRas;
    std::string line = "Final tip on the image: R " + mm(tip.x()) + ", A " + mm(tip.y()) + ", S " +
                       mm(tip.z()) + " mm (measured, through the registration), " +
                       mm((tip - *target_).norm(), 2) + " mm from the planned target";
    if (f.distanceToLesionMm) {
        line += "; truly " + mm(*f.distanceToLesionMm, 2) + " mm from the lesion centre (" +
                (f.insideLesion ? "inside" : "outside") +
                " the lesion; the phantom's true placement)";
        if (f.targetRegistrationErrorMm)
            line +=
                ", registration error at the target " + mm(*f.targetRegistrationErrorMm, 2) + " mm";
    }
    return line + ".";
}

std::string ImageLogic::runProblem() const {
    if (!planOnImage_) return "";
    if (!haveImagePlan())
        return "The plan on the image has no " + std::string(entry_ ? "target" : "entry") + " yet.";
    if (!registration_)
        return "The plan is on the image and the image is not registered to the tracker: register "
               "it (Image "
               "module) first.";
    return "";
}

std::optional<Vector3d> ImageLogic::toTracker(const Vector3d& ras) const {
    if (!registration_) return std::nullopt;
    return registration_->imageToTracker * ras;
}

std::optional<Vector3d> ImageLogic::toImage(const Vector3d& trackerMm) const {
    if (!registration_) return std::nullopt;
    return registration_->imageToTracker.inverse() * trackerMm;
}

}  // namespace vrcm
