#include "widgets/panels/DevicesPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace vrcm {

namespace {
const double kSpeeds[] = {1.0, 2.0, 5.0, 20.0, 0.0};
const char* kSpeedNames[] = {"Real time", "2× real time", "5× real time", "20× real time",
                             "As fast as possible"};
}  // namespace

struct DevicesPanel::Impl {
    QComboBox* scenario = nullptr;
    QLabel* description = nullptr;
    QLineEdit* trackerUrl = nullptr;
    QLineEdit* robotUrl = nullptr;
    StatusIndicator* tracker = nullptr;
    StatusIndicator* robot = nullptr;
    QPushButton* connect = nullptr;
    QPushButton* disconnect = nullptr;
    QComboBox* speed = nullptr;
    QCheckBox* restart = nullptr;
    QList<QWidget*> editors;
    bool connected = false;
};

DevicesPanel::DevicesPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* sg = new QGroupBox("Scenario (simulated world and plan)");
    auto* sl = new QVBoxLayout(sg);
    auto* srow = new QHBoxLayout;
    d->scenario = new QComboBox;
    d->scenario->setObjectName("scenarioCombo");
    d->scenario->setToolTip("Built-in scenarios; Open... reads a scenario file");
    auto* open = new QPushButton("Open...");
    open->setToolTip("Open a scenario file (JSON) (Ctrl+O)");
    auto* exportBtn = new QPushButton("Save...");
    exportBtn->setToolTip("Write the loaded scenario, with the present plan, to a file for editing");
    srow->addWidget(d->scenario, 1);
    srow->addWidget(open);
    srow->addWidget(exportBtn);
    sl->addLayout(srow);
    d->description = new QLabel("-");
    d->description->setObjectName("scenarioDescription");
    d->description->setWordWrap(true);
    d->description->setTextInteractionFlags(Qt::TextSelectableByMouse);
    sl->addWidget(d->description);
    layout->addWidget(sg);
    connect(d->scenario, QOverload<int>::of(&QComboBox::activated), this,
            [this](int i) { emit scenarioSelected(d->scenario->itemText(i)); });
    connect(open, &QPushButton::clicked, this, &DevicesPanel::openScenarioRequested);
    connect(exportBtn, &QPushButton::clicked, this, &DevicesPanel::exportScenarioRequested);

    auto* dg = new QGroupBox("Tracker and robot");
    auto* form = new QFormLayout(dg);
    d->trackerUrl = new QLineEdit("sim");
    d->trackerUrl->setObjectName("trackerUrl");
    d->robotUrl = new QLineEdit("sim");
    d->robotUrl->setObjectName("robotUrl");
    d->tracker = new StatusIndicator("disconnected");
    d->robot = new StatusIndicator("disconnected");
    form->addRow("Tracker:", d->trackerUrl);
    form->addRow("", d->tracker);
    form->addRow("Robot:", d->robotUrl);
    form->addRow("", d->robot);
    auto* brow = new QHBoxLayout;
    d->connect = new QPushButton("Connect");
    d->connect->setObjectName("connectDevices");
    d->connect->setToolTip("Connect the tracker and the robot and enable the robot");
    d->disconnect = new QPushButton("Disconnect");
    d->disconnect->setObjectName("disconnectDevices");
    brow->addWidget(d->connect);
    brow->addWidget(d->disconnect);
    form->addRow(brow);
    layout->addWidget(dg);
    connect(d->connect, &QPushButton::clicked, this,
            [this] { emit connectRequested(d->trackerUrl->text().trimmed(), d->robotUrl->text().trimmed()); });
    connect(d->disconnect, &QPushButton::clicked, this, &DevicesPanel::disconnectRequested);
    for (QLineEdit* e : {d->trackerUrl, d->robotUrl})
        connect(e, &QLineEdit::textChanged, this, [this] { emit urlsChanged(trackerUrl(), robotUrl()); });

    auto* pg = new QGroupBox("Simulation");
    auto* pf = new QFormLayout(pg);
    d->speed = new QComboBox;
    d->speed->setObjectName("speedCombo");
    for (const char* n : kSpeedNames) d->speed->addItem(n);
    d->speed->setToolTip("How fast simulated time runs: real time shows the robot moving as it would");
    pf->addRow("Playback:", d->speed);
    d->restart = new QCheckBox("Restart the simulation for each run");
    d->restart->setObjectName("restartEachRun");
    d->restart->setChecked(true);
    d->restart->setToolTip("Each run then starts from the same pose with the same seed, as 'vrcm run' does;\n"
                           "off: a run continues from where the previous one left the robot");
    pf->addRow(d->restart);
    layout->addWidget(pg);
    connect(d->speed, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
            [this](int i) { emit speedChanged(kSpeeds[std::max(0, i)]); });
    connect(d->restart, &QCheckBox::toggled, this, &DevicesPanel::restartEachRunChanged);

    d->editors << d->scenario << open << exportBtn << d->trackerUrl << d->robotUrl;
    layout->addStretch(1);
    setConnected(false);
}

DevicesPanel::~DevicesPanel() = default;

void DevicesPanel::setScenarioNames(const QStringList& names) {
    const QSignalBlocker b(d->scenario);
    const QString current = d->scenario->currentText();
    d->scenario->clear();
    d->scenario->addItems(names);
    const int i = d->scenario->findText(current);
    if (i >= 0) d->scenario->setCurrentIndex(i);
}

void DevicesPanel::setCurrentScenario(const QString& name, const QString& description) {
    const QSignalBlocker b(d->scenario);
    int i = d->scenario->findText(name);
    if (i < 0) {
        d->scenario->addItem(name);
        i = d->scenario->count() - 1;
    }
    d->scenario->setCurrentIndex(i);
    d->description->setText(description);
}

void DevicesPanel::setTrackerStatus(StatusIndicator::Level level, const QString& text) {
    d->tracker->setStatus(level, text);
}

void DevicesPanel::setRobotStatus(StatusIndicator::Level level, const QString& text) {
    d->robot->setStatus(level, text);
}

void DevicesPanel::setConnected(bool connected) {
    d->connected = connected;
    d->connect->setEnabled(!connected);
    d->disconnect->setEnabled(connected);
    d->trackerUrl->setEnabled(!connected);
    d->robotUrl->setEnabled(!connected);
}

void DevicesPanel::setEditingEnabled(bool enabled) {
    for (QWidget* w : d->editors) w->setEnabled(enabled);
    d->connect->setEnabled(enabled && !d->connected);
    d->disconnect->setEnabled(enabled && d->connected);
    if (enabled) setConnected(d->connected);
}

void DevicesPanel::setUrlHelp(const QString& help) {
    d->trackerUrl->setToolTip(help);
    d->robotUrl->setToolTip(help);
}

QString DevicesPanel::trackerUrl() const { return d->trackerUrl->text().trimmed(); }
QString DevicesPanel::robotUrl() const { return d->robotUrl->text().trimmed(); }

void DevicesPanel::setUrls(const QString& tracker, const QString& robot) {
    d->trackerUrl->setText(tracker);
    d->robotUrl->setText(robot);
}

double DevicesPanel::speed() const { return kSpeeds[std::max(0, d->speed->currentIndex())]; }

void DevicesPanel::setSpeed(double factor) {
    int best = 0;
    for (int i = 0; i < int(std::size(kSpeeds)); ++i)
        if (kSpeeds[i] == factor) best = i;
    d->speed->setCurrentIndex(best);
}

bool DevicesPanel::restartEachRun() const { return d->restart->isChecked(); }
void DevicesPanel::setRestartEachRun(bool on) { d->restart->setChecked(on); }

StatusIndicator* DevicesPanel::trackerIndicator() const { return d->tracker; }
StatusIndicator* DevicesPanel::robotIndicator() const { return d->robot; }

}  // namespace vrcm
