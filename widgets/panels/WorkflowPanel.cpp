#include "widgets/panels/WorkflowPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QPushButton>
#include <QToolButton>
#include <QVBoxLayout>

#include <cmath>

namespace vrcm {

namespace {

void fill(QComboBox* box, const QVector<ChoiceItem>& items) {
    const QSignalBlocker b(box);
    const QString current = box->currentData().toString();
    box->clear();
    for (int i = 0; i < items.size(); ++i) {
        box->addItem(items[i].label, items[i].key);
        box->setItemData(i, items[i].tooltip, Qt::ToolTipRole);
    }
    const int i = box->findData(current);
    if (i >= 0) box->setCurrentIndex(i);
}

bool select(QComboBox* box, const QString& key) {
    const int i = box->findData(key);
    if (i < 0) return false;
    box->setCurrentIndex(i);
    return true;
}

// `v` with at most `decimals` decimals and without trailing zeros or group separators.
QString parameterText(double v, int decimals, const QLocale& locale) {
    QString t = locale.toString(v, 'f', decimals);
    t.remove(locale.groupSeparator());
    if (t.contains(locale.decimalPoint())) {
        while (t.endsWith(locale.zeroDigit())) t.chop(1);
        if (t.endsWith(locale.decimalPoint())) t.chop(1);
    }
    return t;
}

// A spin box that shows its value with the digits it has and no more: "0.05 deg", not
// "0.05000000 deg" (its decimals() bound what can be typed, not what is shown).
class ParameterSpinBox : public QDoubleSpinBox {
  public:
    using QDoubleSpinBox::QDoubleSpinBox;
    QString textFromValue(double value) const override {
        return parameterText(value, decimals(), locale());
    }
};

int decimalsFor(const ParameterField& f) {
    if (f.integer) return 0;
    const double span = std::min(std::abs(f.minValue) > 0 ? std::abs(f.minValue) : 1.0,
                                 std::abs(f.defaultValue) > 0 ? std::abs(f.defaultValue) : 1.0);
    return std::clamp(int(std::ceil(-std::log10(span))) + 3, 2, 8);
}

}  // namespace

struct WorkflowPanel::Impl {
    QComboBox* workflow = nullptr;
    QComboBox* strategy = nullptr;
    QComboBox* heuristic = nullptr;
    QToolButton* paramsToggle = nullptr;
    QWidget* paramsBox = nullptr;
    QFormLayout* paramsForm = nullptr;
    QVector<ParameterField> fields;
    QMap<QString, QDoubleSpinBox*> editors;
    QMap<QString, QLabel*> labels;
    QCheckBox* confirm = nullptr;
    QCheckBox* insert = nullptr;
    QPushButton* run = nullptr;
    QPushButton* pause = nullptr;
    QPushButton* stop = nullptr;
    QLabel* blocked = nullptr;
    RunState state = RunState::Idle;
    QList<QWidget*> editorsWhileIdle;
};

WorkflowPanel::WorkflowPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* choice = new QGroupBox("Method");
    auto* form = new QFormLayout(choice);
    d->workflow = new QComboBox;
    d->workflow->setObjectName("workflowCombo");
    d->strategy = new QComboBox;
    d->strategy->setObjectName("strategyCombo");
    d->heuristic = new QComboBox;
    d->heuristic->setObjectName("heuristicCombo");
    d->workflow->setToolTip("How alignment and the move to the entry are sequenced");
    d->strategy->setToolTip("How the rotation stage searches the alpha-beta space");
    d->heuristic->setToolTip("What the search minimises");
    form->addRow("Workflow:", d->workflow);
    form->addRow("Strategy:", d->strategy);
    form->addRow("Heuristic:", d->heuristic);
    layout->addWidget(choice);
    for (QComboBox* b : {d->workflow, d->strategy, d->heuristic})
        connect(b, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this] {
            updateParameterVisibility();
            emit choicesChanged();
        });

    d->confirm = new QCheckBox("Ask before inserting the needle");
    d->confirm->setObjectName("confirmInsertion");
    d->confirm->setChecked(true);
    d->confirm->setToolTip("Pause after alignment and ask for confirmation before the insertion stage moves");
    d->insert = new QCheckBox("Insert after alignment");
    d->insert->setObjectName("insertAfterAlignment");
    d->insert->setChecked(true);
    d->insert->setToolTip("Off: stop once aligned at the entry, without inserting");
    layout->addWidget(d->insert);
    layout->addWidget(d->confirm);

    d->paramsToggle = new QToolButton;
    d->paramsToggle->setText("Parameters");
    d->paramsToggle->setCheckable(true);
    d->paramsToggle->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    d->paramsToggle->setArrowType(Qt::RightArrow);
    d->paramsToggle->setAutoRaise(true);
    d->paramsToggle->setToolTip("Show the workflow's and the strategy's parameters (defaults and ranges)");
    auto* restore = new QPushButton("Defaults");
    restore->setToolTip("Restore every parameter's default");
    auto* prow = new QHBoxLayout;
    prow->addWidget(d->paramsToggle);
    prow->addStretch(1);
    prow->addWidget(restore);
    layout->addLayout(prow);
    // The parameters take the rows they need; the module panel's own scroll area scrolls them
    // (a nested scroll area showed about two rows at 1280x720; issue 16 defect 12).
    auto* inner = new QWidget;
    inner->setObjectName("parameterList");
    d->paramsBox = inner;
    d->paramsForm = new QFormLayout(inner);
    d->paramsForm->setContentsMargins(0, 0, 0, 0);
    d->paramsForm->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    d->paramsForm->setRowWrapPolicy(QFormLayout::WrapLongRows);
    inner->setVisible(false);
    layout->addWidget(inner);
    connect(d->paramsToggle, &QToolButton::toggled, this, [this](bool on) {
        d->paramsBox->setVisible(on);
        d->paramsToggle->setArrowType(on ? Qt::DownArrow : Qt::RightArrow);
    });
    connect(restore, &QPushButton::clicked, this, &WorkflowPanel::restoreDefaults);

    auto* controls = new QGroupBox("Run");
    auto* cl = new QVBoxLayout(controls);
    auto* row = new QHBoxLayout;
    d->run = new QPushButton("▶ Run");
    d->run->setObjectName("runButton");
    d->run->setToolTip("Start the workflow on the connected devices (F5)");
    d->run->setStyleSheet("QPushButton { font-weight: bold; padding: 5px 10px; }");
    d->pause = new QPushButton("❚❚ Pause");
    d->pause->setObjectName("pauseButton");
    d->pause->setToolTip("Pause after the present step; press again to resume (F6)");
    d->stop = new QPushButton("■ Stop");
    d->stop->setObjectName("stopButton");
    d->stop->setToolTip("Stop the run: the robot halts and the run ends as 'stopped' (Shift+F5)");
    row->addWidget(d->run);
    row->addWidget(d->pause);
    row->addWidget(d->stop);
    cl->addLayout(row);
    d->blocked = new QLabel;
    d->blocked->setObjectName("runBlocked");
    d->blocked->setWordWrap(true);
    d->blocked->setStyleSheet("QLabel { color: #b07000; }");
    d->blocked->setVisible(false);
    cl->addWidget(d->blocked);
    layout->insertWidget(1, controls);  // right under the method: always in sight
    layout->addStretch(1);  // takes the room while the parameters are folded away
    connect(d->run, &QPushButton::clicked, this, &WorkflowPanel::runRequested);
    connect(d->pause, &QPushButton::clicked, this, [this] {
        if (d->state == RunState::Running)
            emit pauseRequested();
        else if (d->state == RunState::Paused)
            emit resumeRequested();
    });
    connect(d->stop, &QPushButton::clicked, this, &WorkflowPanel::stopRequested);

    d->editorsWhileIdle << d->workflow << d->strategy << d->heuristic << d->insert << restore << inner;
    setRunState(RunState::Idle);
}

WorkflowPanel::~WorkflowPanel() = default;

void WorkflowPanel::setWorkflows(const QVector<ChoiceItem>& items) { fill(d->workflow, items); }
void WorkflowPanel::setStrategies(const QVector<ChoiceItem>& items) {
    fill(d->strategy, items);
    updateParameterVisibility();
}
void WorkflowPanel::setHeuristics(const QVector<ChoiceItem>& items) { fill(d->heuristic, items); }

void WorkflowPanel::setParameterFields(const QVector<ParameterField>& fields) {
    takeParameterRows();
    qDeleteAll(d->editors);
    qDeleteAll(d->labels);
    d->editors.clear();
    d->labels.clear();
    d->fields = fields;
    for (const ParameterField& f : fields) {
        auto* box = new ParameterSpinBox;
        box->setObjectName("param_" + f.key);
        box->setMinimumWidth(90);
        box->setDecimals(decimalsFor(f));
        box->setRange(f.minValue, f.maxValue);
        box->setValue(f.defaultValue);
        if (f.integer) box->setSingleStep(1);
        else box->setSingleStep(std::max(std::pow(10.0, -box->decimals() + 1), std::abs(f.defaultValue) / 10.0));
        if (!f.unit.isEmpty()) box->setSuffix(" " + f.unit);
        const QLocale here = box->locale();
        const QString unit = f.unit.isEmpty() ? QString() : " " + f.unit;
        box->setToolTip(QString("%1\nRange %2 to %3%4, default %5%4")
                            .arg(f.help, parameterText(f.minValue, box->decimals(), here),
                                 parameterText(f.maxValue, box->decimals(), here), unit,
                                 parameterText(f.defaultValue, box->decimals(), here)));
        auto* label = new QLabel(f.label + ":");
        label->setToolTip(box->toolTip());
        label->setParent(d->paramsBox);
        box->setParent(d->paramsBox);
        d->editors.insert(f.key, box);
        d->labels.insert(f.key, label);
    }
    updateParameterVisibility();
}

void WorkflowPanel::updateParameterVisibility() {
    const QString strategy = this->strategy();
    QStringList strategies;
    for (int i = 0; i < d->strategy->count(); ++i) strategies << d->strategy->itemData(i).toString();
    // The form holds only the rows shown: a hidden row of a Qt 5 QFormLayout still takes its
    // spacing, which left a gap where another strategy's parameters were.
    takeParameterRows();
    for (const ParameterField& f : d->fields) {
        const QString prefix = f.key.section('.', 0, 0);
        const bool strategySpecific = f.key.contains('.') && strategies.contains(prefix);
        const bool show = !strategySpecific || prefix == strategy;
        d->editors[f.key]->setVisible(show);
        d->labels[f.key]->setVisible(show);
        if (show) d->paramsForm->addRow(d->labels[f.key], d->editors[f.key]);
    }
}

void WorkflowPanel::takeParameterRows() {
    while (d->paramsForm->rowCount() > 0) {
        const QFormLayout::TakeRowResult row = d->paramsForm->takeRow(0);
        delete row.labelItem;  // the layout items, not the widgets: those stay the panel's
        delete row.fieldItem;
    }
}

QString WorkflowPanel::workflow() const { return d->workflow->currentData().toString(); }
QString WorkflowPanel::strategy() const { return d->strategy->currentData().toString(); }
QString WorkflowPanel::heuristic() const { return d->heuristic->currentData().toString(); }
bool WorkflowPanel::setWorkflow(const QString& key) { return select(d->workflow, key); }
bool WorkflowPanel::setStrategy(const QString& key) { return select(d->strategy, key); }
bool WorkflowPanel::setHeuristic(const QString& key) { return select(d->heuristic, key); }

QMap<QString, double> WorkflowPanel::parameterValues() const {
    QMap<QString, double> out;
    for (auto it = d->editors.begin(); it != d->editors.end(); ++it) out.insert(it.key(), it.value()->value());
    return out;
}

bool WorkflowPanel::setParameterValue(const QString& key, double value) {
    QDoubleSpinBox* box = d->editors.value(key);
    if (!box || value < box->minimum() || value > box->maximum()) return false;
    box->setValue(value);
    return true;
}

void WorkflowPanel::restoreDefaults() {
    for (const ParameterField& f : d->fields) d->editors[f.key]->setValue(f.defaultValue);
}

QDoubleSpinBox* WorkflowPanel::parameterEditor(const QString& key) const { return d->editors.value(key); }

bool WorkflowPanel::parametersShown() const { return d->paramsToggle->isChecked(); }
void WorkflowPanel::setParametersShown(bool shown) { d->paramsToggle->setChecked(shown); }

bool WorkflowPanel::confirmInsertion() const { return d->confirm->isChecked(); }
void WorkflowPanel::setConfirmInsertion(bool confirm) { d->confirm->setChecked(confirm); }
bool WorkflowPanel::insertAfterAlignment() const { return d->insert->isChecked(); }
void WorkflowPanel::setInsertAfterAlignment(bool insert) { d->insert->setChecked(insert); }

void WorkflowPanel::setRunState(RunState state) {
    d->state = state;
    const bool idle = state == RunState::Idle;
    d->run->setEnabled(idle);
    d->pause->setEnabled(!idle);
    d->stop->setEnabled(!idle);
    d->pause->setText(state == RunState::Paused ? "▶ Resume" : "❚❚ Pause");
    for (QWidget* w : d->editorsWhileIdle) w->setEnabled(idle);
}

WorkflowPanel::RunState WorkflowPanel::runState() const { return d->state; }

void WorkflowPanel::setRunBlockedReason(const QString& reason) {
    d->blocked->setText(reason);
    d->blocked->setVisible(!reason.isEmpty());
}

QPushButton* WorkflowPanel::runButton() const { return d->run; }
QPushButton* WorkflowPanel::pauseButton() const { return d->pause; }
QPushButton* WorkflowPanel::stopButton() const { return d->stop; }

}  // namespace vrcm
