#pragma once
// The Data section, where a 3D Slicer user looks for what is loaded:
//   - Scene: a list of what the 3D view draws, each with a visibility checkbox, in the order
//     plan, needle, robot, phantom and frame (flat: at 1280x720 a tree with folders did not fit
//     the panel), with Show all and Hide all. Items are known by the integer ids the owner gives
//     them; the panel reports what the user asks (visibilityToggled), the owner shows and hides,
//     then tells the panel what is drawn and visible (updateSceneItem).
//   - Transforms: the transform hierarchy as a tree (the tracker at the root); the selected
//     transform's 4x4 matrix (mm), read-only, with a Copy button.
//   - Points: the plan's points as a Slicer Markups table (Lock, name, x y z in the tracker
//     frame, mm), editable in place. An edit is reported (pointEdited), never applied here: the
//     owner validates it and answers with the points as they now are (setPoints). A locked
//     point's coordinates are not editable; trying says so (lockedPointEditAttempted).
// No VTK here: the owner binds it to the render layer and the logic.
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>

#include "control/geometry/Geometry.h"

class QLabel;
class QTableWidget;
class QTreeWidget;
class QTreeWidgetItem;

namespace vrcm {

class DataPanel : public QWidget {
    Q_OBJECT
  public:
    explicit DataPanel(QWidget* parent = nullptr);
    ~DataPanel() override;

    // ---- the scene tree ------------------------------------------------------------------
    struct SceneRow {
        int id = 0;       // the owner's id, reported back by visibilityToggled()
        QString name;     // "Entry", "Needle model", ...
        QString toolTip;  // what it is
    };
    // The rows, in order. Replaces any earlier rows.
    void setSceneRows(const QVector<SceneRow>& rows);
    // Whether item `id` has something drawn (greyed, "not drawn" when not) and is visible
    // (its checkbox); reports nothing.
    void updateSceneItem(int id, bool drawn, bool visible);
    bool sceneItemChecked(int id) const;
    bool sceneItemDrawn(int id) const;
    // Ticks or unticks item `id` as a click on its checkbox does (visibilityToggled follows).
    void setSceneItemChecked(int id, bool checked);
    QTreeWidget* sceneTree() const;

    // ---- the transform hierarchy ---------------------------------------------------------
    struct TransformRow {
        QString name;         // "NeedleToTracker"
        QString parent;       // its parent's name; empty for the root
        QString description;  // what it maps, where it comes from
        QString status;       // "live: OK, ...", "no tracker connected", ...
        QString matrix;       // four rows of text; empty while unknown
    };
    // The hierarchy now. The tree is rebuilt only when its names or nesting change (the
    // selection and expansion stay); the selected transform's matrix and status follow.
    void setTransforms(const QVector<TransformRow>& rows);
    QString selectedTransform() const;
    void selectTransform(const QString& name);
    // What the matrix view shows for the selection (the text Copy puts on the clipboard).
    QString matrixText() const;
    QTreeWidget* transformTree() const;

    // ---- the point list ------------------------------------------------------------------
    struct PointRow {
        QString name;    // "Entry"
        QString colour;  // its colour in the 3D view ("#33d94d")
        Vector3d mm = Vector3d::Zero();
        bool locked = false;
    };
    void setPoints(const QVector<PointRow>& rows);
    QTableWidget* pointTable() const;
    // Commits `text` into coordinate `axis` (0..2) of point `row`, as typing into its cell and
    // pressing Enter does: pointEdited(), or for a locked point lockedPointEditAttempted().
    void editPoint(int row, int axis, const QString& text);
    // Ticks or unticks a point's Lock box as a click does (lockToggled follows).
    void setPointLocked(int row, bool locked);
    bool pointLocked(int row) const;
    // The coordinate cells are not editable while a run goes on (the Lock boxes stay).
    void setPointEditingEnabled(bool enabled);
    // Under the table: the last edit's outcome.
    void showPointMessage(const QString& text, bool error);
    QString pointMessage() const;

  signals:
    void visibilityToggled(int id, bool visible);
    void pointEdited(int row, int axis, const QString& text);
    void lockToggled(int row, bool locked);
    void lockedPointEditAttempted(int row);
    // The section came into view (the owner refreshes what it shows).
    void shown();

  protected:
    void showEvent(QShowEvent* event) override;

  private:
    QTreeWidgetItem* sceneItem(int id) const;
    void showSelectedTransform();
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
