#include "widgets/panels/ResultsPanel.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

namespace vrcm {

namespace {

// The most telling columns first; the table scrolls sideways for the rest.
const QStringList kColumns = {"#",    "scenario",        "workflow",       "strategy",      "status",
                              "rot.", "transl.",         "ins.",           "angle err (°)", "target disp (mm)",
                              "entry err (mm)", "sim time (s)", "time"};
const QStringList kColumnTips = {"run number",
                                 "scenario",
                                 "workflow",
                                 "search strategy",
                                 "how the run ended",
                                 "rotation-stage motions (probes and rejected trials included)",
                                 "Cartesian motions of the workflow",
                                 "insertion motions",
                                 "true angle between needle and path when alignment ended",
                                 "true distance from the tip to the target after insertion",
                                 "true distance from the tip to the entry when alignment ended",
                                 "device clock time of the run",
                                 "local time the run ended"};

QString num(double v, int prec) { return QString::number(v, 'f', prec); }

}  // namespace

struct ResultsPanel::Impl {
    QLabel* summary = nullptr;
    QTableWidget* table = nullptr;
    QPushButton* undoClear = nullptr;
};

ResultsPanel::ResultsPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);
    d->summary = new QLabel("<i>No run yet.</i>");
    d->summary->setObjectName("resultSummary");
    d->summary->setWordWrap(true);
    d->summary->setTextFormat(Qt::RichText);
    d->summary->setTextInteractionFlags(Qt::TextSelectableByMouse);
    d->summary->setFrameShape(QFrame::StyledPanel);
    d->summary->setMargin(4);
    d->summary->setToolTip("angle: true angle error when alignment ended; entry: tip to entry then; "
                           "target: tip to target after insertion (from: before the run)");
    layout->addWidget(d->summary);

    d->table = new QTableWidget(0, kColumns.size());
    d->table->setObjectName("resultsTable");
    d->table->setHorizontalHeaderLabels(kColumns);
    for (int c = 0; c < kColumns.size(); ++c) d->table->horizontalHeaderItem(c)->setToolTip(kColumnTips[c]);
    d->table->verticalHeader()->hide();
    d->table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    d->table->setSelectionBehavior(QAbstractItemView::SelectRows);
    d->table->setAlternatingRowColors(true);
    d->table->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    d->table->setMinimumHeight(70);
    d->table->setToolTip("Every run of this session; true errors come from the simulator's ground truth");
    layout->addWidget(d->table, 1);

    auto* row = new QHBoxLayout;
    auto* csv = new QPushButton("Export CSV...");
    auto* json = new QPushButton("Export JSON...");
    auto* clear = new QPushButton("Clear...");
    d->undoClear = new QPushButton("Undo clear");
    d->undoClear->setObjectName("undoClearResults");
    d->undoClear->setEnabled(false);
    d->undoClear->setToolTip("Bring back the runs the last Clear removed");
    clear->setObjectName("clearResults");
    csv->setToolTip("Write the history as a CSV table");
    json->setToolTip("Write the history as JSON, one object per run as 'vrcm run --json' prints it");
    clear->setToolTip("Forget the history of this session (asks first; Undo clear brings it back)");
    auto* review = new QPushButton("Review...");
    review->setObjectName("reviewRun");
    review->setToolTip(
        "Play the selected run's session log back in the views (or double-click its row)");
    review->setEnabled(false);
    row->addWidget(csv);
    row->addWidget(json);
    row->addStretch(1);
    row->addWidget(review);
    layout->addLayout(row);
    // Clear on a row of its own, away from the exports (and the panel stays narrow).
    auto* clearRow = new QHBoxLayout;
    clearRow->addStretch(1);
    clearRow->addWidget(d->undoClear);
    clearRow->addWidget(clear);
    layout->addLayout(clearRow);
    connect(csv, &QPushButton::clicked, this, &ResultsPanel::exportCsvRequested);
    connect(json, &QPushButton::clicked, this, &ResultsPanel::exportJsonRequested);
    connect(clear, &QPushButton::clicked, this, &ResultsPanel::clearRequested);
    connect(d->undoClear, &QPushButton::clicked, this, &ResultsPanel::undoClearRequested);
    connect(d->table, &QTableWidget::itemSelectionChanged, this,
            [this, review] { review->setEnabled(!d->table->selectedItems().isEmpty()); });
    connect(review, &QPushButton::clicked, this, [this] {
        if (!d->table->selectedItems().isEmpty())
            emit reviewRequested(d->table->selectedItems().first()->row());
    });
    connect(d->table, &QTableWidget::cellDoubleClicked, this,
            [this](int r, int) { emit reviewRequested(r); });
}

ResultsPanel::~ResultsPanel() = default;

void ResultsPanel::addResult(const RunResult& r, const QString& when, int number) {
    const int i = d->table->rowCount();
    d->table->insertRow(i);
    const QString na = QStringLiteral("–");
    const QString scenario = QString::fromStdString(r.scenario), message = QString::fromStdString(r.message);
    const QString workflow = toString(r.workflow), strategy = toString(r.strategy), status = toString(r.status);
    const bool ok = r.status == RunStatus::Ok;
    const QStringList cells = {QString::number(number),
                               scenario,
                               workflow,
                               strategy,
                               status,
                               QString::number(r.steps.rotation),
                               QString::number(r.steps.translation),
                               QString::number(r.steps.insertion),
                               r.haveTruth ? num(r.finalAngleErrorDeg, 2) : na,
                               r.haveTruth ? num(r.finalTargetDisplacementMm, 2) : na,
                               r.haveTruth ? num(r.finalEntryErrorMm, 2) : na,
                               num(r.simTimeS, 2),
                               when};
    for (int c = 0; c < cells.size(); ++c) {
        auto* item = new QTableWidgetItem(cells[c]);
        if (c >= 5 || c == 0) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
        if (c == 4) item->setForeground(ok ? QColor(30, 130, 50) : QColor(190, 40, 40));
        if (!message.isEmpty()) item->setToolTip(message);
        d->table->setItem(i, c, item);
    }
    d->table->scrollToBottom();

    QString s =
        QString(
            "<b>Run %1</b> · %2 / %3 · <i>%4</i><br>"
            "<span style='font-size:13pt; color:%5'><b>%6</b></span>")
            .arg(number)
            .arg(workflow.toHtmlEscaped(), strategy.toHtmlEscaped(), scenario.toHtmlEscaped())
            .arg(ok ? "#1e8232" : "#be2828", status.toHtmlEscaped());
    if (!message.isEmpty() && !ok) s += " &nbsp;" + message.toHtmlEscaped();
    s += QString("<br>%1 rotation (%2 coarse) · %3 translation · %4 insertion")
             .arg(r.steps.rotation).arg(r.steps.coarseRotation).arg(r.steps.translation).arg(r.steps.insertion);
    if (r.haveTruth)
        s += QString("<br>angle <b>%1°</b> (from %2°) · entry <b>%3 mm</b> · target <b>%4 mm</b> (from %5)")
                 .arg(num(r.finalAngleErrorDeg, 2), num(r.initialAngleErrorDeg, 1), num(r.finalEntryErrorMm, 2),
                      num(r.finalTargetDisplacementMm, 2), num(r.initialTargetDisplacementMm, 1));
    s += QString("<br>simulated time %1 s · compute %2 ms").arg(num(r.simTimeS, 2), num(r.computeTimeMs, 2));
    d->summary->setText(s);
}

void ResultsPanel::clearHistory() {
    d->table->setRowCount(0);
    d->summary->setText("<i>No run yet.</i>");
}

void ResultsPanel::setUndoClearEnabled(bool enabled) { d->undoClear->setEnabled(enabled); }

int ResultsPanel::runCount() const { return d->table->rowCount(); }
QTableWidget* ResultsPanel::table() const { return d->table; }
QString ResultsPanel::summaryText() const { return d->summary->text(); }

}  // namespace vrcm
