#include "widgets/panels/ImagePanel.h"

#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

namespace vrcm {

namespace {

QString coord(double v) { return QString::number(v, 'f', 1); }

QString pointText(const std::optional<Vector3d>& p) {
    if (!p) return "not set";
    return QString("R %1  A %2  S %3").arg(coord(p->x()), coord(p->y()), coord(p->z()));
}

QPushButton* makeButton(const QString& text, const QString& name, const QString& tip) {
    auto* b = new QPushButton(text);
    b->setObjectName(name);
    b->setToolTip(tip);
    return b;
}

}  // namespace

struct ImagePanel::Impl {
    QLabel* volumeText = nullptr;
    QLabel* entryText = nullptr;
    QLabel* targetText = nullptr;
    QLabel* planStatus = nullptr;
    QLabel* registrationText = nullptr;
    QLabel* touchText = nullptr;
    QTableWidget* table = nullptr;
    QVector<QPushButton*> buttons;
    QVector<FiducialRow> rows;
    bool haveVolume = false, registered = false, canRegister = false, touching = false,
         editing = true;
    int pickMode = 0;
    QPushButton* add(QPushButton* b) {
        buttons.push_back(b);
        return b;
    }
};

ImagePanel::ImagePanel(QWidget* parent) : QWidget(parent), d(std::make_unique<Impl>()) {
    auto* top = new QVBoxLayout(this);
    top->setContentsMargins(2, 2, 2, 2);

    // ---- volume
    auto* volumeBox = new QGroupBox("Volume");
    auto* vl = new QVBoxLayout(volumeBox);
    d->volumeText = new QLabel(
        "No volume. Open a CT or MR scan (NRRD, NIfTI, MetaImage, DICOM folder), or the "
        "sample phantom of the scenario.");
    d->volumeText->setObjectName("volumeText");
    d->volumeText->setWordWrap(true);
    vl->addWidget(d->volumeText);
    auto* vb = new QHBoxLayout;
    auto* open =
        d->add(makeButton("Open...", "openVolume", "A volume file or a DICOM folder (Ctrl+I)"));
    auto* phantom = d->add(
        makeButton("Sample phantom", "samplePhantom",
                   "The scenario's CT box phantom: a lesion at the target, 7 fiducials on the "
                   "skin, a suggested plan"));
    auto* close = d->add(
        makeButton("Close", "closeVolume", "Close the volume (its plan, fiducials, registration)"));
    vb->addWidget(open);
    vb->addWidget(phantom);
    vb->addWidget(close);
    vl->addLayout(vb);
    top->addWidget(volumeBox);
    connect(open, &QPushButton::clicked, this, &ImagePanel::openVolumeRequested);
    connect(phantom, &QPushButton::clicked, this, &ImagePanel::samplePhantomRequested);
    connect(close, &QPushButton::clicked, this, &ImagePanel::closeVolumeRequested);

    // ---- plan on the image
    auto* planBox = new QGroupBox("Plan on the image (RAS, mm)");
    auto* pl = new QGridLayout(planBox);
    d->entryText = new QLabel(pointText(std::nullopt));
    d->entryText->setObjectName("imageEntry");
    d->targetText = new QLabel(pointText(std::nullopt));
    d->targetText->setObjectName("imageTarget");
    auto* pickEntry =
        d->add(makeButton("Pick", "pickImageEntry", "Click the entry on a slice view"));
    auto* pickTarget =
        d->add(makeButton("Pick", "pickImageTarget", "Click the target on a slice view"));
    pickEntry->setCheckable(true);
    pickTarget->setCheckable(true);
    auto* entryName = new QLabel("<span style='color:#1f9e3a'>&#9679;</span> Entry");
    auto* targetName = new QLabel("<span style='color:#d23030'>&#9679;</span> Target");
    pl->addWidget(entryName, 0, 0);
    pl->addWidget(d->entryText, 0, 1);
    pl->addWidget(pickEntry, 0, 2);
    pl->addWidget(targetName, 1, 0);
    pl->addWidget(d->targetText, 1, 1);
    pl->addWidget(pickTarget, 1, 2);
    pl->setColumnStretch(1, 1);
    d->planStatus = new QLabel;
    d->planStatus->setObjectName("imagePlanStatus");
    d->planStatus->setWordWrap(true);
    pl->addWidget(d->planStatus, 2, 0, 1, 3);
    auto* pb = new QHBoxLayout;
    auto* loadPlan =
        d->add(makeButton("Load plan...", "loadImagePlan", "A Slicer markups plan (.mrk.json)"));
    auto* savePlan =
        d->add(makeButton("Save plan...", "saveImagePlan", "As a Slicer markups line (.mrk.json)"));
    pb->addWidget(loadPlan);
    pb->addWidget(savePlan);
    pb->addStretch(1);
    pl->addLayout(pb, 3, 0, 1, 3);
    top->addWidget(planBox);
    connect(pickEntry, &QPushButton::clicked, this,
            [this](bool on) { emit pickRequested(on ? 1 : 0); });
    connect(pickTarget, &QPushButton::clicked, this,
            [this](bool on) { emit pickRequested(on ? 2 : 0); });
    connect(loadPlan, &QPushButton::clicked, this, &ImagePanel::loadPlanRequested);
    connect(savePlan, &QPushButton::clicked, this, &ImagePanel::savePlanRequested);

    // ---- fiducials
    auto* fidBox = new QGroupBox("Fiducials");
    auto* fl = new QVBoxLayout(fidBox);
    d->table = new QTableWidget(0, 6);
    d->table->setObjectName("fiducialTable");
    d->table->setHorizontalHeaderLabels({"Label", "R", "A", "S", "Touch", "Res."});
    d->table->horizontalHeaderItem(5)->setToolTip(
        "Distance (mm) between the touched point and the image point "
        "mapped by the registration");
    d->table->verticalHeader()->setVisible(false);
    d->table->setSelectionBehavior(QAbstractItemView::SelectRows);
    d->table->setSelectionMode(QAbstractItemView::SingleSelection);
    d->table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    // The columns share the panel's width: no horizontal scrolling in a narrow module panel.
    d->table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    d->table->horizontalHeader()->setMinimumSectionSize(20);
    d->table->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    d->table->setMinimumHeight(150);
    fl->addWidget(d->table);
    auto* fb1 = new QHBoxLayout;
    auto* addF =
        d->add(makeButton("Add", "addFiducial", "Click a fiducial's centre on a slice view"));
    addF->setCheckable(true);
    auto* detect = d->add(
        makeButton("Detect", "detectFiducials", "Find bright spherical markers in the volume"));
    auto* remove = d->add(makeButton("Remove", "removeFiducial", "Remove the selected fiducial"));
    auto* loadF = d->add(makeButton("Load...", "loadFiducials", "A Slicer point list (.mrk.json)"));
    auto* saveF =
        d->add(makeButton("Save...", "saveFiducials", "As a Slicer point list (.mrk.json, LPS)"));
    for (auto* b : {addF, detect, remove}) fb1->addWidget(b);
    fl->addLayout(fb1);
    auto* fb3 = new QHBoxLayout;
    for (auto* b : {loadF, saveF}) fb3->addWidget(b);
    fb3->addStretch(1);
    fl->addLayout(fb3);
    auto* fb2 = new QHBoxLayout;
    auto* touch =
        d->add(makeButton("Touch selected", "touchFiducial",
                          "Hold the calibrated needle tip on the selected fiducial: the station "
                          "averages about 2 s of samples and refuses while the tool moves"));
    auto* loadT =
        d->add(makeButton("Load touched...", "loadTrackerFiducials",
                          "Tracker-frame points from a file (paired by label, else by order)"));
    fb2->addWidget(touch);
    fb2->addWidget(loadT);
    fb2->addStretch(1);
    fl->addLayout(fb2);
    d->touchText = new QLabel;
    d->touchText->setObjectName("touchProgress");
    d->touchText->setWordWrap(true);
    d->touchText->hide();
    fl->addWidget(d->touchText);
    top->addWidget(fidBox);
    connect(addF, &QPushButton::clicked, this, [this](bool on) { emit pickRequested(on ? 3 : 0); });
    connect(detect, &QPushButton::clicked, this, &ImagePanel::detectRequested);
    connect(remove, &QPushButton::clicked, this, [this] {
        if (selectedFiducial() >= 0) emit removeFiducialRequested(selectedFiducial());
    });
    connect(loadF, &QPushButton::clicked, this, &ImagePanel::loadFiducialsRequested);
    connect(saveF, &QPushButton::clicked, this, &ImagePanel::saveFiducialsRequested);
    connect(touch, &QPushButton::clicked, this, [this] {
        if (selectedFiducial() >= 0) emit touchRequested(selectedFiducial());
    });
    connect(loadT, &QPushButton::clicked, this, &ImagePanel::loadTrackerPointsRequested);
    connect(d->table, &QTableWidget::itemSelectionChanged, this, [this] {
        updateButtons();
        emit fiducialSelected(selectedFiducial());
    });

    // ---- registration
    auto* regBox = new QGroupBox("Registration ImageToTracker");
    auto* rl = new QVBoxLayout(regBox);
    d->registrationText = new QLabel("Not registered.");
    d->registrationText->setObjectName("registrationText");
    d->registrationText->setWordWrap(true);
    d->registrationText->setTextFormat(Qt::RichText);
    rl->addWidget(d->registrationText);
    auto* rb = new QHBoxLayout;
    auto* reg = d->add(
        makeButton("Register", "registerFiducials",
                   "Paired-point rigid registration of the touched fiducials (FRE, expected TRE)"));
    auto* loadR = d->add(makeButton("Load...", "loadRegistration",
                                    "ImageToTracker from an ITK transform file (.tfm)"));
    auto* saveR = d->add(makeButton("Save...", "saveRegistration",
                                    "ImageToTracker as Slicer saves a transform (.tfm)"));
    auto* clearR = d->add(makeButton("Clear", "clearRegistration", "Forget the registration"));
    // Register is the section's action, on its own row; the files and Clear below it.
    rl->addWidget(reg);
    for (auto* b : {loadR, saveR, clearR}) rb->addWidget(b);
    rl->addLayout(rb);
    top->addWidget(regBox);
    connect(reg, &QPushButton::clicked, this, &ImagePanel::registerRequested);
    connect(loadR, &QPushButton::clicked, this, &ImagePanel::loadRegistrationRequested);
    connect(saveR, &QPushButton::clicked, this, &ImagePanel::saveRegistrationRequested);
    connect(clearR, &QPushButton::clicked, this, &ImagePanel::clearRegistrationRequested);
    top->addStretch(1);
    updateButtons();
}

ImagePanel::~ImagePanel() = default;

QPushButton* ImagePanel::button(const QString& objectName) const {
    for (auto* b : d->buttons)
        if (b->objectName() == objectName) return b;
    return nullptr;
}

QTableWidget* ImagePanel::fiducialTable() const { return d->table; }

void ImagePanel::setVolumeText(const QString& text, bool haveVolume) {
    d->volumeText->setText(text);
    d->haveVolume = haveVolume;
    updateButtons();
}

void ImagePanel::setImagePlan(const std::optional<Vector3d>& entryRas,
                              const std::optional<Vector3d>& targetRas, const QString& status,
                              bool statusIsProblem) {
    d->entryText->setText(pointText(entryRas));
    d->targetText->setText(pointText(targetRas));
    d->planStatus->setText(status);
    d->planStatus->setStyleSheet(statusIsProblem ? "QLabel { color: #b03020; }"
                                                 : "QLabel { color: #306030; }");
    updateButtons();
}

void ImagePanel::setFiducials(const QVector<FiducialRow>& rows) {
    const int selected = selectedFiducial();
    d->rows = rows;
    d->table->setRowCount(rows.size());
    for (int i = 0; i < rows.size(); ++i) {
        const FiducialRow& r = rows[i];
        const QString cells[6] = {r.label,
                                  coord(r.ras.x()),
                                  coord(r.ras.y()),
                                  coord(r.ras.z()),
                                  r.touched ? "yes" : "-",
                                  r.residualMm ? QString::number(*r.residualMm, 'f', 2) : "-"};
        for (int c = 0; c < 6; ++c) {
            auto* item = d->table->item(i, c);
            if (!item) {
                item = new QTableWidgetItem;
                d->table->setItem(i, c, item);
            }
            item->setText(cells[c]);
            item->setTextAlignment(c == 0 ? Qt::AlignLeft | Qt::AlignVCenter
                                          : Qt::AlignRight | Qt::AlignVCenter);
            item->setToolTip(c == 4 ? r.touchedToolTip : QString());
        }
    }
    if (selected >= 0 && selected < rows.size()) selectFiducial(selected);
    updateButtons();
}

int ImagePanel::selectedFiducial() const {
    const auto sel = d->table->selectionModel()->selectedRows();
    return sel.isEmpty() ? -1 : sel.first().row();
}

void ImagePanel::selectFiducial(int row) {
    if (row < 0 || row >= d->table->rowCount()) {
        d->table->clearSelection();
        return;
    }
    d->table->selectRow(row);
}

void ImagePanel::setRegistration(const QString& html, bool registered, bool canRegister) {
    d->registrationText->setText(html);
    d->registered = registered;
    d->canRegister = canRegister;
    updateButtons();
}

void ImagePanel::setTouchProgress(const QString& text) {
    d->touching = !text.isEmpty();
    d->touchText->setText(text);
    d->touchText->setVisible(d->touching);
    updateButtons();
}

void ImagePanel::setEditingEnabled(bool enabled) {
    d->editing = enabled;
    updateButtons();
}

void ImagePanel::showPickMode(int mode) {
    d->pickMode = mode;
    button("pickImageEntry")->setChecked(mode == 1);
    button("pickImageTarget")->setChecked(mode == 2);
    button("addFiducial")->setChecked(mode == 3);
}

void ImagePanel::updateButtons() {
    const bool free = d->editing && !d->touching;
    const int sel = selectedFiducial();
    const bool haveRows = !d->rows.isEmpty();
    const auto set = [this](const char* name, bool on) {
        if (auto* b = button(name)) b->setEnabled(on);
    };
    set("openVolume", free);
    set("samplePhantom", free);
    set("closeVolume", free && d->haveVolume);
    set("pickImageEntry", free && d->haveVolume);
    set("pickImageTarget", free && d->haveVolume);
    set("loadImagePlan", free);
    set("saveImagePlan", d->entryText->text() != "not set" && d->targetText->text() != "not set");
    set("addFiducial", free && d->haveVolume);
    set("detectFiducials", free && d->haveVolume);
    set("removeFiducial", free && sel >= 0);
    set("loadFiducials", free);
    set("saveFiducials", haveRows);
    set("touchFiducial", free && sel >= 0 && sel < d->rows.size() && d->rows[sel].canTouch);
    set("loadTrackerFiducials", free && haveRows);
    set("registerFiducials", free && d->canRegister);
    set("loadRegistration", free);
    set("saveRegistration", d->registered);
    set("clearRegistration", free && d->registered);
}

}  // namespace vrcm
