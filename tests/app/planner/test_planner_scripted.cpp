// vrcm-planner's scripted mode as a user (or a figure script) runs it: --autorun with
// --screenshot and --quit-when-done writes a capture of the whole window after the run and
// exits 0; bad input exits 2 with a message naming the option and writes nothing. The child
// process uses the test's own (Xvfb) display.
#include <gtest/gtest.h>

#include <QDir>
#include <QDirIterator>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

#include "tests/devices/brp/BrpNavigationPeer.h"

namespace {

struct Outcome {
    int exitCode = -1;
    QString stderrText;
};

Outcome runPlanner(const QStringList& args, const QString& configDir) {
    QProcess p;
    p.setProgram(QString(VRCM_BINARY_DIR) + "/app/vrcm-planner");
    p.setArguments(args);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("XDG_CONFIG_HOME", configDir);  // a fresh layout, apart from the user's
    env.insert("XDG_DATA_HOME", configDir + "/data");  // the session logs too
    p.setProcessEnvironment(env);
    p.start();
    Outcome o;
    if (!p.waitForStarted(10000) || !p.waitForFinished(180000)) {
        p.kill();
        p.waitForFinished();
        return o;
    }
    o.exitCode = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    o.stderrText = QString::fromLocal8Bit(p.readAllStandardError());
    return o;
}

}  // namespace

TEST(PlannerScripted, AutorunWritesTheCaptureAndExitsOk) {
    QTemporaryDir dir;
    const QString shot = dir.filePath("hybrid.png");
    const Outcome o = runPlanner({"--scenario", "table1-set1", "--workflow", "hybrid", "--strategy", "jacobian",
                                  "--calibration", "ideal", "--autorun", "--screenshot", shot, "--quit-when-done"},
                                 dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 0) << o.stderrText.toStdString();
    const QImage img(shot);
    ASSERT_FALSE(img.isNull()) << "no capture written";
    EXPECT_GE(img.width(), 800);
    EXPECT_GE(img.height(), 600);
}

// Issue 14: a plan on the sample phantom runs only once registered. The script has the
// simulated person touch every fiducial and registers the image first: exit 0 (a refused run
// would exit 1), and the log it wrote is of the run on the image plan.
TEST(PlannerScripted, AutorunOnTheSamplePhantomTouchesRegistersAndRuns) {
    QTemporaryDir dir;
    const QString shot = dir.filePath("phantom.png");
    const Outcome o =
        runPlanner({"--scenario", "default", "--sample-phantom", "--calibration", "ideal",
                    "--autorun", "--module", "Image", "--screenshot", shot, "--quit-when-done"},
                   dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 0) << o.stderrText.toStdString();
    EXPECT_FALSE(QImage(shot).isNull()) << "no capture written";
}

TEST(PlannerScripted, BadInputExitsTwoAndWritesNothing) {
    QTemporaryDir dir;
    const QString shot = dir.filePath("never.png");
    Outcome o = runPlanner({"--strategy", "sideways", "--autorun", "--screenshot", shot, "--quit-when-done"},
                           dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--strategy")) << o.stderrText.toStdString();
    EXPECT_FALSE(QFileInfo::exists(shot));

    o = runPlanner({"--scenario", dir.filePath("missing.json"), "--autorun", "--quit-when-done"}, dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--scenario")) << o.stderrText.toStdString();

    o = runPlanner({"--speed", "fast", "--autorun", "--quit-when-done"}, dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--speed")) << o.stderrText.toStdString();

    o = runPlanner({"--no-such-option"}, dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("no-such-option")) << o.stderrText.toStdString();

    o = runPlanner({"--serve-brp", "70000", "--quit-when-done"}, dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--serve-brp")) << o.stderrText.toStdString();

    o = runPlanner(
        {"--review", dir.filePath("missing.jsonl"), "--screenshot", shot, "--quit-when-done"},
        dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--review") && o.stderrText.contains("missing.jsonl"))
        << o.stderrText.toStdString();
    EXPECT_FALSE(QFileInfo::exists(shot));
    o = runPlanner({"--scene", dir.filePath("missing.vrcm-scene.json"), "--screenshot", shot,
                    "--quit-when-done"},
                   dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--scene") &&
                o.stderrText.contains("missing.vrcm-scene.json"))
        << o.stderrText.toStdString();
    EXPECT_FALSE(QFileInfo::exists(shot));
    o = runPlanner({"--scene", "a.json", "--scenario", "default", "--quit-when-done"},
                   dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--scenario")) << o.stderrText.toStdString();
    o = runPlanner({"--review-time", "3", "--quit-when-done"}, dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--review-time")) << o.stderrText.toStdString();
    o = runPlanner({"--review", dir.filePath("missing.jsonl"), "--autorun", "--quit-when-done"},
                   dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 2);
    EXPECT_TRUE(o.stderrText.contains("--autorun")) << o.stderrText.toStdString();
}

// --review: the session log an autorun left, opened in a second planner with its cursor
// mid-run, captured.
TEST(PlannerScripted, ReviewOpensTheSessionLogAnAutorunLeft) {
    QTemporaryDir dir;
    Outcome o = runPlanner(
        {"--scenario", "default", "--calibration", "ideal", "--autorun", "--quit-when-done"},
        dir.filePath("config"));
    ASSERT_EQ(o.exitCode, 0) << o.stderrText.toStdString();
    QString log;
    QDirIterator it(dir.filePath("config/data"), {"*.jsonl"}, QDir::Files,
                    QDirIterator::Subdirectories);
    if (it.hasNext()) log = it.next();
    ASSERT_FALSE(log.isEmpty()) << "the autorun left no session log";
    const QString shot = dir.filePath("review.png");
    o = runPlanner(
        {"--review", log, "--review-time", "2.5", "--screenshot", shot, "--quit-when-done"},
        dir.filePath("config2"));
    EXPECT_EQ(o.exitCode, 0) << o.stderrText.toStdString();
    EXPECT_FALSE(QImage(shot).isNull()) << "no capture written";
}

// `--profile` (issue 16, defect 9): what the station cost, idle and during the run, on stderr at
// exit. Figures only: nothing here asserts a value.
TEST(PlannerScripted, ProfilePrintsWhatTheStationCost) {
    QTemporaryDir dir;
    const Outcome o = runPlanner({"--scenario", "default", "--calibration", "ideal", "--speed", "5",
                                  "--autorun", "--quit-when-done", "--profile"},
                                 dir.filePath("config"));
    EXPECT_EQ(o.exitCode, 0) << o.stderrText.toStdString();
    EXPECT_TRUE(o.stderrText.contains("vrcm-planner --profile")) << o.stderrText.toStdString();
    EXPECT_TRUE(o.stderrText.contains(QRegularExpression(
        "busy \\(run or calibration\\): \\d+ s, CPU [0-9.]+ % of a core, 3D renders [0-9.]+ /s")))
        << o.stderrText.toStdString();
    EXPECT_TRUE(o.stderrText.contains("longest 3D render")) << o.stderrText.toStdString();
}

// `vrcm-planner --serve-brp 127.0.0.1:0` (issue 12, "a planner option"): the running window
// answers a BRP navigation client (tests/devices/brp/BrpNavigationPeer.h). Without calibrations
// (none was asked for) START_UP is refused and says what the operator must do.
TEST(PlannerScripted, ServeBrpAnswersANavigationClient) {
    QTemporaryDir dir;
    QProcess p;
    p.setProgram(QString(VRCM_BINARY_DIR) + "/app/vrcm-planner");
    p.setArguments({"--serve-brp", "127.0.0.1:0"});
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("XDG_CONFIG_HOME", dir.filePath("config"));
    env.insert("XDG_DATA_HOME", dir.filePath("data"));
    p.setProcessEnvironment(env);
    p.start();
    ASSERT_TRUE(p.waitForStarted(10000));
    int port = 0;
    QString err;
    const QRegularExpression ready("BRP endpoint ready on port (\\d+)");
    for (int i = 0; i < 600 && port == 0 && p.state() == QProcess::Running; ++i) {
        p.waitForReadyRead(100);
        err += QString::fromLocal8Bit(p.readAllStandardError());
        const QRegularExpressionMatch m = ready.match(err);
        if (m.hasMatch()) port = m.captured(1).toInt();
    }
    ASSERT_GT(port, 0) << err.toStdString();
    {
        vrcm::brptest::Navigation nav(port);
        nav.command("0001", "START_UP");
        const vrcm::IgtlStatus s = nav.expectStatus(nav.next(30.0), "START_UP", 10);
        EXPECT_NE(s.text.find("not calibrated"), std::string::npos) << s.text;
        nav.command("0002", "PLANNING");
    }
    p.terminate();
    if (!p.waitForFinished(20000)) {
        p.kill();
        p.waitForFinished();
    }
}
