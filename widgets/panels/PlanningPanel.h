#pragma once
// The Planning section: the entry and target points (tracker frame, mm) typed in, picked in
// the 3D view or dragged there; every change is validated and recorded on an undo stack.
// Refused input (a field that is not a number, entry equal to target, a point the owner's
// reach check rejects, a locked point moved by an edit) leaves the plan unchanged and says why,
// naming the field or point. Shows the plan's depth and direction. Loading and saving plan files
// is left to the owner (signals).
#include <QString>
#include <QWidget>
#include <functional>
#include <memory>

#include "control/geometry/Geometry.h"

class QAction;
class QLineEdit;
class QUndoStack;
class QPushButton;

namespace vrcm {

class PlanningPanel : public QWidget {
    Q_OBJECT
public:
    // Returns an empty string when the plan is acceptable, else why not (e.g. "Entry is out
    // of the stage's reach: ...").
    using ReachCheck = std::function<QString(const Vector3d& entryMm, const Vector3d& targetMm)>;

    explicit PlanningPanel(QWidget* parent = nullptr);
    ~PlanningPanel() override;

    void setReachCheck(ReachCheck check);
    // Asked before the reach check for an edit (EditKind::Edit: typed, picked, dragged, the
    // point list's), not for a plan that replaces the whole (EditKind::Replace: a plan file,
    // 3D Slicer's, a navigation target): "" or why the edit may not move a point (it is locked).
    void setLockCheck(ReachCheck check);
    enum class EditKind { Edit, Replace };
    // Shows point 0 (entry) or 1 (target) as locked or not (a mark beside its name).
    void showPointLocked(int point, bool locked);
    // The starting plan (e.g. a scenario's): applied without validation by the reach check
    // and without an undo entry; the undo history is cleared.
    void resetPlan(const Vector3d& entryMm, const Vector3d& targetMm);
    // Validates and applies a plan, recording one undo step named `what` (none when the plan
    // is the present one: "unchanged", true). Returns false and shows the reason when refused
    // (the plan is unchanged then).
    bool requestPlan(const Vector3d& entryMm, const Vector3d& targetMm, const QString& what,
                     EditKind kind = EditKind::Edit);
    // Parses the six fields and requests the plan they describe ("Set plan" button, Enter).
    bool applyTypedValues();

    bool hasPlan() const;
    Vector3d entry() const;
    Vector3d target() const;
    // The message shown under the fields (an error or a confirmation) and whether it is an error.
    QString message() const;
    bool messageIsError() const;
    QUndoStack* undoStack() const;
    // Undo / Redo of the plan (Ctrl+Z / Ctrl+Shift+Z; the main window's Edit menu shows them):
    // named for the step, off while editing is. The keys work in a coordinate field too, once
    // it has no typing of its own to undo (eventFilter()).
    QAction* undoAction() const;
    QAction* redoAction() const;
    // Field `axis` (0..2) of the entry (point 0) or the target (point 1).
    QLineEdit* field(int point, int axis) const;
    // Turned off while a run goes on.
    void setEditingEnabled(bool enabled);
    // Reflects the view's pick mode on the pick buttons: 0 none, 1 entry, 2 target.
    void showPickMode(int mode);
    // Shows a message (e.g. from the view: "click on the skin").
    void showMessage(const QString& text, bool error);

    // Parses six texts (entry x, y, z, target x, y, z) into points; returns "" or an error
    // naming the field. Checks numbers, finiteness and entry != target, nothing else.
    static QString parsePlanFields(const QStringList& texts, Vector3d& entryMm, Vector3d& targetMm);

signals:
    void planChanged(const Eigen::Vector3d& entryMm, const Eigen::Vector3d& targetMm);
    void pickRequested(int mode);
    void loadPlanRequested();
    void savePlanRequested();

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

  private:
    friend class PlanCommand;
    void apply(const Vector3d& entryMm, const Vector3d& targetMm);
    void updateUndoActions();
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
