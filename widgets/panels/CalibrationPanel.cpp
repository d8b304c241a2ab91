#include "widgets/panels/CalibrationPanel.h"

#include <QButtonGroup>
#include <QCoreApplication>
#include <QEvent>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QScrollArea>
#include <QTimer>
#include <QVBoxLayout>

namespace vrcm {

namespace {

const char* kTitles[3] = {"1. Pivot calibration: needle tip", "2. Spin calibration: needle axis",
                          "3. Stage calibration: Cartesian axes"};
const char* kHelp[3] = {
    "The needle tip is held in a divot while the tool is pivoted; least squares gives the tip "
    "in the sensor frame.",
    "The tool is spun about the needle shaft; the rotation axis gives the needle direction "
    "(needs the pivot result).",
    "The stage makes a set of moves away from the patient; the tracked motion gives each axis' "
    "direction and scale."};

struct Card {
    QGroupBox* box = nullptr;
    QPushButton* run = nullptr;
    QPushButton* accept = nullptr;
    QPushButton* discard = nullptr;
    QProgressBar* progress = nullptr;
    QLabel* result = nullptr;
    QLabel* state = nullptr;
    CalibrationPanel::State st = CalibrationPanel::State::NotRun;
    bool acceptable = false;
};

}  // namespace

struct CalibrationPanel::Impl {
    Card cards[3];
    QRadioButton* calibrated = nullptr;
    QRadioButton* ideal = nullptr;
    QLabel* readiness = nullptr;
    QPushButton* save = nullptr;
    QPushButton* load = nullptr;
    bool idealAvailable = true;
    bool editing = true;
    bool lastReady = false;
};

QString CalibrationPanel::kindName(Kind kind) {
    static const char* names[3] = {"pivot", "spin", "stage"};
    return names[kind];
}

CalibrationPanel::CalibrationPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* mode = new QGroupBox("What the controller uses");
    auto* ml = new QVBoxLayout(mode);
    d->calibrated = new QRadioButton("Calibrated here (accept all three)");
    d->calibrated->setObjectName("calibrationMeasured");
    d->ideal = new QRadioButton("Ideal: the true tool and stage");
    d->ideal->setObjectName("calibrationIdeal");
    d->ideal->setToolTip("Simulation only: the controller gets the simulator's true tool transform and stage\n"
                         "matrix, so the run shows the method without calibration error");
    auto* group = new QButtonGroup(this);
    group->addButton(d->calibrated);
    group->addButton(d->ideal);
    d->calibrated->setChecked(true);
    ml->addWidget(d->calibrated);
    ml->addWidget(d->ideal);
    layout->addWidget(mode);
    connect(d->ideal, &QRadioButton::toggled, this, [this](bool on) {
        refresh();
        emit idealChanged(on);
    });

    for (int k = 0; k < 3; ++k) {
        Card& c = d->cards[k];
        c.box = new QGroupBox(kTitles[k]);
        auto* bl = new QVBoxLayout(c.box);
        bl->setSpacing(4);
        auto* help = new QLabel(kHelp[k]);
        help->setWordWrap(true);
        help->setStyleSheet("QLabel { color: #606060; }");
        bl->addWidget(help);
        auto* row = new QHBoxLayout;
        c.run = new QPushButton("Run");
        c.run->setObjectName("calibrate_" + kindName(Kind(k)));
        c.run->setToolTip(QString("Run the %1 calibration on the connected devices").arg(kindName(Kind(k))));
        c.progress = new QProgressBar;
        c.progress->setRange(0, 100);
        c.progress->setValue(0);
        c.progress->setTextVisible(true);
        c.progress->setMaximumHeight(16);
        c.state = new QLabel;
        row->addWidget(c.run);
        row->addWidget(c.progress, 1);
        row->addWidget(c.state);
        bl->addLayout(row);
        c.result = new QLabel;
        c.result->setObjectName("calibrationResult_" + kindName(Kind(k)));
        c.result->setWordWrap(true);
        c.result->setTextFormat(Qt::RichText);
        c.result->setTextInteractionFlags(Qt::TextSelectableByMouse);
        bl->addWidget(c.result);
        auto* arow = new QHBoxLayout;
        c.accept = new QPushButton("Accept");
        c.accept->setObjectName("accept_" + kindName(Kind(k)));
        c.accept->setToolTip("Use this result for the workflow");
        c.discard = new QPushButton("Discard");
        c.discard->setObjectName("discard_" + kindName(Kind(k)));
        arow->addStretch(1);
        arow->addWidget(c.accept);
        arow->addWidget(c.discard);
        bl->addLayout(arow);
        layout->addWidget(c.box);
        const Kind kind = Kind(k);
        connect(c.run, &QPushButton::clicked, this, [this, kind] { emit runRequested(kind); });
        connect(c.accept, &QPushButton::clicked, this, [this, kind] { accept(kind); });
        connect(c.discard, &QPushButton::clicked, this, [this, kind] { discard(kind); });
    }

    auto* files = new QHBoxLayout;
    d->save = new QPushButton("Save...");
    d->save->setToolTip("Write the accepted calibrations to a file (JSON)");
    d->load = new QPushButton("Load...");
    d->load->setToolTip("Read calibrations from a file; they count as accepted");
    connect(d->save, &QPushButton::clicked, this, &CalibrationPanel::saveRequested);
    connect(d->load, &QPushButton::clicked, this, &CalibrationPanel::loadRequested);
    files->addWidget(new QLabel("Calibration file:"));
    files->addStretch(1);
    files->addWidget(d->load);
    files->addWidget(d->save);
    layout->addLayout(files);

    d->readiness = new QLabel;
    d->readiness->setObjectName("calibrationReadiness");
    d->readiness->setWordWrap(true);
    layout->addWidget(d->readiness);
    layout->addStretch(1);
    refresh();
}

CalibrationPanel::~CalibrationPanel() = default;

void CalibrationPanel::setRunning(Kind kind, bool running) {
    Card& c = d->cards[kind];
    if (running) {
        c.st = State::Running;
        c.progress->setValue(0);
        c.result->setText("<i>running...</i>");
    } else if (c.st == State::Running) {
        c.st = State::NotRun;
    }
    refresh();
}

void CalibrationPanel::setProgress(Kind kind, int percent) { d->cards[kind].progress->setValue(percent); }

void CalibrationPanel::setResult(Kind kind, const QString& html, bool acceptable) {
    Card& c = d->cards[kind];
    c.st = State::Pending;
    c.acceptable = acceptable;
    c.result->setText(html);
    c.progress->setValue(100);
    refresh();
    revealResult(kind);
}

void CalibrationPanel::revealResult(Kind kind) {
    // Once the new text is laid out (the label grows, the scroll area resizes the panel):
    // the result and its Accept/Discard row in view. Issue 16 defect 13: the focus left the
    // Run button as it was disabled for the run, the scroll area followed it down the panel,
    // and the finished result stayed above the viewport.
    QTimer::singleShot(0, this, [this, kind] {
        QScrollArea* area = nullptr;
        for (QWidget* p = parentWidget(); p && !area; p = p->parentWidget())
            area = qobject_cast<QScrollArea*>(p);
        if (!area || area->widget() != this) return;
        // The new text's height now, not at the next layout pass: the panel's layout, then the
        // scroll area's resizing of the panel to it.
        layout()->activate();
        QEvent relayout(QEvent::LayoutRequest);
        QCoreApplication::sendEvent(area, &relayout);
        const Card& c = d->cards[kind];
        // The card if it fits; in any case the buttons, then the result's first lines.
        area->ensureWidgetVisible(c.box, 0, 0);
        area->ensureWidgetVisible(c.accept, 0, 6);
        area->ensureWidgetVisible(c.result, 0, 6);
    });
}

void CalibrationPanel::setAccepted(Kind kind, const QString& html) {
    Card& c = d->cards[kind];
    c.st = State::Accepted;
    c.acceptable = true;
    c.result->setText(html);
    c.progress->setValue(100);
    refresh();
}

void CalibrationPanel::accept(Kind kind) {
    Card& c = d->cards[kind];
    if (c.st != State::Pending || !c.acceptable) return;
    c.st = State::Accepted;
    refresh();
    emit accepted(kind);
}

void CalibrationPanel::discard(Kind kind) {
    Card& c = d->cards[kind];
    if (c.st != State::Pending && c.st != State::Accepted) return;
    c.st = State::NotRun;
    c.result->clear();
    c.progress->setValue(0);
    refresh();
    emit discarded(kind);
}

void CalibrationPanel::resetAll() {
    for (Card& c : d->cards) {
        c.st = State::NotRun;
        c.result->clear();
        c.progress->setValue(0);
    }
    refresh();
}

CalibrationPanel::State CalibrationPanel::state(Kind kind) const { return d->cards[kind].st; }
QString CalibrationPanel::resultText(Kind kind) const { return d->cards[kind].result->text(); }

void CalibrationPanel::setIdealAvailable(bool available) {
    d->idealAvailable = available;
    if (!available && d->ideal->isChecked()) d->calibrated->setChecked(true);
    refresh();
}

bool CalibrationPanel::idealSelected() const { return d->ideal->isChecked(); }

void CalibrationPanel::setIdealSelected(bool ideal) {
    if (ideal && !d->idealAvailable) return;
    (ideal ? d->ideal : d->calibrated)->setChecked(true);
}

bool CalibrationPanel::isReady() const { return missingText().isEmpty(); }

QString CalibrationPanel::missingText() const {
    if (d->ideal->isChecked()) return {};
    QStringList missing;
    for (int k = 0; k < 3; ++k)
        if (d->cards[k].st != State::Accepted) missing << kindName(Kind(k));
    if (missing.isEmpty()) return {};
    return QString("Not calibrated: %1 (run and accept them, load a calibration file, or choose "
                   "the ideal calibration in simulation).")
        .arg(missing.join(", "));
}

void CalibrationPanel::setEditingEnabled(bool enabled) {
    d->editing = enabled;
    refresh();
}

QPushButton* CalibrationPanel::runButton(Kind kind) const { return d->cards[kind].run; }
QPushButton* CalibrationPanel::acceptButton(Kind kind) const { return d->cards[kind].accept; }

void CalibrationPanel::refresh() {
    d->ideal->setEnabled(d->idealAvailable && d->editing);
    d->calibrated->setEnabled(d->editing);
    const bool ideal = d->ideal->isChecked();
    bool anyRunning = false;
    for (const Card& c : d->cards) anyRunning = anyRunning || c.st == State::Running;
    for (Card& c : d->cards) {
        c.box->setEnabled(!ideal);
        c.run->setEnabled(d->editing && !anyRunning);
        c.accept->setEnabled(d->editing && c.st == State::Pending && c.acceptable);
        c.discard->setEnabled(d->editing && (c.st == State::Pending || c.st == State::Accepted));
        switch (c.st) {
            case State::NotRun: c.state->setText("<span style='color:#888'>not calibrated</span>"); break;
            case State::Running: c.state->setText("<span style='color:#2060c0'>running</span>"); break;
            case State::Pending:
                c.state->setText(c.acceptable ? "<span style='color:#b07000'><b>review</b></span>"
                                              : "<span style='color:#c02020'><b>refused</b></span>");
                break;
            case State::Accepted: c.state->setText("<span style='color:#208030'><b>✔ accepted</b></span>"); break;
        }
    }
    d->save->setEnabled(d->editing);
    d->load->setEnabled(d->editing);
    const QString missing = missingText();
    d->readiness->setText(missing.isEmpty()
                              ? QString("<span style='color:#208030'><b>Ready:</b> %1</span>")
                                    .arg(ideal ? "ideal calibration (simulation)" : "all three calibrations accepted")
                              : QString("<span style='color:#b07000'>%1</span>").arg(missing.toHtmlEscaped()));
    const bool ready = missing.isEmpty();
    if (ready != d->lastReady) {
        d->lastReady = ready;
        emit readinessChanged(ready);
    }
}

}  // namespace vrcm
