#include "image_view.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>

#include "graph_model.h"

namespace mg {

ImageCanvas::ImageCanvas(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setMinimumSize(160, 160);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void ImageCanvas::setImage(const QImage& image, QSize dataSize) {
    const bool sizeChanged = image.size() != image_.size();
    image_ = image;
    dataSize_ = dataSize;
    if (sizeChanged || !fitted_) fit();
    update();
}

void ImageCanvas::setTiled(bool on) {
    tiled_ = on;
    fit();
}

void ImageCanvas::fit() {
    if (image_.isNull()) return;
    const double tiles = tiled_ ? 3.0 : 1.0;
    zoom_ = std::min(width() / (image_.width() * tiles), height() / (image_.height() * tiles)) * 0.96;
    pan_ = {};
    fitted_ = true;
    update();
}

QRectF ImageCanvas::imageRect() const {
    const QSizeF s(image_.width() * zoom_, image_.height() * zoom_);
    const QPointF c = QPointF(width() / 2.0, height() / 2.0) + pan_;
    return {c - QPointF(s.width() / 2, s.height() / 2), s};
}

QPoint ImageCanvas::pixelAt(QPointF pos) const {
    if (image_.isNull() || dataSize_.isEmpty()) return {-1, -1};
    const QRectF r = imageRect();
    const double u = (pos.x() - r.left()) / r.width(), v = (pos.y() - r.top()) / r.height();
    if (!tiled_ && (u < 0 || u >= 1 || v < 0 || v >= 1)) return {-1, -1};
    if (tiled_ && (u < -1 || u >= 2 || v < -1 || v >= 2)) return {-1, -1};
    const int x = wrapIndex(int(std::floor(u * dataSize_.width())), dataSize_.width());
    const int y = wrapIndex(int(std::floor(v * dataSize_.height())), dataSize_.height());
    return {x, y};
}

void ImageCanvas::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(22, 22, 25));
    if (image_.isNull()) return;
    // Nearest filtering when magnified: texels stay readable.
    p.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ < 1.0);
    const QRectF r = imageRect();
    if (tiled_) {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                p.drawImage(r.translated(dx * r.width(), dy * r.height()), image_);
        p.setPen(QPen(QColor(255, 255, 255, 60), 1, Qt::DashLine));
        p.drawRect(r);
    } else {
        p.drawImage(r, image_);
    }
}

void ImageCanvas::wheelEvent(QWheelEvent* e) {
    const double f = std::pow(1.2, e->angleDelta().y() / 120.0);
    // Zoom about the cursor.
    const QPointF c = QPointF(width() / 2.0, height() / 2.0);
    const QPointF m = e->position() - c;
    pan_ = m - (m - pan_) * f;
    zoom_ = std::clamp(zoom_ * f, 0.02, 64.0);
    update();
}

void ImageCanvas::mousePressEvent(QMouseEvent* e) { dragLast_ = e->pos(); }

void ImageCanvas::mouseMoveEvent(QMouseEvent* e) {
    if (e->buttons() & (Qt::LeftButton | Qt::MiddleButton)) {
        pan_ += e->pos() - dragLast_;
        dragLast_ = e->pos();
        update();
    }
    emit hovered(pixelAt(e->position()));
}

void ImageCanvas::resizeEvent(QResizeEvent*) { fit(); }

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
    auto* v = new QVBoxLayout(this);
    v->setContentsMargins(4, 4, 4, 4);
    auto* bar = new QHBoxLayout;
    output_ = new QComboBox(this);
    output_->setToolTip(tr("Output shown"));
    channel_ = new QComboBox(this);
    channel_->setToolTip(tr("Channel"));
    mode_ = new QComboBox(this);
    mode_->addItem(tr("Auto"), int(PreviewMode::Auto));
    mode_->addItem(tr("Grey"), int(PreviewMode::Grey));
    mode_->addItem(tr("RGB"), int(PreviewMode::Rgb));
    mode_->addItem(tr("False colour"), int(PreviewMode::FalseColor));
    mode_->addItem(tr("Normal"), int(PreviewMode::Normal));
    mode_->setToolTip(tr("Display: false colour for id maps, normals as RGB"));
    bar->addWidget(output_, 1);
    bar->addWidget(channel_);
    bar->addWidget(mode_);
    v->addLayout(bar);

    auto* bar2 = new QHBoxLayout;
    exposure_ = new QSlider(Qt::Horizontal, this);
    exposure_->setRange(-80, 80);  // tenths of a stop
    exposure_->setToolTip(tr("Exposure (stops); double-click the label to reset"));
    exposureLabel_ = new QLabel(this);
    exposureLabel_->setMinimumWidth(64);
    normalize_ = new QCheckBox(tr("Min..max"), this);
    normalize_->setToolTip(tr("Stretch the value range to black..white"));
    normalize_->setChecked(true);
    tile_ = new QCheckBox(tr("Tile 3×3"), this);
    tile_->setToolTip(tr("Repeat the texture to check that it tiles"));
    auto* fit = new QToolButton(this);
    fit->setText(tr("Fit"));
    bar2->addWidget(new QLabel(tr("Exposure"), this));
    bar2->addWidget(exposure_, 1);
    bar2->addWidget(exposureLabel_);
    bar2->addWidget(normalize_);
    bar2->addWidget(tile_);
    bar2->addWidget(fit);
    v->addLayout(bar2);

    canvas_ = new ImageCanvas(this);
    v->addWidget(canvas_, 1);
    info_ = new QLabel(this);
    info_->setWordWrap(true);
    readout_ = new QLabel(this);
    readout_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    v->addWidget(info_);
    v->addWidget(readout_);

    connect(output_, &QComboBox::activated, this, [this] { emit portChosen(port()); });
    connect(channel_, &QComboBox::activated, this, &ImageView::render);
    connect(mode_, &QComboBox::activated, this, &ImageView::render);
    connect(exposure_, &QSlider::valueChanged, this, &ImageView::render);
    connect(normalize_, &QCheckBox::toggled, this, &ImageView::render);
    connect(tile_, &QCheckBox::toggled, canvas_, &ImageCanvas::setTiled);
    connect(fit, &QToolButton::clicked, canvas_, &ImageCanvas::fit);
    connect(canvas_, &ImageCanvas::hovered, this,
            [this](QPoint px) { readout_->setText(readout(px)); });
    render();
}

void ImageView::setNode(const Graph& graph, const QString& node) {
    const QString previous = output_->currentData().toString();
    node_ = node;
    output_->clear();
    if (graph.hasNode(GraphModel::s(node))) {
        for (const auto& out : graph.defOf(GraphModel::s(node)).outputs)
            output_->addItem(QStringLiteral("%1.%2 (%3)")
                                 .arg(node, GraphModel::q(out.name),
                                      QString::fromUtf8(portTypeName(out.type).data())),
                             QStringLiteral("%1.%2").arg(node, GraphModel::q(out.name)));
    }
    const int keep = output_->findData(previous);
    if (keep >= 0) output_->setCurrentIndex(keep);
    emit portChosen(port());
}

std::optional<PortRef> ImageView::port() const {
    if (output_->currentIndex() < 0) return std::nullopt;
    return PortRef::parse(GraphModel::s(output_->currentData().toString()));
}

void ImageView::setData(const DataPtr& data, const QString& error) {
    data_ = data;
    fillChannels();
    if (!error.isEmpty())
        info_->setText(QStringLiteral("<span style='color:#ff7070'>%1</span>").arg(error.toHtmlEscaped()));
    else
        info_->setText(data ? describeData(data) : tr("No output selected"));
    render();
}

void ImageView::fillChannels() {
    const QString previous = channel_->currentText();
    channel_->clear();
    auto img = dataAs<Image>(data_);
    channel_->setEnabled(img != nullptr);
    mode_->setEnabled(img != nullptr);
    exposure_->setEnabled(img != nullptr);
    normalize_->setEnabled(img != nullptr);
    if (!img) return;
    channel_->addItem(tr("All"), -1);
    for (int c = 0; c < img->channelCount(); ++c)
        channel_->addItem(GraphModel::q(img->channelName(c)), c);
    const int keep = channel_->findText(previous);
    channel_->setCurrentIndex(keep >= 0 ? keep : 0);
}

PreviewOptions ImageView::options() const {
    PreviewOptions o;
    o.channel = channel_->currentIndex() >= 0 ? channel_->currentData().toInt() : -1;
    o.mode = PreviewMode(mode_->currentData().toInt());
    o.exposure = exposure_->value() / 10.0f;
    o.normalize = normalize_->isChecked();
    return o;
}

void ImageView::render() {
    exposureLabel_->setText(QStringLiteral("%1%2 EV")
                                .arg(exposure_->value() >= 0 ? "+" : "")
                                .arg(exposure_->value() / 10.0, 0, 'f', 1));
    shown_ = data_ ? previewData(data_, options()) : QImage();
    QSize dataSize = shown_.size();
    if (auto img = dataAs<Image>(data_)) dataSize = {img->width(), img->height()};
    if (auto c = dataAs<CoordMap>(data_)) dataSize = {c->width(), c->height()};
    canvas_->setImage(shown_, dataSize);
}

QString ImageView::readout(QPoint px) const {
    if (px.x() < 0) return {};
    if (auto img = dataAs<Image>(data_)) {
        if (px.x() >= img->width() || px.y() >= img->height()) return {};
        QStringList values;
        for (int c = 0; c < std::min(img->channelCount(), 8); ++c)
            values << QStringLiteral("%1=%2")
                          .arg(GraphModel::q(img->channelName(c)))
                          .arg(img->at(px.x(), px.y(), c), 0, 'g', 5);
        if (img->channelCount() > 8) values << QStringLiteral("…");
        return QStringLiteral("(%1, %2)  %3").arg(px.x()).arg(px.y()).arg(values.join("  "));
    }
    if (auto c = dataAs<CoordMap>(data_)) {
        if (px.x() >= c->width() || px.y() >= c->height()) return {};
        return QStringLiteral("(%1, %2)  u=%3  v=%4  material=%5")
            .arg(px.x())
            .arg(px.y())
            .arg(c->u(px.x(), px.y()), 0, 'g', 5)
            .arg(c->v(px.x(), px.y()), 0, 'g', 5)
            .arg(c->material(px.x(), px.y()));
    }
    if (dataAs<SiteSet>(data_) && !shown_.isNull())
        return QStringLiteral("uv = (%1, %2)")
            .arg((px.x() + 0.5) / shown_.width(), 0, 'f', 4)
            .arg((px.y() + 0.5) / shown_.height(), 0, 'f', 4);
    return {};
}

}  // namespace mg
