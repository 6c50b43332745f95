#pragma once
// ViewportPanel: the editor's 3D dock. It hosts viewport/'s ViewportWidget and shows the
// value of the viewed output (the one in the 2D view, i.e. the selected node's) on a mesh:
// an image as a shaded heightfield, a BTF with real BTF shading. It is fed the evaluator's
// results; nothing is computed on the UI thread except turning a finished heightfield into a
// texture. A BTF's shading model (a PCA for large data) is built on a worker thread; a newer
// value cancels it.
#include <QWidget>
#include <memory>
#include <mutex>

#include "graph/cancel.h"
#include "graph/data.h"
#include "viewport/viewport_widget.h"

class QComboBox;
class QLabel;

namespace mg {

class ViewportPanel : public QWidget {
    Q_OBJECT
public:
    explicit ViewportPanel(QWidget* parent = nullptr);
    ~ViewportPanel() override;

    ViewportWidget* viewport() const { return viewport_; }
    QComboBox* meshCombo() const { return mesh_; }
    // Shows a value: Image → heightfield, Btf → BTF shading; anything else (or null) clears
    // the mesh to flat and says why in the caption.
    void setData(const DataPtr& data, const QString& what, const QString& error = {});
    // What is on the mesh now: "heightfield", "btf", or empty (flat).
    const QString& shownKind() const { return kind_; }
    QString caption() const;
    bool isBuildingModel() const { return building_; }

signals:
    void shown();  // the mesh shows the last value given (a BTF model finished building)

protected:
    // Until the user moves the camera, the mesh is refitted to the dock's shape.
    void resizeEvent(QResizeEvent* event) override;
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void btfModelReady(int generation, std::shared_ptr<const BtfShadingModel> model,
                       const QString& error);

    ViewportWidget* viewport_;
    QComboBox* mesh_;
    QLabel* caption_;
    QString kind_;
    int generation_ = 0;
    bool building_ = false;
    bool cameraTouched_ = false;
    CancelToken cancel_;
    // Guards `this` for worker threads that finish after the panel is gone.
    struct Life {
        std::mutex mutex;
        bool alive = true;
    };
    std::shared_ptr<Life> life_;
};

}  // namespace mg
