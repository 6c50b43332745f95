#pragma once
// Turning port values into pictures: the node thumbnails and the 2D view. Pure functions,
// safe on any thread (QImage only), so thumbnails are made on the evaluation worker.
#include <QImage>
#include <QString>

#include "graph/coord_map.h"
#include "graph/data.h"
#include "graph/image.h"
#include "graph/site_set.h"

namespace mg {

enum class PreviewMode {
    Auto,        // by channel names: ids in false colour, normals as RGB, else grey / RGB
    Grey,        // one channel
    Rgb,         // the first three channels (or r, g, b by name)
    FalseColor,  // integer ids, one colour each
    Normal,      // xyz in [-1, 1] shown as RGB
};

struct PreviewOptions {
    int channel = -1;  // -1: all (RGB composite when there are 3+ channels)
    PreviewMode mode = PreviewMode::Auto;
    float exposure = 0.0f;   // stops, applied to grey and RGB
    bool normalize = false;  // map the channel's min..max to 0..1 (heights)
    int maxSize = 0;         // >0: nearest-sample down to at most this many pixels per side
};

// The mode Auto resolves to for `image` with `options`.
PreviewMode resolvePreviewMode(const Image& image, const PreviewOptions& options);

QImage previewImage(const Image& image, const PreviewOptions& options = {});
// Site polylines drawn on the unit torus into a size×size picture (wrapped at the borders).
QImage previewSites(const SiteSet& sites, int size = 512);
// u/v normalised by the source size as red/green, material in blue steps.
QImage previewCoords(const CoordMap& map, int maxSize = 0);
// Any value: images, sites, coordinate maps, BTFs (the frontal light and view image); a null
// QImage for types without a picture.
QImage previewData(const DataPtr& data, const PreviewOptions& options = {});
// A small square-ish preview for node thumbnails (auto mode, heights normalised).
QImage thumbnailOf(const DataPtr& data, int size);
// "512×512 · 1 channel (height)" and the like, for the 2D view's header and tooltips.
QString describeData(const DataPtr& data);
// The colour an id gets in false colour (stable across runs).
QRgb falseColor(long long id);

}  // namespace mg
