#include "widgets/panels/DataPanel.h"

#include <QApplication>
#include <QBrush>
#include <QClipboard>
#include <QFontDatabase>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMap>
#include <QPalette>
#include <QPushButton>
#include <QTableWidget>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <utility>

namespace vrcm {

namespace {
constexpr int kIdRole = Qt::UserRole + 1;
constexpr int kNameRole = Qt::UserRole + 2;
constexpr int kDrawnRole = Qt::UserRole + 3;

// A tree as tall as its rows: the module panel scrolls, the tree inside it does not. A fixed
// height, known at once (a height that follows the contents changes after the first paint, and
// the panel's scroll area then scrolled by stale positions).
void fitHeight(QTreeWidget* t) {
    int rows = 0;
    for (QTreeWidgetItemIterator it(t); *it; ++it) ++rows;
    const int row = rows > 0 ? t->sizeHintForRow(0) : t->fontMetrics().height();
    const int header = t->isHeaderHidden() ? 0 : t->header()->sizeHint().height();
    t->setFixedHeight(std::max(rows, 1) * row + header + 2 * t->frameWidth());
    t->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
}
}  // namespace

struct DataPanel::Impl {
    QTreeWidget* scene = nullptr;
    QMap<int, QTreeWidgetItem*> sceneItems;
    QTreeWidget* transforms = nullptr;
    QVector<TransformRow> transformRows;
    QLabel* matrix = nullptr;
    QLabel* matrixCaption = nullptr;
    QPushButton* copy = nullptr;
    QTableWidget* points = nullptr;
    QLabel* pointMessage = nullptr;
    QVector<PointRow> pointRows;
    bool pointEditing = true;
    bool filling = false;  // itemChanged from the owner's updates is not the user's
};

DataPanel::DataPanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);

    auto* sceneBox = new QGroupBox("Scene (what the 3D view draws)");
    auto* sl = new QVBoxLayout(sceneBox);
    d->scene = new QTreeWidget;
    d->scene->setObjectName("dataTree");
    d->scene->setHeaderHidden(true);
    d->scene->setColumnCount(1);
    d->scene->setRootIsDecorated(false);
    d->scene->setUniformRowHeights(true);
    d->scene->setSelectionMode(QAbstractItemView::NoSelection);
    d->scene->setFocusPolicy(Qt::TabFocus);
    d->scene->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    d->scene->setToolTip(
        "Tick or untick an item to show or hide it in the 3D view. Hidden items "
        "stay hidden while runs redraw.");
    connect(d->scene, &QTreeWidget::itemChanged, this, [this](QTreeWidgetItem* item, int column) {
        if (d->filling || column != 0) return;
        emit visibilityToggled(item->data(0, kIdRole).toInt(), item->checkState(0) == Qt::Checked);
    });
    auto* hint =
        new QLabel("Untick to hide in the 3D view; hidden items stay hidden through runs.");
    hint->setWordWrap(true);
    hint->setStyleSheet("QLabel { color: #555; }");
    sl->addWidget(hint);
    sl->addWidget(d->scene);
    auto* all = new QHBoxLayout;
    auto* showAll = new QPushButton("Show all");
    showAll->setObjectName("showAllItems");
    showAll->setToolTip("Show every item in the 3D view");
    auto* hideAll = new QPushButton("Hide all");
    hideAll->setObjectName("hideAllItems");
    hideAll->setToolTip("Hide every item in the 3D view (then tick what you want to see)");
    for (auto [button, on] : {std::pair{showAll, true}, std::pair{hideAll, false}})
        connect(button, &QPushButton::clicked, this, [this, on = on] {
            for (int id : d->sceneItems.keys()) setSceneItemChecked(id, on);
        });
    all->addWidget(showAll);
    all->addWidget(hideAll);
    all->addStretch(1);
    sl->addLayout(all);
    layout->addWidget(sceneBox);

    auto* transformBox = new QGroupBox("Transforms (child to parent, mm)");
    auto* tl = new QVBoxLayout(transformBox);
    d->transforms = new QTreeWidget;
    d->transforms->setObjectName("transformTree");
    d->transforms->setHeaderHidden(true);
    d->transforms->setColumnCount(1);
    d->transforms->setUniformRowHeights(true);
    d->transforms->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    d->transforms->setToolTip(
        "The transform hierarchy: each transform under the frame it maps "
        "into. Select one to see its matrix.");
    connect(d->transforms, &QTreeWidget::currentItemChanged, this,
            [this] { showSelectedTransform(); });
    tl->addWidget(d->transforms);
    d->matrixCaption = new QLabel;
    d->matrixCaption->setObjectName("transformCaption");
    d->matrixCaption->setWordWrap(true);
    d->matrixCaption->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    d->matrixCaption->setStyleSheet("QLabel { color: #445; }");
    tl->addWidget(d->matrixCaption);
    d->matrix = new QLabel;
    d->matrix->setObjectName("transformMatrix");
    d->matrix->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    d->matrix->setTextInteractionFlags(Qt::TextSelectableByMouse);
    d->matrix->setFrameShape(QFrame::StyledPanel);
    d->matrix->setMargin(4);
    d->matrix->setToolTip(
        "The selected transform's 4x4 matrix (rotation and translation in mm); "
        "read-only");
    tl->addWidget(d->matrix);
    auto* copyRow = new QHBoxLayout;
    copyRow->addStretch(1);
    d->copy = new QPushButton("Copy");
    d->copy->setObjectName("copyTransform");
    d->copy->setToolTip("Copy the matrix to the clipboard (four rows of four numbers)");
    connect(d->copy, &QPushButton::clicked, this,
            [this] { QApplication::clipboard()->setText(matrixText()); });
    copyRow->addWidget(d->copy);
    tl->addLayout(copyRow);
    layout->addWidget(transformBox);

    auto* pointBox = new QGroupBox("Points (tracker frame, mm)");
    auto* pl = new QVBoxLayout(pointBox);
    d->points = new QTableWidget(0, 5);
    d->points->setObjectName("pointTable");
    d->points->setHorizontalHeaderLabels({"Lock", "Name", "x", "y", "z"});
    d->points->verticalHeader()->hide();
    d->points->setSelectionMode(QAbstractItemView::SingleSelection);
    d->points->setSelectionBehavior(QAbstractItemView::SelectItems);
    d->points->setEditTriggers(QAbstractItemView::DoubleClicked |
                               QAbstractItemView::EditKeyPressed |
                               QAbstractItemView::AnyKeyPressed);
    d->points->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    d->points->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    QHeaderView* h = d->points->horizontalHeader();
    h->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    h->setSectionResizeMode(1, QHeaderView::ResizeToContents);
    for (int c = 2; c < 5; ++c) h->setSectionResizeMode(c, QHeaderView::Stretch);
    d->points->setToolTip(
        "Double-click a coordinate to edit it (Enter applies: checked as the "
        "Planning panel checks, one undo step). A locked point cannot be moved.");
    connect(d->points, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
        if (d->filling) return;
        const int row = item->row(), col = item->column();
        if (col == 0) {
            emit lockToggled(row, item->checkState() == Qt::Checked);
        } else if (col >= 2) {
            const QString text = item->text();
            emit pointEdited(row, col - 2, text);
        }
    });
    // Trying to edit a locked point's cell: said, rather than nothing happening.
    connect(d->points, &QTableWidget::itemDoubleClicked, this, [this](QTableWidgetItem* item) {
        if (item->column() >= 2 && pointLocked(item->row()))
            emit lockedPointEditAttempted(item->row());
    });
    pl->addWidget(d->points);
    d->pointMessage = new QLabel;
    d->pointMessage->setObjectName("pointMessage");
    d->pointMessage->setWordWrap(true);
    pl->addWidget(d->pointMessage);
    layout->addWidget(pointBox);
    layout->addStretch(1);
}

DataPanel::~DataPanel() = default;

void DataPanel::showEvent(QShowEvent* event) {
    QWidget::showEvent(event);
    fitHeight(d->scene);  // with the style's final row height
    fitHeight(d->transforms);
    emit shown();
}

void DataPanel::setSceneRows(const QVector<SceneRow>& rows) {
    d->filling = true;
    d->scene->clear();
    d->sceneItems.clear();
    for (const SceneRow& r : rows) {
        auto* item = new QTreeWidgetItem(d->scene, {r.name});
        item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
        item->setData(0, kIdRole, r.id);
        item->setData(0, kNameRole, r.name);
        item->setToolTip(0, r.toolTip);
        item->setCheckState(0, Qt::Checked);
        d->sceneItems[r.id] = item;
    }
    fitHeight(d->scene);
    d->filling = false;
}

QTreeWidgetItem* DataPanel::sceneItem(int id) const { return d->sceneItems.value(id, nullptr); }

void DataPanel::updateSceneItem(int id, bool drawn, bool visible) {
    QTreeWidgetItem* item = sceneItem(id);
    if (!item) return;
    // Called a few times a second: nothing changed, nothing repainted.
    const Qt::CheckState state = visible ? Qt::Checked : Qt::Unchecked;
    const QVariant was = item->data(0, kDrawnRole);
    if (was.isValid() && was.toBool() == drawn && item->checkState(0) == state) return;
    d->filling = true;
    const QString name = item->data(0, kNameRole).toString();
    item->setText(0, drawn ? name : name + "  (not drawn)");
    item->setForeground(0, drawn ? palette().brush(QPalette::Text)
                                 : palette().brush(QPalette::Disabled, QPalette::Text));
    item->setData(0, kDrawnRole, drawn);
    item->setCheckState(0, state);
    d->filling = false;
}

bool DataPanel::sceneItemChecked(int id) const {
    const QTreeWidgetItem* item = sceneItem(id);
    return item && item->checkState(0) == Qt::Checked;
}

bool DataPanel::sceneItemDrawn(int id) const {
    const QTreeWidgetItem* item = sceneItem(id);
    return item && item->data(0, kDrawnRole).toBool();
}

void DataPanel::setSceneItemChecked(int id, bool checked) {
    if (QTreeWidgetItem* item = sceneItem(id))
        item->setCheckState(0, checked ? Qt::Checked : Qt::Unchecked);
}

QTreeWidget* DataPanel::sceneTree() const { return d->scene; }

void DataPanel::setTransforms(const QVector<TransformRow>& rows) {
    bool sameShape = rows.size() == d->transformRows.size();
    for (int i = 0; sameShape && i < rows.size(); ++i)
        sameShape = rows[i].name == d->transformRows[i].name &&
                    rows[i].parent == d->transformRows[i].parent;
    d->transformRows = rows;
    if (!sameShape) {
        const QString selected = selectedTransform();
        const QSignalBlocker block(d->transforms);
        d->transforms->clear();
        QMap<QString, QTreeWidgetItem*> byName;
        for (const TransformRow& r : rows) {
            QTreeWidgetItem* parent = byName.value(r.parent, nullptr);
            auto* item = parent ? new QTreeWidgetItem(parent, {r.name})
                                : new QTreeWidgetItem(d->transforms, {r.name});
            byName[r.name] = item;
        }
        d->transforms->expandAll();
        fitHeight(d->transforms);
        QTreeWidgetItem* keep = byName.value(selected, nullptr);
        if (!keep && !rows.isEmpty())
            keep = byName.value(rows.size() > 1 ? rows[1].name : rows[0].name);
        d->transforms->setCurrentItem(keep);
        for (QTreeWidgetItemIterator it(d->transforms); *it; ++it)
            for (const TransformRow& r : rows)
                if (r.name == (*it)->text(0)) (*it)->setToolTip(0, r.description);
    }
    showSelectedTransform();
}

void DataPanel::showSelectedTransform() {
    const QString name = selectedTransform();
    for (const TransformRow& r : d->transformRows) {
        if (r.name != name) continue;
        const QString caption =
            QString("<b>%1</b>: %2<br><i>%3</i>")
                .arg(r.name, r.description.toHtmlEscaped(), r.status.toHtmlEscaped());
        if (d->matrixCaption->text() != caption) d->matrixCaption->setText(caption);
        const QString m = r.matrix.isEmpty() ? QString("(no matrix: %1)").arg(r.status) : r.matrix;
        if (d->matrix->text() != m) d->matrix->setText(m);
        d->copy->setEnabled(!r.matrix.isEmpty());
        return;
    }
    d->matrixCaption->setText({});
    d->matrix->setText("(select a transform)");
    d->copy->setEnabled(false);
}

QString DataPanel::selectedTransform() const {
    const QTreeWidgetItem* item = d->transforms->currentItem();
    return item ? item->text(0) : QString();
}

void DataPanel::selectTransform(const QString& name) {
    for (QTreeWidgetItemIterator it(d->transforms); *it; ++it)
        if ((*it)->text(0) == name) d->transforms->setCurrentItem(*it);
}

QString DataPanel::matrixText() const {
    for (const TransformRow& r : d->transformRows)
        if (r.name == selectedTransform()) return r.matrix;
    return {};
}

QTreeWidget* DataPanel::transformTree() const { return d->transforms; }

void DataPanel::setPoints(const QVector<PointRow>& rows) {
    d->filling = true;
    d->pointRows = rows;
    d->points->setRowCount(rows.size());
    // Items are updated in place: this is called from the table's own itemChanged (an edit's
    // answer), while the edited item is still in use.
    const auto cell = [this](int r, int c) {
        QTableWidgetItem* item = d->points->item(r, c);
        if (!item) {
            item = new QTableWidgetItem;
            d->points->setItem(r, c, item);
        }
        return item;
    };
    for (int r = 0; r < rows.size(); ++r) {
        const PointRow& p = rows[r];
        QTableWidgetItem* lock = cell(r, 0);
        lock->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
        lock->setCheckState(p.locked ? Qt::Checked : Qt::Unchecked);
        lock->setToolTip(QString("Lock %1: it cannot be edited here, in the Planning panel, or "
                                 "picked or dragged in the 3D view")
                             .arg(p.name));
        QTableWidgetItem* name = cell(r, 1);
        name->setText(QString("● %1").arg(p.name));
        name->setFlags(Qt::ItemIsEnabled);
        name->setForeground(QColor(p.colour));
        for (int a = 0; a < 3; ++a) {
            QTableWidgetItem* c = cell(r, 2 + a);
            c->setText(QString::number(p.mm[a], 'f', 2));
            c->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            const bool editable = d->pointEditing && !p.locked;
            c->setFlags(Qt::ItemIsEnabled | Qt::ItemIsSelectable |
                        (editable ? Qt::ItemIsEditable : Qt::NoItemFlags));
            c->setForeground(
                palette().brush(p.locked ? QPalette::Disabled : QPalette::Active, QPalette::Text));
            c->setToolTip(
                p.locked ? QString("%1 is locked: untick Lock to edit it").arg(p.name)
                         : QString("%1 %2 (mm): double-click to edit").arg(p.name, QChar('x' + a)));
        }
    }
    int height =
        d->points->horizontalHeader()->sizeHint().height() + 2 * d->points->frameWidth() + 2;
    for (int r = 0; r < rows.size(); ++r) height += d->points->rowHeight(r);
    d->points->setFixedHeight(height);
    d->filling = false;
}

QTableWidget* DataPanel::pointTable() const { return d->points; }

void DataPanel::editPoint(int row, int axis, const QString& text) {
    if (row < 0 || row >= d->pointRows.size() || axis < 0 || axis > 2) return;
    if (pointLocked(row)) {
        emit lockedPointEditAttempted(row);
        return;
    }
    if (QTableWidgetItem* c = d->points->item(row, 2 + axis))
        c->setText(text);  // itemChanged reports it
}

void DataPanel::setPointLocked(int row, bool locked) {
    if (QTableWidgetItem* c = d->points->item(row, 0))
        c->setCheckState(locked ? Qt::Checked : Qt::Unchecked);
}

bool DataPanel::pointLocked(int row) const {
    return row >= 0 && row < d->pointRows.size() && d->pointRows[row].locked;
}

void DataPanel::setPointEditingEnabled(bool enabled) {
    d->pointEditing = enabled;
    setPoints(d->pointRows);
}

void DataPanel::showPointMessage(const QString& text, bool error) {
    d->pointMessage->setText(text);
    d->pointMessage->setStyleSheet(error ? "QLabel { color: #c02020; font-weight: bold; }"
                                         : "QLabel { color: #2a7a2a; }");
}

QString DataPanel::pointMessage() const { return d->pointMessage->text(); }

}  // namespace vrcm
