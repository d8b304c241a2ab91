#include "app/planner/controllers/SceneController.h"

#include <QFileInfo>
#include <QSettings>

#include "devices/files/SceneFile.h"
#include "render/Scene.h"
#include "widgets/view/ViewWidget.h"

namespace vrcm {

namespace {
constexpr const char* kLastSceneKey = "lastScene";
}

SceneController::SceneController(ControllerContext ctx, ViewWidget& view,
                                 std::function<void()> syncChoice)
    : QObject(&ctx.window), ctx_(ctx), view_(view), syncChoice_(std::move(syncChoice)) {}

void SceneController::openSceneFile() {
    const QString path = ctx_.dialogs.openPath(
        "Open scene", "vrcm scenes (*.vrcm-scene.json *.json);;All files (*)");
    if (!path.isEmpty()) openScene(path);
}

void SceneController::saveSceneFile() {
    const QString path = ctx_.dialogs.savePath("Save scene", "station.vrcm-scene.json",
                                               "vrcm scenes (*.vrcm-scene.json)");
    if (!path.isEmpty()) saveScene(path);
}

QString SceneController::openScene(const QString& path) {
    const Result<StationScene> scene = loadSceneFile(path.toStdString());
    Status s;
    if (!scene) {
        s = Status::failure(scene.error());
        ctx_.logic.log(LogLevel::Error, "Scene not opened: " + s.message());
    } else {
        s = ctx_.logic.applyScene(*scene, QFileInfo(path).fileName().toStdString());
    }
    if (!s.ok()) {
        const QString why = qstr(s.message());
        ctx_.message("Scene not opened: " + why, 15000);
        return why;
    }
    if (scene->camera) {
        Scene::CameraPose pose;
        pose.positionMm = scene->camera->positionMm;
        pose.focalPointMm = scene->camera->focalPointMm;
        pose.viewUp = scene->camera->viewUp;
        pose.viewAngleDeg = scene->camera->viewAngleDeg;
        view_.scene().setCamera(pose);
        view_.requestRender();
    }
    QSettings().setValue(kLastSceneKey, QFileInfo(path).absoluteFilePath());
    ctx_.message("Scene opened: " + path, 8000);
    return {};
}

QString SceneController::saveScene(const QString& path) {
    if (syncChoice_) syncChoice_();
    StationScene scene = ctx_.logic.scene();
    const Scene::CameraPose c = view_.scene().camera();
    scene.camera = SceneCamera{c.positionMm, c.focalPointMm, c.viewUp, c.viewAngleDeg};
    const Status s = vrcm::saveSceneFile(path.toStdString(), scene);
    if (!s.ok()) {
        ctx_.logic.log(LogLevel::Error, "Scene not saved: " + s.message());
        ctx_.message("Scene not saved: " + qstr(s.message()), 15000);
        return qstr(s.message());
    }
    QSettings().setValue(kLastSceneKey, QFileInfo(path).absoluteFilePath());
    ctx_.logic.log(LogLevel::Info, "Scene saved to " + path.toStdString() + ".");
    ctx_.message("Scene saved: " + path, 8000);
    return {};
}

bool SceneController::reopenLastScene() {
    const QString last = QSettings().value(kLastSceneKey).toString();
    if (last.isEmpty()) return false;
    if (!QFileInfo::exists(last)) {
        ctx_.logic.log(LogLevel::Warning, "The last scene " + last.toStdString() +
                                              " is gone: starting on the default.");
        QSettings().remove(kLastSceneKey);
        return false;
    }
    if (openScene(last).isEmpty()) return true;
    QSettings().remove(kLastSceneKey);
    return false;
}

}  // namespace vrcm
