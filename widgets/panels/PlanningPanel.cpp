#include "widgets/panels/PlanningPanel.h"

#include <QAction>
#include <QButtonGroup>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QLocale>
#include <QPushButton>
#include <QToolButton>
#include <QUndoCommand>
#include <QUndoStack>
#include <QVBoxLayout>

#include <cmath>

namespace vrcm {

namespace {
const char* kAxisNames[3] = {"x", "y", "z"};
const char* kPointNames[2] = {"Entry", "Target"};

}  // namespace

class PlanCommand : public QUndoCommand {
public:
    PlanCommand(PlanningPanel* panel, const Vector3d& e0, const Vector3d& t0, const Vector3d& e1,
                const Vector3d& t1, const QString& text)
        : QUndoCommand(text), panel_(panel), e0_(e0), t0_(t0), e1_(e1), t1_(t1) {}
    void redo() override { panel_->apply(e1_, t1_); }
    void undo() override { panel_->apply(e0_, t0_); }

private:
    PlanningPanel* panel_;
    Vector3d e0_, t0_, e1_, t1_;
};

struct PlanningPanel::Impl {
    ReachCheck reach;
    bool has = false;
    Vector3d entry = Vector3d::Zero(), target = Vector3d::Zero();
    QLineEdit* fields[2][3] = {};
    QLabel* depth = nullptr;
    QLabel* direction = nullptr;
    QLabel* message = nullptr;
    bool messageError = false;
    QUndoStack* undo = nullptr;
    QPushButton* pickEntry = nullptr;
    QPushButton* pickTarget = nullptr;
    QPushButton* setPlan = nullptr;
    QList<QWidget*> editors;
};

PlanningPanel::PlanningPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    d->undo = new QUndoStack(this);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* points = new QGroupBox("Points (tracker frame, mm)");
    auto* grid = new QGridLayout(points);
    grid->setHorizontalSpacing(6);
    for (int a = 0; a < 3; ++a) {
        auto* h = new QLabel(kAxisNames[a]);
        h->setAlignment(Qt::AlignCenter);
        grid->addWidget(h, 0, a + 1);
    }
    for (int p = 0; p < 2; ++p) {
        auto* name = new QLabel(QString("<b><font color='%1'>●</font> %2</b>")
                                    .arg(p == 0 ? "#33d94d" : "#e63333", kPointNames[p]));
        grid->addWidget(name, p + 1, 0);
        for (int a = 0; a < 3; ++a) {
            auto* f = new QLineEdit;
            f->setObjectName(QString("%1%2").arg(p == 0 ? "entry" : "target").arg(QChar('X' + a)));
            f->setAlignment(Qt::AlignRight);
            f->setMinimumWidth(58);
            f->setToolTip(QString("%1 %2 coordinate in the tracker frame (mm). Press Enter to apply.")
                              .arg(kPointNames[p], kAxisNames[a]));
            connect(f, &QLineEdit::returnPressed, this, [this] { applyTypedValues(); });
            d->fields[p][a] = f;
            d->editors << f;
            grid->addWidget(f, p + 1, a + 1);
        }
    }
    layout->addWidget(points);

    d->setPlan = new QPushButton("Set plan");
    d->setPlan->setObjectName("setPlan");
    d->setPlan->setToolTip("Check and apply the typed coordinates (Enter in a field does the same)");
    connect(d->setPlan, &QPushButton::clicked, this, [this] { applyTypedValues(); });
    d->pickEntry = new QPushButton("Pick entry");
    d->pickEntry->setObjectName("pickEntry");
    d->pickEntry->setCheckable(true);
    d->pickEntry->setToolTip("Then click on the skin in the 3D view to place the entry (E)");
    d->pickTarget = new QPushButton("Pick target");
    d->pickTarget->setObjectName("pickTarget");
    d->pickTarget->setCheckable(true);
    d->pickTarget->setToolTip(
        "Then click on the blue target plane in the 3D view to place the target (T)");
    connect(d->pickEntry, &QPushButton::toggled, this, [this](bool on) {
        if (on) d->pickTarget->setChecked(false);
        emit pickRequested(on ? 1 : (d->pickTarget->isChecked() ? 2 : 0));
    });
    connect(d->pickTarget, &QPushButton::toggled, this, [this](bool on) {
        if (on) d->pickEntry->setChecked(false);
        emit pickRequested(on ? 2 : (d->pickEntry->isChecked() ? 1 : 0));
    });
    auto* row = new QHBoxLayout;
    row->addWidget(d->setPlan);
    row->addWidget(d->pickEntry);
    row->addWidget(d->pickTarget);
    layout->addLayout(row);
    d->editors << d->setPlan << d->pickEntry << d->pickTarget;

    d->message = new QLabel;
    d->message->setObjectName("planMessage");
    d->message->setWordWrap(true);
    d->message->setMinimumHeight(32);
    d->message->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    layout->addWidget(d->message);

    auto* info = new QFormLayout;
    d->depth = new QLabel("-");
    d->depth->setObjectName("planDepth");
    d->direction = new QLabel("-");
    d->direction->setObjectName("planDirection");
    for (QLabel* l : {d->depth, d->direction}) l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    d->depth->setToolTip("Distance from entry to target: how deep the needle will go");
    d->direction->setToolTip("Unit vector from entry to target (tracker frame)");
    info->addRow("Depth:", d->depth);
    info->addRow("Direction:", d->direction);
    layout->addLayout(info);

    auto* history = new QHBoxLayout;
    auto* undoBtn = new QToolButton;
    QAction* undoAct = d->undo->createUndoAction(this, "Undo");
    undoAct->setObjectName("planUndo");
    undoBtn->setDefaultAction(undoAct);
    auto* redoBtn = new QToolButton;
    QAction* redoAct = d->undo->createRedoAction(this, "Redo");
    redoAct->setObjectName("planRedo");
    redoBtn->setDefaultAction(redoAct);
    undoBtn->setToolButtonStyle(Qt::ToolButtonTextOnly);
    redoBtn->setToolButtonStyle(Qt::ToolButtonTextOnly);
    auto* load = new QPushButton("Load plan...");
    load->setToolTip("Read entry and target from a plan or scenario file (JSON)");
    auto* save = new QPushButton("Save plan...");
    save->setToolTip("Write entry and target to a plan file (JSON)");
    connect(load, &QPushButton::clicked, this, &PlanningPanel::loadPlanRequested);
    connect(save, &QPushButton::clicked, this, &PlanningPanel::savePlanRequested);
    history->addWidget(undoBtn);
    history->addWidget(redoBtn);
    history->addStretch(1);
    history->addWidget(load);
    history->addWidget(save);
    layout->addLayout(history);
    d->editors << undoBtn << redoBtn << load;
    layout->addStretch(1);
}

PlanningPanel::~PlanningPanel() = default;

void PlanningPanel::setReachCheck(ReachCheck check) { d->reach = std::move(check); }

QString PlanningPanel::parsePlanFields(const QStringList& texts, Vector3d& entryMm, Vector3d& targetMm) {
    if (texts.size() != 6) return "A plan needs six coordinates.";
    Vector3d pts[2];
    const QLocale c = QLocale::c();
    for (int p = 0; p < 2; ++p)
        for (int a = 0; a < 3; ++a) {
            const QString t = texts[p * 3 + a].trimmed();
            const QString name = QString("%1 %2").arg(kPointNames[p], kAxisNames[a]);
            if (t.isEmpty()) return QString("%1 is empty: type a number of millimetres.").arg(name);
            bool ok = false;
            double v = c.toDouble(t, &ok);
            if (!ok) v = QLocale().toDouble(t, &ok);  // accept the user's decimal separator too
            if (!ok) return QString("%1: '%2' is not a number.").arg(name, t);
            if (!std::isfinite(v)) return QString("%1: '%2' is not a finite number.").arg(name, t);
            pts[p][a] = v;
        }
    if ((pts[1] - pts[0]).norm() < 1e-6)
        return "Entry and target are the same point: the plan needs a direction.";
    entryMm = pts[0];
    targetMm = pts[1];
    return {};
}

bool PlanningPanel::applyTypedValues() {
    QStringList texts;
    for (int p = 0; p < 2; ++p)
        for (int a = 0; a < 3; ++a) texts << d->fields[p][a]->text();
    Vector3d e, t;
    const QString err = parsePlanFields(texts, e, t);
    for (int p = 0; p < 2; ++p)
        for (int a = 0; a < 3; ++a) d->fields[p][a]->setStyleSheet({});
    if (!err.isEmpty()) {
        // Mark the field the message names.
        for (int p = 0; p < 2; ++p)
            for (int a = 0; a < 3; ++a)
                if (err.startsWith(QString("%1 %2").arg(kPointNames[p], kAxisNames[a])))
                    d->fields[p][a]->setStyleSheet("QLineEdit { border: 2px solid #d03030; }");
        showMessage(err, true);
        return false;
    }
    if (d->has && (e - d->entry).norm() == 0.0 && (t - d->target).norm() == 0.0) {
        showMessage("The plan is unchanged.", false);
        return true;
    }
    return requestPlan(e, t, "Type plan");
}

bool PlanningPanel::requestPlan(const Vector3d& entryMm, const Vector3d& targetMm, const QString& what) {
    if (!entryMm.allFinite() || !targetMm.allFinite()) {
        showMessage("The plan has a coordinate that is not a finite number.", true);
        return false;
    }
    if ((targetMm - entryMm).norm() < 1e-6) {
        showMessage("Entry and target are the same point: the plan needs a direction.", true);
        return false;
    }
    if (d->reach) {
        const QString why = d->reach(entryMm, targetMm);
        if (!why.isEmpty()) {
            showMessage(why, true);
            // Show the accepted plan again (a drag may have moved a sphere).
            if (d->has) emit planChanged(d->entry, d->target);
            return false;
        }
    }
    d->undo->push(new PlanCommand(this, d->entry, d->target, entryMm, targetMm, what));
    showMessage(QString("%1: plan accepted.").arg(what), false);
    return true;
}

void PlanningPanel::resetPlan(const Vector3d& entryMm, const Vector3d& targetMm) {
    d->undo->clear();
    apply(entryMm, targetMm);
    showMessage({}, false);
}

void PlanningPanel::apply(const Vector3d& entryMm, const Vector3d& targetMm) {
    d->has = true;
    d->entry = entryMm;
    d->target = targetMm;
    for (int a = 0; a < 3; ++a) {
        d->fields[0][a]->setText(QString::number(entryMm[a], 'f', 2));
        d->fields[1][a]->setText(QString::number(targetMm[a], 'f', 2));
        d->fields[0][a]->setStyleSheet({});
        d->fields[1][a]->setStyleSheet({});
    }
    const Vector3d w = targetMm - entryMm;
    const double depth = w.norm();
    d->depth->setText(QString("%1 mm").arg(depth, 0, 'f', 1));
    if (depth > 0) {
        const Vector3d u = w / depth;
        d->direction->setText(QString("(%1, %2, %3)").arg(u.x(), 0, 'f', 3).arg(u.y(), 0, 'f', 3).arg(u.z(), 0, 'f', 3));
    }
    emit planChanged(entryMm, targetMm);
}

bool PlanningPanel::hasPlan() const { return d->has; }
Vector3d PlanningPanel::entry() const { return d->entry; }
Vector3d PlanningPanel::target() const { return d->target; }
QString PlanningPanel::message() const { return d->message->text(); }
bool PlanningPanel::messageIsError() const { return d->messageError; }
QUndoStack* PlanningPanel::undoStack() const { return d->undo; }
QLineEdit* PlanningPanel::field(int point, int axis) const { return d->fields[point][axis]; }

void PlanningPanel::setEditingEnabled(bool enabled) {
    for (QWidget* w : d->editors) w->setEnabled(enabled);
    if (!enabled) {
        d->pickEntry->setChecked(false);
        d->pickTarget->setChecked(false);
    }
}

void PlanningPanel::showPickMode(int mode) {
    const QSignalBlocker b1(d->pickEntry), b2(d->pickTarget);
    d->pickEntry->setChecked(mode == 1);
    d->pickTarget->setChecked(mode == 2);
}

void PlanningPanel::showMessage(const QString& text, bool error) {
    d->messageError = error && !text.isEmpty();
    d->message->setText(text);
    d->message->setStyleSheet(d->messageError ? "QLabel { color: #c02020; font-weight: bold; }"
                                              : "QLabel { color: #2a7a2a; }");
}

}  // namespace vrcm
