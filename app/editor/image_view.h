#pragma once
// The 2D view: one output of the selected node, large. Images with a channel picker, display
// mode (auto / grey / RGB / false colour for id maps / normals as RGB), exposure, min..max
// normalisation, a 3×3 tiling preview and a pixel readout under the cursor; site sets as
// polylines; coordinate maps with u, v as red, green. Zoom with the wheel, pan by dragging.
#include <QImage>
#include <QWidget>

#include "data_preview.h"
#include "graph/graph.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;

namespace mg {

class ImageCanvas : public QWidget {
    Q_OBJECT
public:
    explicit ImageCanvas(QWidget* parent = nullptr);
    void setImage(const QImage& image, QSize dataSize);
    void setTiled(bool on);
    void fit();
    // Data pixel under a widget position (wrapped when tiled), or (-1, -1).
    QPoint pixelAt(QPointF widgetPos) const;
    QSize sizeHint() const override { return {360, 360}; }

signals:
    void hovered(QPoint pixel);

protected:
    void paintEvent(QPaintEvent*) override;
    void wheelEvent(QWheelEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void resizeEvent(QResizeEvent*) override;

private:
    QRectF imageRect() const;  // where the (centre) tile is drawn
    QImage image_;
    QSize dataSize_;
    bool tiled_ = false;
    double zoom_ = 1.0;  // widget pixels per image pixel
    QPointF pan_;        // offset of the image centre from the widget centre
    QPoint dragLast_;
    bool fitted_ = false;
};

class ImageView : public QWidget {
    Q_OBJECT
public:
    explicit ImageView(QWidget* parent = nullptr);

    // The node whose outputs the view offers (the output combo lists its ports).
    void setNode(const Graph& graph, const QString& node);
    std::optional<PortRef> port() const;
    void setData(const DataPtr& data, const QString& error);
    const DataPtr& data() const { return data_; }
    const QImage& shownImage() const { return shown_; }
    PreviewOptions options() const;

    QComboBox* outputCombo() const { return output_; }
    QComboBox* channelCombo() const { return channel_; }
    QComboBox* modeCombo() const { return mode_; }
    QSlider* exposureSlider() const { return exposure_; }
    QCheckBox* tileBox() const { return tile_; }
    QCheckBox* normalizeBox() const { return normalize_; }
    ImageCanvas* canvas() const { return canvas_; }
    QString readout(QPoint pixel) const;  // the text the readout line shows for a pixel

signals:
    void portChosen(std::optional<PortRef> port);

private:
    void render();
    void fillChannels();

    QString node_;
    DataPtr data_;
    QImage shown_;
    QComboBox *output_, *channel_, *mode_;
    QSlider* exposure_;
    QLabel *exposureLabel_, *info_, *readout_;
    QCheckBox *tile_, *normalize_;
    ImageCanvas* canvas_;
};

}  // namespace mg
