#pragma once
// File ▸ Export Material…: where and what to export of the output shown in the 2D view —
// baked maps + MaterialX (any Image or Btf output), and for BTFs a Bonn-style image set and
// the native .mgbtf. The export itself is nodes/export/export_value.h, as for the CLI.
#include <QDialog>

#include "nodes/export/export_value.h"

class QCheckBox;
class QComboBox;
class QLineEdit;
class QSpinBox;

namespace mg {

class ExportDialog : public QDialog {
    Q_OBJECT
public:
    // `isBtf` enables the BTF-only targets; `name` is the default file stem (the node id).
    ExportDialog(bool isBtf, const QString& name, const QString& folder,
                 QWidget* parent = nullptr);
    // The targets as chosen: MaterialX in FOLDER, the image set in FOLDER/NAME_bonn, the
    // native file FOLDER/NAME.mgbtf.
    ExportRequest request() const;

private:
    QLineEdit* folder_;
    QLineEdit* name_;
    QSpinBox* size_;
    QCheckBox* materialx_;
    QCheckBox* bonn_;
    QCheckBox* mgbtf_;
    QComboBox* encoding_;
};

}  // namespace mg
