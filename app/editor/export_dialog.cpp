#include "export_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>

#include "nodes/export/materialx.h"

namespace mg {

ExportDialog::ExportDialog(bool isBtf, const QString& name, const QString& folder,
                           QWidget* parent)
    : QDialog(parent) {
    setWindowTitle(tr("Export Material"));
    auto* form = new QFormLayout(this);

    folder_ = new QLineEdit(folder, this);
    auto* browse = new QPushButton(tr("Browse…"), this);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Export into"),
                                                              folder_->text());
        if (!dir.isEmpty()) folder_->setText(dir);
    });
    auto* folderRow = new QHBoxLayout;
    folderRow->addWidget(folder_, 1);
    folderRow->addWidget(browse);
    form->addRow(tr("Folder"), folderRow);

    name_ = new QLineEdit(QString::fromStdString(materialxName(name.toStdString())), this);
    name_->setToolTip(tr("MaterialX element and file name stem"));
    form->addRow(tr("Name"), name_);

    size_ = new QSpinBox(this);
    size_->setRange(0, 16384);
    size_->setSpecialValueText(tr("output size"));
    size_->setToolTip(tr("Baked maps are resampled to N × N (0: the output's own size)"));
    form->addRow(tr("Map size"), size_);

    materialx_ = new QCheckBox(tr("Baked maps + MaterialX (.mtlx)"), this);
    materialx_->setChecked(true);
    form->addRow(materialx_);
    bonn_ = new QCheckBox(tr("Bonn-style image set (one image per light and view)"), this);
    mgbtf_ = new QCheckBox(tr("Native BTF file (.mgbtf)"), this);
    encoding_ = new QComboBox(this);
    encoding_->addItem(tr("8-bit sRGB PNG"), "srgb8");
    encoding_->addItem(tr("16-bit sRGB PNG"), "srgb16");
    encoding_->addItem(tr("linear half EXR"), "exr");
    for (QWidget* w : {static_cast<QWidget*>(bonn_), static_cast<QWidget*>(mgbtf_),
                       static_cast<QWidget*>(encoding_)}) {
        w->setEnabled(isBtf);
        if (!isBtf) w->setToolTip(tr("Only for BTF outputs"));
    }
    form->addRow(bonn_);
    form->addRow(tr("Image encoding"), encoding_);
    form->addRow(mgbtf_);

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    form->addRow(buttons);
}

ExportRequest ExportDialog::request() const {
    ExportRequest r;
    const std::filesystem::path dir = folder_->text().toStdString();
    r.name = name_->text().isEmpty() ? std::string("material") : name_->text().toStdString();
    r.size = size_->value();
    if (materialx_->isChecked()) r.materialxDir = dir;
    if (bonn_->isEnabled() && bonn_->isChecked()) r.bonnDir = dir / (r.name + "_bonn");
    if (mgbtf_->isEnabled() && mgbtf_->isChecked()) r.mgbtfFile = dir / (r.name + ".mgbtf");
    r.encoding = bonnEncodingFromName(encoding_->currentData().toString().toStdString());
    return r;
}

}  // namespace mg
