#include "widgets/panels/PlanningPanel.h"

#include <QAction>
#include <QButtonGroup>
#include <QEvent>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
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
    // Also the first redo, on push: requestPlan() then says what was accepted.
    void redo() override {
        panel_->apply(e1_, t1_);
        panel_->showMessage(QString("Redo: %1.").arg(text()), false);
    }
    // An error shown before is about an attempt that changed nothing: the plan is now another.
    void undo() override {
        panel_->apply(e0_, t0_);
        panel_->showMessage(QString("Undo: %1.").arg(text()), false);
    }

private:
    PlanningPanel* panel_;
    Vector3d e0_, t0_, e1_, t1_;
};

struct PlanningPanel::Impl {
    ReachCheck reach;
    ReachCheck lock;
    QLabel* names[2] = {};
    bool has = false;
    Vector3d entry = Vector3d::Zero(), target = Vector3d::Zero();
    QLineEdit* fields[2][3] = {};
    QLabel* depth = nullptr;
    QLabel* direction = nullptr;
    QLabel* message = nullptr;
    bool messageError = false;
    QUndoStack* undo = nullptr;
    QAction* undoAction = nullptr;
    QAction* redoAction = nullptr;
    QToolButton* undoButton = nullptr;
    QToolButton* redoButton = nullptr;
    bool editing = true;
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
        d->names[p] = name;
        grid->addWidget(name, p + 1, 0);
        for (int a = 0; a < 3; ++a) {
            auto* f = new QLineEdit;
            f->setObjectName(QString("%1%2").arg(p == 0 ? "entry" : "target").arg(QChar('X' + a)));
            f->setAlignment(Qt::AlignRight);
            f->setMinimumWidth(58);
            f->setToolTip(QString("%1 %2 coordinate in the tracker frame (mm). Press Enter to apply.")
                              .arg(kPointNames[p], kAxisNames[a]));
            connect(f, &QLineEdit::returnPressed, this, [this] { applyTypedValues(); });
            f->installEventFilter(this);  // the plan's Undo/Redo keys (eventFilter())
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

    // Undo and Redo: one action each (also the Edit menu's, with Ctrl+Z / Ctrl+Shift+Z), named
    // for the step they undo; the buttons keep short fixed labels (the step's name is in their
    // tooltip) so a long name never widens the panel.
    d->undoAction = new QAction("&Undo plan change", this);
    d->undoAction->setObjectName("planUndo");
    d->undoAction->setShortcuts(QKeySequence::Undo);
    connect(d->undoAction, &QAction::triggered, this, [this] {
        if (d->editing) d->undo->undo();
    });
    d->redoAction = new QAction("&Redo plan change", this);
    d->redoAction->setObjectName("planRedo");
    d->redoAction->setShortcuts(QKeySequence::Redo);
    connect(d->redoAction, &QAction::triggered, this, [this] {
        if (d->editing) d->undo->redo();
    });
    addAction(d->undoAction);  // the keys work with the panel alone too
    addAction(d->redoAction);
    auto* history = new QHBoxLayout;
    d->undoButton = new QToolButton;
    d->undoButton->setObjectName("planUndoButton");
    d->undoButton->setText("Undo");
    d->redoButton = new QToolButton;
    d->redoButton->setObjectName("planRedoButton");
    d->redoButton->setText("Redo");
    connect(d->undoButton, &QToolButton::clicked, d->undoAction, &QAction::trigger);
    connect(d->redoButton, &QToolButton::clicked, d->redoAction, &QAction::trigger);
    connect(d->undo, &QUndoStack::indexChanged, this, [this] { updateUndoActions(); });
    connect(d->undo, &QUndoStack::canUndoChanged, this, [this] { updateUndoActions(); });
    connect(d->undo, &QUndoStack::canRedoChanged, this, [this] { updateUndoActions(); });
    updateUndoActions();
    auto* load = new QPushButton("Load plan...");
    load->setToolTip("Read entry and target from a plan or scenario file (JSON)");
    auto* save = new QPushButton("Save plan...");
    save->setToolTip("Write entry and target to a plan file (JSON)");
    connect(load, &QPushButton::clicked, this, &PlanningPanel::loadPlanRequested);
    connect(save, &QPushButton::clicked, this, &PlanningPanel::savePlanRequested);
    history->addWidget(d->undoButton);
    history->addWidget(d->redoButton);
    history->addStretch(1);
    history->addWidget(load);
    history->addWidget(save);
    layout->addLayout(history);
    d->editors << load;
    layout->addStretch(1);
}

PlanningPanel::~PlanningPanel() = default;

void PlanningPanel::setReachCheck(ReachCheck check) { d->reach = std::move(check); }
void PlanningPanel::setLockCheck(ReachCheck check) { d->lock = std::move(check); }

void PlanningPanel::showPointLocked(int point, bool locked) {
    QLabel* name = d->names[point];
    name->setText(QString("<b><font color='%1'>●</font> %2</b>%3")
                      .arg(point == 0 ? "#33d94d" : "#e63333", kPointNames[point],
                           locked ? " <span style='color:#8a6d00'>(locked)</span>" : ""));
    name->setToolTip(locked ? QString("%1 is locked (Data > Points): unlock it there to move it.")
                                  .arg(kPointNames[point])
                            : QString());
}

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
    // The fields show two decimals: a field that still shows the plan's value keeps the plan's
    // exact value (Enter on an unchanged field is no change, not a rounding of it).
    if (d->has)
        for (int a = 0; a < 3; ++a) {
            const auto shown = [](double v) { return QString::number(v, 'f', 2).toDouble(); };
            if (e[a] == shown(d->entry[a])) e[a] = d->entry[a];
            if (t[a] == shown(d->target[a])) t[a] = d->target[a];
        }
    return requestPlan(e, t, "Type plan");
}

bool PlanningPanel::requestPlan(const Vector3d& entryMm, const Vector3d& targetMm,
                                const QString& what, EditKind kind) {
    if (!entryMm.allFinite() || !targetMm.allFinite()) {
        showMessage("The plan has a coordinate that is not a finite number.", true);
        return false;
    }
    if ((targetMm - entryMm).norm() < 1e-6) {
        showMessage("Entry and target are the same point: the plan needs a direction.", true);
        return false;
    }
    const bool unchanged = d->has && entryMm == d->entry && targetMm == d->target;
    const QString locked =
        kind == EditKind::Edit && d->lock ? d->lock(entryMm, targetMm) : QString();
    if (!locked.isEmpty() || d->reach) {
        const QString why =
            !locked.isEmpty() ? QString("%1: %2").arg(what, locked) : d->reach(entryMm, targetMm);
        if (!why.isEmpty()) {
            showMessage(why, true);
            // Show the accepted plan again (a drag may have moved a sphere).
            if (d->has) emit planChanged(d->entry, d->target);
            return false;
        }
    }
    // Nothing changed, nothing to undo (issue 16 defect 6: each unchanged Enter added a step).
    if (unchanged) {
        showMessage(QString("%1: the plan is unchanged.").arg(what), false);
        return true;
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
    d->editing = enabled;
    for (QWidget* w : d->editors) w->setEnabled(enabled);
    updateUndoActions();
    if (!enabled) {
        d->pickEntry->setChecked(false);
        d->pickTarget->setChecked(false);
    }
}

QAction* PlanningPanel::undoAction() const { return d->undoAction; }
QAction* PlanningPanel::redoAction() const { return d->redoAction; }

void PlanningPanel::updateUndoActions() {
    const bool canUndo = d->editing && d->undo->canUndo(),
               canRedo = d->editing && d->undo->canRedo();
    const QString undoText = d->undo->undoText(), redoText = d->undo->redoText();
    d->undoAction->setEnabled(canUndo);
    d->redoAction->setEnabled(canRedo);
    d->undoAction->setText(undoText.isEmpty() ? "&Undo plan change"
                                              : "&Undo plan change: " + undoText);
    d->redoAction->setText(redoText.isEmpty() ? "&Redo plan change"
                                              : "&Redo plan change: " + redoText);
    d->undoButton->setEnabled(canUndo);
    d->redoButton->setEnabled(canRedo);
    const QString undoKey = d->undoAction->shortcut().toString(QKeySequence::NativeText);
    const QString redoKey = d->redoAction->shortcut().toString(QKeySequence::NativeText);
    d->undoButton->setToolTip(undoText.isEmpty() ? QString("Nothing to undo (%1)").arg(undoKey)
                                                 : QString("Undo: %1 (%2)").arg(undoText, undoKey));
    d->redoButton->setToolTip(redoText.isEmpty() ? QString("Nothing to redo (%1)").arg(redoKey)
                                                 : QString("Redo: %1 (%2)").arg(redoText, redoKey));
}

// Ctrl+Z / Ctrl+Shift+Z in a coordinate field: a QLineEdit takes these keys for its own text
// (ShortcutOverride), so the plan's Undo never came while a field had the focus. The field
// keeps them while it has typing of its own to undo or redo (as any text field); once it has
// none (it shows the plan: every accepted change rewrites the fields and clears their text
// history), the keys go on to the plan's Undo / Redo actions.
bool PlanningPanel::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() == QEvent::ShortcutOverride) {
        auto* field = qobject_cast<QLineEdit*>(watched);
        const auto* key = static_cast<QKeyEvent*>(event);
        if (field && ((key->matches(QKeySequence::Undo) && !field->isUndoAvailable()) ||
                      (key->matches(QKeySequence::Redo) && !field->isRedoAvailable()))) {
            event->ignore();
            return true;  // not the field's: the shortcut (undoAction(), redoAction()) takes it
        }
    }
    return QWidget::eventFilter(watched, event);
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
