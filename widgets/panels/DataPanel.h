#pragma once
// The Data section, where a 3D Slicer user looks for what is loaded: a list of what the 3D view
// draws, each with a visibility checkbox, in the order plan, needle, robot, phantom and frame
// (flat: at 1280x720 a tree with folders did not fit the panel), with Show all and Hide all.
// The panel knows items by the integer ids its owner gives them and only reports what the user
// asks (visibilityToggled); the owner shows and hides, then tells the panel what is drawn and
// visible (updateSceneItem). No VTK here: the owner binds it to the
// render layer.
#include <QString>
#include <QVector>
#include <QWidget>
#include <memory>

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

  signals:
    void visibilityToggled(int id, bool visible);
    // The section came into view (the owner refreshes what it shows).
    void shown();

  protected:
    void showEvent(QShowEvent* event) override;

  private:
    QTreeWidgetItem* sceneItem(int id) const;
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace vrcm
