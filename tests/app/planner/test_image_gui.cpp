// Planning on an image in the window, under Xvfb (issue 14's GUI test): the sample phantom
// opened, the slice views shown, the target picked on the axial view, the fiducials touched
// with the (ideal) calibrated needle through the simulated tracker, registered, the station's
// plan following the image plan, Hybrid run to the end, and the path and the needle drawn on
// the slice views (their pixels).
#include <gtest/gtest.h>

#include <QAction>
#include <QComboBox>
#include <QListWidget>
#include <QMouseEvent>
#include <QPushButton>
#include <QStatusBar>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <filesystem>

#include "app/planner/MainWindow.h"
#include "app/planner/logic/CalibrationLogic.h"
#include "app/planner/logic/ImageLogic.h"
#include "app/planner/logic/PlannerLogic.h"
#include "app/planner/logic/PlanningLogic.h"
#include "app/planner/logic/RunLogic.h"
#include "devices/files/ScenarioFile.h"
#include "devices/images/VolumeIo.h"
#include "devices/phantom/Phantom.h"
#include "tests/app/planner/GuiTestSupport.h"
#include "widgets/common/EStopDialog.h"
#include "widgets/view/SliceViewsWidget.h"

using vrcm::MainWindow;
using vrcm::Vector3d;

namespace {

struct Shown {
    MainWindow w;
    Shown() {
        w.resize(1280, 900);
        w.show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(&w));
        w.setScenario(vrcm::loadScenario("default"));
        auto* speed = w.findChild<QComboBox*>("speedCombo");
        if (speed) speed->setCurrentIndex(speed->count() - 1);  // as fast as possible
    }
    vrcm::ImageLogic& image() { return w.logic().image(); }
    vrcm::SliceViewsWidget* slices() { return w.findChild<vrcm::SliceViewsWidget*>("sliceViews"); }
    QPushButton* button(const char* name) { return w.findChild<QPushButton*>(name); }
};

// A left click at a point of a slice view (its widget coordinates from the scene's display
// coordinates), as a user clicks.
void clickAt(vrcm::SliceViewWidget& view, const Vector3d& ras) {
    const QPointF p = view.displayToWidget(view.scene().rasToDisplay(ras));
    QWidget* target = view.interactionWidget();
    QMouseEvent press(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
    QCoreApplication::sendEvent(target, &press);
    QMouseEvent release(QEvent::MouseButtonRelease, p, Qt::LeftButton, Qt::NoButton,
                        Qt::NoModifier);
    QCoreApplication::sendEvent(target, &release);
}

// How close a pixel is to an RGB colour in [0, 1] (max channel difference, 0-255).
int colourDistance(const QColor& c, const double rgb[3]) {
    return std::max({std::abs(c.red() - int(rgb[0] * 255)), std::abs(c.green() - int(rgb[1] * 255)),
                     std::abs(c.blue() - int(rgb[2] * 255))});
}

// Pixels of `colour` within `radius` px of the display point (image rows top-down).
int pixelsNear(const QImage& image, const Eigen::Vector2d& display, const double colour[3],
               int radius = 3) {
    int n = 0;
    const int cx = int(std::lround(display.x())),
              cy = image.height() - 1 - int(std::lround(display.y()));
    for (int y = cy - radius; y <= cy + radius; ++y)
        for (int x = cx - radius; x <= cx + radius; ++x)
            if (x >= 0 && y >= 0 && x < image.width() && y < image.height() &&
                colourDistance(image.pixelColor(x, y), colour) < 60)
                ++n;
    return n;
}

}  // namespace

TEST(ImageGui, PhantomPickTargetOnAxialTouchRegisterRunAndThePathOnTheSlices) {
    Shown s;
    MainWindow& w = s.w;
    ASSERT_NE(s.slices(), nullptr);
    EXPECT_FALSE(s.slices()->isVisible()) << "no volume, no slice views";
    QAction* open = w.findChild<QAction*>("openSamplePhantomAction");
    ASSERT_NE(open, nullptr);
    open->trigger();
    ASSERT_TRUE(s.image().haveVolume());
    EXPECT_TRUE(s.slices()->isVisible());
    ASSERT_TRUE(s.image().simulatedPhantom().has_value());
    const vrcm::PhantomDesign design = *s.image().simulatedPhantom();

    // Run refused while the plan is on an unregistered image.
    ASSERT_TRUE(w.logic().calibration().setIdealSelected(true).ok());
    EXPECT_NE(w.startRun(), "");

    // The target picked on the axial view: 3 mm to the patient's right of the lesion centre,
    // in the axial plane through it.
    const Vector3d picked = design.targetRas + Vector3d(3.0, 0.0, 0.0);
    s.slices()->setCrosshair(design.targetRas);
    QTest::qWait(100);
    QTest::mouseClick(s.button("pickImageTarget"), Qt::LeftButton);
    EXPECT_EQ(s.slices()->pickMode(), vrcm::SliceViewWidget::PickMode::Target);
    clickAt(s.slices()->view(0), picked);
    EXPECT_EQ(s.slices()->pickMode(), vrcm::SliceViewWidget::PickMode::None)
        << "one pick, then back";
    ASSERT_TRUE(s.image().targetRas().has_value());
    // Within a display pixel of the point clicked (the view shows about 1 mm per pixel or finer).
    EXPECT_LT((*s.image().targetRas() - picked).norm(), 1.5) << s.image().targetRas()->transpose();
    EXPECT_LT(std::abs(s.image().targetRas()->z() - design.targetRas.z()), 1e-6)
        << "on the axial plane";

    // Every fiducial touched through the simulated tracker, then registered.
    auto* table = w.findChild<QTableWidget*>("fiducialTable");
    ASSERT_NE(table, nullptr);
    ASSERT_EQ(table->rowCount(), int(design.fiducials.size()));
    w.showModule("Image");
    for (int i = 0; i < table->rowCount(); ++i) {
        table->selectRow(i);
        ASSERT_TRUE(s.button("touchFiducial")->isEnabled()) << i;
        int done = 0;
        const auto c = QObject::connect(&w.logic(), &vrcm::PlannerLogic::touchFinished,
                                        [&](int, bool ok, const QString& text) {
                                            EXPECT_TRUE(ok) << text.toStdString();
                                            ++done;
                                        });
        QTest::mouseClick(s.button("touchFiducial"), Qt::LeftButton);
        ASSERT_TRUE(QTest::qWaitFor([&] { return done == 1; }, 60000)) << i;
        QObject::disconnect(c);
    }
    EXPECT_EQ(table->item(0, 4)->text(), "yes");
    ASSERT_TRUE(s.button("registerFiducials")->isEnabled());
    QTest::mouseClick(s.button("registerFiducials"), Qt::LeftButton);
    ASSERT_TRUE(s.image().registration().has_value());
    // The touches carry the simulated touch error (0.5 mm RMS) and the tracker's noise: the FRE
    // is of that order, not zero, and the residuals are in the table.
    EXPECT_GT(*s.image().registration()->freMm, 0.01);
    EXPECT_LT(*s.image().registration()->freMm, 3.0);
    EXPECT_NE(table->item(0, 5)->text(), "-");
    // The station's plan is the image plan through the registration.
    const vrcm::Plan plan = w.logic().planning().plan();
    EXPECT_LT(
        (s.image().registration()->imageToTracker * *s.image().targetRas() - plan.targetMm).norm(),
        1e-6);

    // The path on the slice view along it, before the run: its pixels between entry and target,
    // none off the line.
    s.slices()->setPathViewVisible(true);
    s.slices()->setPathViewOrientation(vrcm::SliceOrientation::AlongPath);
    QTest::qWait(200);
    vrcm::SliceViewWidget& along = s.slices()->view(3);
    const auto countAlong = [&](const double colour[3]) {
        along.renderNow();
        const QImage img = along.captureSlice();
        EXPECT_FALSE(img.isNull());
        const Vector3d e = *s.image().entryRas(), t = *s.image().targetRas();
        int n = 0;
        for (const double f : {0.25, 0.5, 0.75})
            n += pixelsNear(img, along.scene().rasToDisplay(e + f * (t - e)), colour) > 0;
        const Eigen::Vector2d de = along.scene().rasToDisplay(e),
                              dt = along.scene().rasToDisplay(t);
        const Eigen::Vector2d across = Eigen::Vector2d(-(dt - de).y(), (dt - de).x()).normalized();
        EXPECT_EQ(pixelsNear(img, 0.5 * (de + dt) + 40.0 * across, colour, 2), 0) << "off the line";
        return n;
    };
    EXPECT_EQ(countAlong(vrcm::SliceScene::kPathColor), 3)
        << "the planned path on the slice along it";

    // Hybrid to the end; the tip ends near the picked target on the image.
    QString finalTip;
    QObject::connect(&w.logic(), &vrcm::PlannerLogic::logged,
                     [&](vrcm::LogLevel, const QString& text) {
                         if (text.startsWith("Final tip on the image")) finalTip = text;
                     });
    vrcm::testing::runToEndIdeal(w, 300);
    EXPECT_TRUE(finalTip.contains("mm from the planned target")) << finalTip.toStdString();
    EXPECT_TRUE(finalTip.contains("from the lesion centre")) << finalTip.toStdString();

    // After the insertion the live needle lies along the path on that view.
    QTest::qWait(200);
    EXPECT_GE(countAlong(vrcm::SliceScene::kNeedleColor), 2) << "the needle drawn on the slice";
}

// Issue 14: "pick the series when there are several". A DICOM folder holding two series opens
// only after the user chose one (a non-modal choice with its own E-STOP); the one chosen is
// the one read.
TEST(ImageGui, ADicomFolderOfTwoSeriesAsksWhichToOpen) {
    QTemporaryDir dir;
    ASSERT_TRUE(dir.isValid());
    auto design = vrcm::designPhantom(vrcm::loadScenario("default"), {});
    ASSERT_TRUE(design.ok());
    vrcm::Volume v = vrcm::renderPhantom(*design);
    const std::string merged = dir.filePath("merged").toStdString();
    std::filesystem::create_directories(merged);
    std::string uids[2];
    for (int k = 0; k < 2; ++k) {
        vrcm::DicomSeriesWriteOptions o;
        o.studyUid = "2.25.1001";
        o.frameOfReferenceUid = "2.25.1002";
        o.seriesUid = uids[k] = "2.25.200" + std::to_string(k);
        o.instanceUidRoot = "2.25.300" + std::to_string(k);
        o.seriesNumber = k + 1;
        o.seriesDescription = k == 0 ? "first series" : "second series";
        const std::string folder = dir.filePath(QString("s%1").arg(k)).toStdString();
        ASSERT_TRUE(vrcm::writeDicomSeries(v, folder, o).ok());
        for (const auto& f : std::filesystem::directory_iterator(folder))
            std::filesystem::rename(
                f.path(), merged + "/s" + std::to_string(k) + "-" + f.path().filename().string());
    }
    Shown s;
    s.w.openVolume(QString::fromStdString(merged));
    EXPECT_FALSE(s.image().haveVolume()) << "nothing opened before the choice";
    auto* choice = s.w.findChild<vrcm::EStopDialog*>("dicomSeriesChoice");
    ASSERT_NE(choice, nullptr);
    auto* list = choice->findChild<QListWidget*>("choices");
    ASSERT_NE(list, nullptr);
    ASSERT_EQ(list->count(), 2);
    EXPECT_TRUE(list->item(1)->text().contains("second series"))
        << list->item(1)->text().toStdString();
    EXPECT_NE(choice->estopButton(), nullptr);
    list->setCurrentRow(1);
    QTest::mouseClick(choice->findChild<QPushButton*>("choose"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return s.image().haveVolume(); }, 30000));
    EXPECT_EQ(s.image().volume()->source.seriesUid, uids[1]);
    EXPECT_EQ(s.image().volume()->source.format, "DICOM");
}
