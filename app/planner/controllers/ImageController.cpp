#include "app/planner/controllers/ImageController.h"

#include <QFileInfo>

#include "app/planner/logic/DevicesLogic.h"
#include "app/planner/logic/ImageLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunController.h"
#include "app/planner/logic/RunLogic.h"
#include "app/planner/logic/SessionReviewLogic.h"
#include "widgets/panels/ImagePanel.h"
#include "widgets/panels/PlanningPanel.h"
#include "widgets/view/SliceViewsWidget.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

namespace {

QString mm2(double v) { return QString::number(v, 'f', 2); }

SliceViewWidget::PickMode slicePick(int mode) {
    switch (mode) {
        case 1:
            return SliceViewWidget::PickMode::Entry;
        case 2:
            return SliceViewWidget::PickMode::Target;
        case 3:
            return SliceViewWidget::PickMode::Fiducial;
        default:
            return SliceViewWidget::PickMode::None;
    }
}

int pickNumber(SliceViewWidget::PickMode mode) {
    switch (mode) {
        case SliceViewWidget::PickMode::Entry:
            return 1;
        case SliceViewWidget::PickMode::Target:
            return 2;
        case SliceViewWidget::PickMode::Fiducial:
            return 3;
        default:
            return 0;
    }
}

}  // namespace

ImageController::ImageController(ControllerContext ctx, ImagePanel& panel, PlanningPanel& planning,
                                 SliceViewsWidget& slices, ViewWidget& view,
                                 std::function<void(bool)> showSlices)
    : QObject(&ctx.window),
      ctx_(ctx),
      panel_(panel),
      planning_(planning),
      slices_(slices),
      view_(view),
      showSlices_(std::move(showSlices)) {
    ImageLogic& image = ctx_.logic.image();
    connect(&panel_, &ImagePanel::openVolumeRequested, this, &ImageController::openVolume);
    connect(&panel_, &ImagePanel::samplePhantomRequested, this,
            &ImageController::openSamplePhantom);
    connect(&panel_, &ImagePanel::closeVolumeRequested, this,
            [this] { ctx_.logic.image().closeVolume(); });
    connect(&panel_, &ImagePanel::pickRequested, this, &ImageController::setPickMode);
    connect(&panel_, &ImagePanel::loadPlanRequested, this, [this] {
        const QString path =
            ctx_.dialogs.openPath("Load a plan on the image", "Slicer markups (*.mrk.json *.json)");
        if (!path.isEmpty()) (void)ctx_.logic.image().loadImagePlan(path.toStdString());
    });
    connect(&panel_, &ImagePanel::savePlanRequested, this, [this] {
        const QString path = ctx_.dialogs.savePath("Save the plan on the image", "plan.mrk.json",
                                                   "Slicer markups (*.mrk.json)");
        if (!path.isEmpty()) (void)ctx_.logic.image().saveImagePlan(path.toStdString());
    });
    connect(&panel_, &ImagePanel::detectRequested, this, [this] {
        auto n = ctx_.logic.image().detectFiducials();
        if (n)
            ctx_.message(QString("%1 fiducial(s) found: check each on the slices").arg(*n), 6000);
    });
    connect(&panel_, &ImagePanel::removeFiducialRequested, this,
            [this](int row) { ctx_.logic.image().removeFiducial(row); });
    connect(&panel_, &ImagePanel::loadFiducialsRequested, this, [this] {
        const QString path =
            ctx_.dialogs.openPath("Load image fiducials", "Slicer point lists (*.mrk.json *.json)");
        if (!path.isEmpty()) (void)ctx_.logic.image().loadFiducials(path.toStdString());
    });
    connect(&panel_, &ImagePanel::saveFiducialsRequested, this, [this] {
        const QString path = ctx_.dialogs.savePath("Save image fiducials", "fiducials.mrk.json",
                                                   "Slicer point lists (*.mrk.json)");
        if (!path.isEmpty()) (void)ctx_.logic.image().saveFiducials(path.toStdString());
    });
    connect(&panel_, &ImagePanel::touchRequested, this, &ImageController::touchFiducial);
    connect(&panel_, &ImagePanel::loadTrackerPointsRequested, this, [this] {
        const QString path = ctx_.dialogs.openPath("Load touched fiducials (tracker frame)",
                                                   "Slicer point lists (*.mrk.json *.json)");
        if (!path.isEmpty()) (void)ctx_.logic.image().loadTrackerFiducials(path.toStdString());
    });
    connect(&panel_, &ImagePanel::registerRequested, this, [this] {
        if (const Status s = ctx_.logic.image().registerFiducials(); !s) refused(qstr(s.message()));
    });
    connect(&panel_, &ImagePanel::loadRegistrationRequested, this, [this] {
        const QString path = ctx_.dialogs.openPath(
            "Load ImageToTracker", "ITK transform files (*.tfm *.txt *.h5);;All files (*)");
        if (!path.isEmpty()) (void)ctx_.logic.image().loadRegistration(path.toStdString());
    });
    connect(&panel_, &ImagePanel::saveRegistrationRequested, this, [this] {
        const QString path = ctx_.dialogs.savePath("Save ImageToTracker", "ImageToTracker.tfm",
                                                   "ITK transform files (*.tfm *.txt)");
        if (!path.isEmpty()) (void)ctx_.logic.image().saveRegistration(path.toStdString());
    });
    connect(&panel_, &ImagePanel::clearRegistrationRequested, this,
            [this] { ctx_.logic.image().clearRegistration("cleared by the operator"); });
    connect(&panel_, &ImagePanel::fiducialSelected, this, [this](int row) {
        const auto& list = ctx_.logic.image().fiducials();
        if (row >= 0 && row < int(list.size())) slices_.setCrosshair(list[std::size_t(row)].ras);
    });

    // The logic's changes.
    connect(&image, &ImageLogic::volumeChanged, this, [this] {
        const auto v = ctx_.logic.image().volume();
        if (v) {
            slices_.setVolume(v);
            showSlices_(true);
            // The views go through the target (else the entry), as Slicer jumps the slices to a
            // selected markup: a volume's centre rarely shows what was planned. The fourth view
            // of the four-up is the one along the path.
            refreshSlices();
            slices_.setPathViewVisible(ctx_.logic.image().haveImagePlan());
            if (const auto t = ctx_.logic.image().targetRas())
                slices_.setCrosshair(*t);
            else if (const auto e = ctx_.logic.image().entryRas())
                slices_.setCrosshair(*e);
        } else {
            setPickMode(0);
            slices_.clearVolume();
            showSlices_(false);
        }
        refresh();
    });
    connect(&image, &ImageLogic::imagePlanChanged, this, [this] {
        pushStationPlan("Plan on the image");
        refresh();
    });
    connect(&image, &ImageLogic::fiducialsChanged, this, &ImageController::refresh);
    connect(&image, &ImageLogic::registrationChanged, this, [this] {
        pushStationPlan("Plan on the image, registered");
        // Registered: the views go back to the target (the touches moved them from bead to bead).
        if (const auto t = ctx_.logic.image().targetRas(); t && ctx_.logic.image().registration())
            slices_.setCrosshair(*t);
        refresh();
    });
    // The station's plan from elsewhere: the image plan follows (PlannerLogic::setPlan), and
    // the panel says what the station's plan now is.
    connect(&ctx_.logic, &PlannerLogic::planChanged, this, &ImageController::refresh);
    // Whether a fiducial can be touched depends on the devices.
    connect(&ctx_.logic.devices(), &DevicesLogic::connected, this, &ImageController::refreshPanel);
    connect(&ctx_.logic.devices(), &DevicesLogic::disconnected, this,
            &ImageController::refreshPanel);
    connect(&ctx_.logic.jobs(), &RunController::jobChanged, this, [this](RunController::Job job) {
        const bool idle = job == RunController::Job::None;
        panel_.setEditingEnabled(idle);
        slices_.setEditingEnabled(idle);
        if (!idle) setPickMode(0);
    });

    // A touch under way: the panel says so, its buttons rest.
    connect(&ctx_.logic, &PlannerLogic::touchStarted, this, [this](int index) {
        const auto& list = ctx_.logic.image().fiducials();
        const QString label =
            index < int(list.size()) ? qstr(list[std::size_t(index)].label) : QString();
        panel_.setTouchProgress("Touching " + label + ": hold the needle tip still on it...");
    });
    connect(&ctx_.logic, &PlannerLogic::touchFinished, this,
            [this](int index, bool ok, const QString& text) {
                panel_.setTouchProgress({});
                if (!ok) {
                    ctx_.message("Touch refused: " + text, 8000);
                    return;
                }
                // The next fiducial not touched yet is selected, as the wizard steps through them.
                const auto& list = ctx_.logic.image().fiducials();
                for (int i = 1; i <= int(list.size()); ++i) {
                    const int k = (index + i) % int(list.size());
                    if (!list[std::size_t(k)].trackerMm) {
                        panel_.selectFiducial(k);
                        break;
                    }
                }
            });

    // After a run on an image plan: where the tip ended, on the image (issue 14).
    connect(&ctx_.logic.run(), &RunLogic::finished, this, [this](const RunRecord& record) {
        if (record.result.steps.insertion == 0) return;
        std::optional<Eigen::Vector3d> trueTip;
        if (const auto n = ctx_.logic.needle(); n && n->truth) trueTip = n->tipMm;
        const std::string line =
            ctx_.logic.image().finalTipReport(ctx_.logic.run().progress().last(), trueTip);
        if (line.empty()) return;
        ctx_.logic.log(LogLevel::Info, line);
        ctx_.message(qstr(line), 10000);
    });

    // The slice views' picks and drags.
    connect(&slices_, &SliceViewsWidget::pointPicked, this,
            [this](SliceViewWidget::PickMode mode, const Eigen::Vector3d& ras) {
                picked(pickNumber(mode), ras);
            });
    connect(&slices_, &SliceViewsWidget::handleDropped, this,
            [this](const SliceScene::Handle& handle, const Eigen::Vector3d&,
                   const Eigen::Vector3d& to) {
                ImageLogic& im = ctx_.logic.image();
                using Kind = SliceScene::Handle::Kind;
                if (handle.kind == Kind::Entry) im.setImageEntry(to);
                if (handle.kind == Kind::Target) im.setImageTarget(to);
                if (handle.kind == Kind::Fiducial) im.moveFiducial(handle.index, to);
            });
    // The 3D view's slices follow the crosshair and the window/level of the slice views.
    connect(&slices_, &SliceViewsWidget::crosshairMoved, this, [this](const Eigen::Vector3d& ras) {
        if (!view_.scene().hasVolumeSlices()) return;
        view_.scene().setVolumeSlicesCrosshair(ras);
        view_.requestRender();
    });
    connect(&slices_, &SliceViewsWidget::windowLevelChanged, this,
            [this](double window, double level) {
                windowLevel_ = {window, level};
                view_.scene().setVolumeSlicesWindowLevel(window, level);
                if (view_.scene().hasVolumeSlices()) view_.requestRender();
            });
    refresh();
}

void ImageController::openVolume() {
    if (ctx_.logic.jobs().busy())
        return refused("A run or calibration is under way: no volume is opened now.");
    const QString path = ctx_.dialogs.openPath(
        "Open a volume",
        "Volumes (*.nrrd *.nhdr *.nii *.nii.gz *.mha *.mhd *.dcm);;DICOM (*.dcm);;All files (*)");
    if (!path.isEmpty()) openVolumePath(path);
}

void ImageController::openDicomFolder() {
    if (ctx_.logic.jobs().busy())
        return refused("A run or calibration is under way: no volume is opened now.");
    const QString folder = ctx_.dialogs.folderPath("Open a DICOM folder", QString());
    if (!folder.isEmpty()) openVolumePath(folder);
}

void ImageController::openVolumePath(const QString& path) {
    const auto open = [this, path](const std::string& series) {
        const Status s = ctx_.logic.image().openVolume(path.toStdString(), series);
        if (!s) {
            ctx_.dialogs.warn("Volume not opened", qstr(s.message()));
            return;
        }
        ctx_.showModule("Image");
        ctx_.message("Volume opened: " + QFileInfo(path).fileName(), 5000);
    };
    // A DICOM file stands for its folder's series; a folder of several series: the user picks.
    auto series = ctx_.logic.image().dicomSeriesIn(path.toStdString());
    if (!series) {
        ctx_.dialogs.warn("Volume not opened", qstr(series.message()));
        return;
    }
    if (series->size() <= 1) return open("");
    QStringList items;
    for (const auto& s : *series) items << qstr(s.text);
    const auto uids = *series;
    ctx_.dialogs.choose("dicomSeriesChoice", "Choose a DICOM series",
                        QFileInfo(path).fileName() + " holds " + QString::number(items.size()) +
                            " series: open which one?",
                        items, "Open", [open, uids](int i) { open(uids[std::size_t(i)].uid); });
}

void ImageController::openSamplePhantom() {
    if (ctx_.logic.jobs().busy())
        return refused("A run or calibration is under way: no volume is opened now.");
    if (!ctx_.logic.haveScenario())
        return refused("Load a scenario first: the phantom is built around its plan.");
    if (const Status s = ctx_.logic.image().openSamplePhantom(ctx_.logic.scenario()); !s) {
        ctx_.dialogs.warn("Sample phantom not made", qstr(s.message()));
        return;
    }
    ctx_.showModule("Image");
    ctx_.message("Sample phantom opened: touch its fiducials, register, then run", 6000);
}

void ImageController::touchFiducial(int row) {
    if (const Status s = ctx_.logic.touchFiducial(row); !s) refused(qstr(s.message()));
}

void ImageController::refused(const QString& why) {
    ctx_.message(why, 8000);
    ctx_.logic.log(LogLevel::Warning, why.toStdString());
}

void ImageController::setPickMode(int mode) {
    if (mode != 0 && !ctx_.logic.image().haveVolume()) mode = 0;
    pickMode_ = mode;
    slices_.setPickMode(slicePick(mode));
    panel_.showPickMode(mode);
    static const char* what[] = {"", "Click the entry on a slice view (Esc cancels)",
                                 "Click the target on a slice view (Esc cancels)",
                                 "Click a fiducial's centre on a slice view (Esc cancels)"};
    if (mode != 0)
        ctx_.message(what[mode], 0);
    else
        ctx_.window.statusBar()->clearMessage();
}

void ImageController::picked(int mode, const Eigen::Vector3d& ras) {
    ImageLogic& im = ctx_.logic.image();
    if (mode == 1) im.setImageEntry(ras);
    if (mode == 2) im.setImageTarget(ras);
    if (mode == 3) {
        const int i = im.addFiducial(ras);
        panel_.selectFiducial(i);
    }
    setPickMode(0);
}

void ImageController::pushStationPlan(const char* what) {
    ImageLogic& im = ctx_.logic.image();
    const auto plan = im.stationPlan();
    if (!plan || !im.planOnImage() || ctx_.logic.jobs().busy()) return;
    const Plan& now = ctx_.logic.planning().plan();
    if ((now.entryMm - plan->entryMm).norm() < 1e-9 &&
        (now.targetMm - plan->targetMm).norm() < 1e-9)
        return;
    if (!planning_.requestPlan(plan->entryMm, plan->targetMm, what,
                               PlanningPanel::EditKind::Replace))
        refused("The plan on the image was not taken: " + planning_.message());
}

void ImageController::refresh() {
    refreshPanel();
    refreshSlices();
    refreshVolumeIn3d();
}

void ImageController::refreshPanel() {
    ImageLogic& im = ctx_.logic.image();
    panel_.setVolumeText(qstr(im.volumeDescription()), im.haveVolume());
    // The plan's line.
    QString status;
    bool problem = false;
    if (!im.planOnImage()) {
        status =
            im.haveVolume()
                ? "The station's plan is set in the tracker frame (Planning). Pick an entry and a "
                  "target here to plan on the image."
                : "";
    } else if (const std::string why = im.runProblem(); !why.empty()) {
        status = qstr(why);
        problem = true;
    } else {
        status = "The station's plan is this plan, through ImageToTracker.";
    }
    panel_.setImagePlan(im.entryRas(), im.targetRas(), status, problem);
    // Fiducials.
    QVector<ImagePanel::FiducialRow> rows;
    const auto residuals = im.residualsMm();
    const bool simulatedTouch = ctx_.logic.devices().hub().handHeld() != nullptr;
    int touched = 0;
    for (std::size_t i = 0; i < im.fiducials().size(); ++i) {
        const ImageFiducial& f = im.fiducials()[i];
        ImagePanel::FiducialRow r;
        r.label = qstr(f.label);
        r.ras = f.ras;
        r.touched = f.trackerMm.has_value();
        r.touchedToolTip = qstr(f.trackerSource);
        r.residualMm = residuals[i];
        r.canTouch = ctx_.logic.devices().isConnected() &&
                     (!simulatedTouch || im.simulatedTouchPoint(int(i)).has_value());
        touched += r.touched ? 1 : 0;
        rows.push_back(r);
    }
    panel_.setFiducials(rows);
    // Registration.
    QString html;
    if (const auto& reg = im.registration()) {
        html = "<b>Registered</b>: " + qstr(reg->source);
        if (reg->freMm) html += QString(", FRE %1 mm").arg(mm2(*reg->freMm));
        if (const auto tre = im.expectedTreAtTargetMm())
            html += QString("; expected TRE at the target %1 mm").arg(mm2(*tre));
        html += ".<br><span style='color:#666'>Made " + qstr(reg->created) + ".</span>";
        if (auto p = im.computeRegistration(); p && reg->points > 0)
            for (const auto& w : p->result.warnings)
                html += "<br><span style='color:#b06000'>&#9888; " +
                        qstr(w.message).toHtmlEscaped() + "</span>";
    } else {
        html = QString(
                   "Not registered. %1 of %2 fiducials touched (3 or more needed; 6 or more spread "
                   "around the "
                   "target are better).")
                   .arg(touched)
                   .arg(rows.size());
    }
    panel_.setRegistration(html, im.registration().has_value(), touched >= 3);
}

void ImageController::refreshSlices() {
    ImageLogic& im = ctx_.logic.image();
    if (!im.haveVolume()) return;
    slices_.setPlan(im.entryRas(), im.targetRas());
    std::vector<std::pair<std::string, Eigen::Vector3d>> fids;
    for (const auto& f : im.fiducials()) fids.emplace_back(f.label, f.ras);
    slices_.setFiducials(fids);
}

void ImageController::refreshVolumeIn3d() {
    ImageLogic& im = ctx_.logic.image();
    Scene& scene = view_.scene();
    // The voxels are copied into the 3D view once per volume and registration.
    const void* volume = im.haveVolume() && im.registration() ? im.volume().get() : nullptr;
    const Eigen::Matrix4d reg =
        im.registration() ? im.registration()->imageToTracker.matrix() : Eigen::Matrix4d::Zero();
    if (volume == shownVolume_ && reg == shownRegistration_) return;
    shownVolume_ = volume;
    shownRegistration_ = reg;
    if (volume) {
        scene.setVolumeSlices(im.volume(), im.registration()->imageToTracker, slices_.crosshair());
        if (windowLevel_)
            scene.setVolumeSlicesWindowLevel(windowLevel_->first, windowLevel_->second);
    } else
        scene.clearVolumeSlices();
    view_.requestRender();
}

void ImageController::tick() {
    ImageLogic& im = ctx_.logic.image();
    if (!im.haveVolume()) return;
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> needle;
    if (im.registration()) {
        // A session under review: its needle, as the 3D view draws it (the slider moves both).
        const SessionReviewLogic& review = ctx_.logic.review();
        if (review.active()) {
            if (const auto n = review.needle())
                needle = std::make_pair(*im.toImage(n->baseMm), *im.toImage(n->tipMm));
        } else if (const auto n = ctx_.logic.needle()) {
            needle = std::make_pair(*im.toImage(n->baseMm), *im.toImage(n->tipMm));
        }
    }
    // Only a change redraws the slices (nothing moves, nothing is drawn: issue 16 defect 9).
    const auto same = [](const auto& a, const auto& b) {
        if (a.has_value() != b.has_value()) return false;
        return !a || ((a->first - b->first).norm() < 1e-3 && (a->second - b->second).norm() < 1e-3);
    };
    if (needleShown_ && same(needle, lastNeedle_)) return;
    needleShown_ = true;
    lastNeedle_ = needle;
    slices_.setNeedle(needle);
}

}  // namespace vrcm
