// Opens the planner's main window under Xvfb, renders the default scene, grabs it, and checks
// that the entry and target spheres are drawn where the camera projects them.
#include <gtest/gtest.h>

#include <QVTKOpenGLNativeWidget.h>
#include <QAction>
#include <QApplication>
#include <QImage>
#include <QLabel>
#include <QRegularExpression>
#include <QSettings>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTest>

#include "app/planner/MainWindow.h"
#include "devices/files/Scenario.h"
#include "render/Scene.h"
#include "widgets/view/ViewWidget.h"

namespace {

// Fraction of pixels within `radius` of (x, y) whose colour is close to `rgb` (0..1).
double colourFraction(const QImage& img, int x, int y, int radius, const double rgb[3]) {
    int hits = 0, total = 0;
    for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
            const int px = x + dx, py = y + dy;
            if (px < 0 || py < 0 || px >= img.width() || py >= img.height()) continue;
            ++total;
            const QColor c = img.pixelColor(px, py);
            // Shading changes brightness; compare hue-like channel dominance instead of values.
            const double r = c.redF(), g = c.greenF(), b = c.blueF();
            const bool greenish = g > 0.25 && g > 1.4 * r && g > 1.4 * b;
            const bool reddish = r > 0.25 && r > 1.8 * g && r > 1.8 * b;
            const bool wantGreen = rgb[1] > rgb[0];
            if (wantGreen ? greenish : reddish) ++hits;
        }
    }
    return total ? double(hits) / total : 0.0;
}

}  // namespace

TEST(MainWindow, DrawsEntryAndTargetSpheres) {
    vrcm::Scenario s;
    s.name = "test";
    s.plan.entryMm = {40, 30, 20};
    s.plan.targetMm = {-30, -20, -60};

    vrcm::MainWindow window;
    window.resize(1100, 750);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    window.setScenario(s);
    QTest::qWait(100);

    vrcm::ViewWidget* view = window.view();
    const QImage img = view->captureScene();
    ASSERT_FALSE(img.isNull());
    ASSERT_GT(img.width(), 100);

    const vrcm::Scene& scene = view->scene();
    for (const auto& [point, colour] :
         {std::pair{s.plan.entryMm, vrcm::Scene::kEntryColor},
          std::pair{s.plan.targetMm, vrcm::Scene::kTargetColor}}) {
        const Eigen::Vector2d p = scene.worldToDisplay(point);
        const int x = int(p.x()), y = img.height() - 1 - int(p.y());
        ASSERT_GE(x, 0);
        ASSERT_LT(x, img.width());
        ASSERT_GE(y, 0);
        ASSERT_LT(y, img.height());
        EXPECT_GT(colourFraction(img, x, y, 3, colour), 0.6)
            << "sphere colour missing at its projected position (" << x << ", " << y << ")";
    }
    // And not everywhere: a corner of the view shows the background, not a sphere colour.
    EXPECT_LT(colourFraction(img, 5, 5, 3, vrcm::Scene::kEntryColor), 0.1);

    // The whole-window grab (Qt side) also contains the view.
    const QString out = QString(VRCM_BINARY_DIR) + "/test-main-window.png";
    EXPECT_TRUE(window.saveScreenshot(out));
    QImage saved(out);
    EXPECT_EQ(saved.size(), window.size() * window.devicePixelRatioF());
}

// Help > Diagnostics follows the monitor while it is open (issue 16, defect 9): the idle
// figures appear once the first second has been sampled.
TEST(MainWindow, DiagnosticsDialogIsLive) {
    vrcm::MainWindow w;
    w.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
    QAction* open = w.findChild<QAction*>("diagnosticsAction");
    ASSERT_NE(open, nullptr);
    open->trigger();
    QLabel* text = nullptr;
    for (QWidget* top : QApplication::topLevelWidgets())
        if (top->isVisible() && top->objectName() == "diagnostics")
            text = top->findChild<QLabel*>("messageText");
    ASSERT_NE(text, nullptr) << "the dialog did not open";
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return text->text().contains(QRegularExpression("idle: \\d+ s")); }, 10000))
        << text->text().toStdString();
    open->trigger();  // opened again: raised, still one dialog that follows
    QTest::qWait(1200);
    EXPECT_TRUE(text->text().contains("idle: ")) << text->text().toStdString();
    for (QWidget* top : QApplication::topLevelWidgets())
        if (top->objectName() == "diagnostics") top->close();
}

TEST(MainWindow, SpheresHiddenWithoutPlan) {
    vrcm::MainWindow window;
    window.resize(900, 600);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    vrcm::Scene& scene = window.view()->scene();
    scene.clearPlan();
    const Eigen::Vector3d entry(40, 30, 20);
    const QImage img = window.view()->captureScene();
    const Eigen::Vector2d p = scene.worldToDisplay(entry);
    EXPECT_LT(colourFraction(img, int(p.x()), img.height() - 1 - int(p.y()), 3,
                             vrcm::Scene::kEntryColor),
              0.1);
}

int main(int argc, char** argv) {
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);        // no data of the tests in the user's folders
    QApplication::setOrganizationName("vrcm-test");  // keep test settings apart from the user's
    QApplication::setApplicationName("vrcm-planner-test");
    QApplication::setStyle("Fusion");
    QSettings().clear();  // every run starts from the default layout and choices
    QTemporaryDir sessions;  // the runs' session logs, gone with the test
    QSettings().setValue("sessionsFolder", sessions.path());
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
