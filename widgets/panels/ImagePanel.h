#pragma once
// The Image section (issue 14): planning on a CT or MR volume and registering it to the
// tracker, as 3D Slicer's Volumes module and SlicerIGT's Fiducial Registration Wizard offer it:
//   - Volume: open a file or DICOM folder, or the scenario's sample phantom; what is loaded.
//   - Plan on the image: entry and target in image RAS (mm), picked on a slice view; whether
//     the station's plan follows it (it does once the image is registered).
//   - Fiducials: a Markups-style table (label, R A S on the image, whether touched, the
//     residual after registration); add by a pick on a slice, detect bright markers, touch the
//     selected one with the calibrated needle, load and save point lists.
//   - Registration ImageToTracker: register, the FRE, the expected TRE at the target, warnings,
//     where it came from; load and save it as an ITK transform file (.tfm).
// It shows what the owner hands it and reports what the user asks; it decides nothing.
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>
#include <optional>

#include "control/geometry/Geometry.h"

class QTableWidget;
class QPushButton;

namespace vrcm {

class ImagePanel : public QWidget {
    Q_OBJECT
  public:
    explicit ImagePanel(QWidget* parent = nullptr);
    ~ImagePanel() override;

    void setVolumeText(const QString& text, bool haveVolume);
    // The image plan's points (image RAS) and one line on how the station uses it.
    void setImagePlan(const std::optional<Vector3d>& entryRas,
                      const std::optional<Vector3d>& targetRas, const QString& status,
                      bool statusIsProblem);
    struct FiducialRow {
        QString label;
        Vector3d ras = Vector3d::Zero();
        bool touched = false;
        QString touchedToolTip;            // where the tracker point came from
        std::optional<double> residualMm;  // under the registration in force
        bool canTouch = false;             // a touch can be made now
    };
    void setFiducials(const QVector<FiducialRow>& rows);
    int selectedFiducial() const;  // -1 when none
    void selectFiducial(int row);
    // The registration's description (rich text); whether one is in force; whether Register
    // can run (at least 3 touched fiducials).
    void setRegistration(const QString& html, bool registered, bool canRegister);
    // While a touch is being recorded: its progress line, the buttons off; empty text: done.
    void setTouchProgress(const QString& text);
    // Runs and calibrations lock the set-up.
    void setEditingEnabled(bool enabled);
    // Which pick the slice views are in (0 none, 1 entry, 2 target, 3 fiducial): the buttons
    // show it checked.
    void showPickMode(int mode);

    QTableWidget* fiducialTable() const;
    QPushButton* button(const QString& objectName) const;

  signals:
    void openVolumeRequested();
    void samplePhantomRequested();
    void closeVolumeRequested();
    void pickRequested(int mode);  // 1 entry, 2 target, 3 fiducial; 0 leaves a pick
    void loadPlanRequested();
    void savePlanRequested();
    void detectRequested();
    void removeFiducialRequested(int row);
    void loadFiducialsRequested();
    void saveFiducialsRequested();
    void touchRequested(int row);
    void loadTrackerPointsRequested();
    void registerRequested();
    void loadRegistrationRequested();
    void saveRegistrationRequested();
    void clearRegistrationRequested();
    void fiducialSelected(int row);

  private:
    struct Impl;
    std::unique_ptr<Impl> d;
    void updateButtons();
};

}  // namespace vrcm
