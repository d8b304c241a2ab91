// vrcm-planner's scripted mode as a user (or a figure script) runs it: --autorun with
// --screenshot and --quit-when-done writes a capture of the whole window after the run and
// exits 0; bad input exits 2 with a message naming the option and writes nothing. The child
// process uses the test's own (Xvfb) display.
#include <gtest/gtest.h>

#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>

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
}
