#pragma once
// File > Open scene / Save scene as (devices/files/SceneFile.h): the whole station set-up in one
// file (world, plan, device URLs, accepted calibrations, workflow choice, camera), and the last
// scene reopened at start (QSettings "lastScene"), as 3D Slicer users keep a .mrml scene.
#include <QObject>
#include <QString>

#include "app/planner/controllers/ControllerContext.h"

namespace vrcm {

class ViewWidget;

class SceneController : public QObject {
    Q_OBJECT
  public:
    // `syncChoice` makes the Workflow panel's choice the logic's before a scene is saved.
    SceneController(ControllerContext ctx, ViewWidget& view, std::function<void()> syncChoice);

    void openSceneFile();
    void saveSceneFile();
    // "" or the error (in the log and the status bar too). The file becomes the last scene.
    QString openScene(const QString& path);
    QString saveScene(const QString& path);
    // At start: the last scene opened or saved, if there is one; a scene that no longer opens
    // is said in the log and forgotten (the station starts on its default).
    // True when a last scene was opened.
    bool reopenLastScene();

  private:
    ControllerContext ctx_;
    ViewWidget& view_;
    std::function<void()> syncChoice_;
};

}  // namespace vrcm
