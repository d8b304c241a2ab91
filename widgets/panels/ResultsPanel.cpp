#include "widgets/panels/ResultsPanel.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QPushButton>
#include <QSaveFile>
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

QString csvField(const QString& s) {
    if (s.contains(',') || s.contains('"') || s.contains('\n')) {
        QString q = s;
        q.replace('"', "\"\"");
        return '"' + q + '"';
    }
    return s;
}

bool writeAtomically(const QString& path, const QByteArray& bytes, QString* error) {
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly)) {
        if (error) *error = QString("cannot write %1: %2").arg(path, f.errorString());
        return false;
    }
    f.write(bytes);
    if (!f.commit()) {
        if (error) *error = QString("cannot write %1: %2").arg(path, f.errorString());
        return false;
    }
    return true;
}

}  // namespace

struct ResultsPanel::Impl {
    QVector<ResultRow> rows;
    QLabel* summary = nullptr;
    QTableWidget* table = nullptr;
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
    auto* clear = new QPushButton("Clear");
    csv->setToolTip("Write the history as a CSV table");
    json->setToolTip("Write the history as JSON, one object per run as 'vrcm run --json' prints it");
    clear->setToolTip("Forget the history of this session");
    row->addWidget(csv);
    row->addWidget(json);
    row->addStretch(1);
    row->addWidget(clear);
    layout->addLayout(row);
    connect(csv, &QPushButton::clicked, this, &ResultsPanel::exportCsvRequested);
    connect(json, &QPushButton::clicked, this, &ResultsPanel::exportJsonRequested);
    connect(clear, &QPushButton::clicked, this, &ResultsPanel::clearHistory);
}

ResultsPanel::~ResultsPanel() = default;

void ResultsPanel::addResult(const ResultRow& r) {
    d->rows.append(r);
    const int i = d->table->rowCount();
    d->table->insertRow(i);
    const QString na = QStringLiteral("–");
    const QStringList cells = {QString::number(i + 1), r.scenario, r.workflow, r.strategy, r.status,
                               QString::number(r.rotation), QString::number(r.translation),
                               QString::number(r.insertion),
                               r.haveTruth ? num(r.angleErrorDeg, 2) : na,
                               r.haveTruth ? num(r.targetDisplacementMm, 2) : na,
                               r.haveTruth ? num(r.entryErrorMm, 2) : na, num(r.simTimeS, 2), r.when};
    for (int c = 0; c < cells.size(); ++c) {
        auto* item = new QTableWidgetItem(cells[c]);
        if (c >= 5 || c == 0) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
        if (c == 4) item->setForeground(r.status == "ok" ? QColor(30, 130, 50) : QColor(190, 40, 40));
        if (!r.message.isEmpty()) item->setToolTip(r.message);
        d->table->setItem(i, c, item);
    }
    d->table->scrollToBottom();

    const bool ok = r.status == "ok";
    QString s = QString("<b>Run %1</b> · %2 / %3 · <i>%4</i><br>"
                        "<span style='font-size:13pt; color:%5'><b>%6</b></span>")
                    .arg(i + 1)
                    .arg(r.workflow.toHtmlEscaped(), r.strategy.toHtmlEscaped(), r.scenario.toHtmlEscaped())
                    .arg(ok ? "#1e8232" : "#be2828", r.status.toHtmlEscaped());
    if (!r.message.isEmpty() && !ok) s += " &nbsp;" + r.message.toHtmlEscaped();
    s += QString("<br>%1 rotation (%2 coarse) · %3 translation · %4 insertion")
             .arg(r.rotation).arg(r.coarseRotation).arg(r.translation).arg(r.insertion);
    if (r.haveTruth)
        s += QString("<br>angle <b>%1°</b> (from %2°) · entry <b>%3 mm</b> · target <b>%4 mm</b> (from %5)")
                 .arg(num(r.angleErrorDeg, 2), num(r.initialAngleErrorDeg, 1), num(r.entryErrorMm, 2),
                      num(r.targetDisplacementMm, 2), num(r.initialTargetDisplacementMm, 1));
    s += QString("<br>simulated time %1 s · compute %2 ms").arg(num(r.simTimeS, 2), num(r.computeTimeMs, 2));
    d->summary->setText(s);
}

void ResultsPanel::clearHistory() {
    d->rows.clear();
    d->table->setRowCount(0);
    d->summary->setText("<i>No run yet.</i>");
}

const QVector<ResultRow>& ResultsPanel::rows() const { return d->rows; }
QTableWidget* ResultsPanel::table() const { return d->table; }
QString ResultsPanel::summaryText() const { return d->summary->text(); }

QString ResultsPanel::toCsv(const QVector<ResultRow>& rows) {
    QString out =
        "run,time,scenario,workflow,strategy,heuristic,calibration,status,converged,rotation_steps,"
        "coarse_rotation_steps,translation_steps,insertion_steps,initial_angle_error_deg,"
        "initial_target_displacement_mm,angle_error_deg,entry_error_mm,target_displacement_mm,sim_time_s,"
        "compute_time_ms,message\n";
    for (int i = 0; i < rows.size(); ++i) {
        const ResultRow& r = rows[i];
        const auto truth = [&](double v) { return r.haveTruth ? QString::number(v, 'g', 8) : QString(); };
        QStringList f = {QString::number(i + 1), r.when, csvField(r.scenario), r.workflow, r.strategy,
                         r.heuristic, csvField(r.calibration), r.status, r.converged ? "true" : "false",
                         QString::number(r.rotation), QString::number(r.coarseRotation),
                         QString::number(r.translation), QString::number(r.insertion),
                         truth(r.initialAngleErrorDeg), truth(r.initialTargetDisplacementMm),
                         truth(r.angleErrorDeg), truth(r.entryErrorMm), truth(r.targetDisplacementMm),
                         QString::number(r.simTimeS, 'g', 8), QString::number(r.computeTimeMs, 'g', 6),
                         csvField(r.message)};
        out += f.join(',') + '\n';
    }
    return out;
}

QByteArray ResultsPanel::toJson(const QVector<ResultRow>& rows) {
    QJsonArray runs;
    for (const ResultRow& r : rows) {
        QJsonObject o;
        o["scenario"] = r.scenario;
        o["workflow"] = r.workflow;
        o["strategy"] = r.strategy;
        o["heuristic"] = r.heuristic;
        o["calibration"] = r.calibration;
        o["status"] = r.status;
        o["converged"] = r.converged;
        o["time"] = r.when;
        if (!r.message.isEmpty()) o["message"] = r.message;
        if (r.haveTruth) {
            o["initial"] = QJsonObject{{"angle_error_deg", r.initialAngleErrorDeg},
                                       {"target_displacement_mm", r.initialTargetDisplacementMm}};
            o["final"] = QJsonObject{{"angle_error_deg", r.angleErrorDeg},
                                     {"entry_error_mm", r.entryErrorMm},
                                     {"target_displacement_mm", r.targetDisplacementMm}};
        }
        o["steps"] = QJsonObject{{"rotation", r.rotation}, {"translation", r.translation}, {"insertion", r.insertion}};
        o["sim_time_s"] = r.simTimeS;
        o["compute_time_ms"] = r.computeTimeMs;
        runs.append(o);
    }
    return QJsonDocument(QJsonObject{{"runs", runs}}).toJson(QJsonDocument::Indented);
}

bool ResultsPanel::writeCsv(const QString& path, QString* error) const {
    return writeAtomically(path, toCsv(d->rows).toUtf8(), error);
}

bool ResultsPanel::writeJson(const QString& path, QString* error) const {
    return writeAtomically(path, toJson(d->rows), error);
}

}  // namespace vrcm
