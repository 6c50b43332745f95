#include "data_preview.h"

#include <QObject>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <array>
#include <cmath>

#include "graph/btf.h"
#include "nodes/btf/btf_data.h"

namespace mg {

namespace {

// Display values are linear; a plain 2.2 gamma keeps greys readable without colour
// management. A table keeps the per-pixel cost to a multiply and a load.
constexpr int kGammaSteps = 4096;
const std::array<uchar, kGammaSteps + 1>& gammaTable() {
    static const auto table = [] {
        std::array<uchar, kGammaSteps + 1> t{};
        for (int i = 0; i <= kGammaSteps; ++i)
            t[i] = uchar(std::lround(std::pow(double(i) / kGammaSteps, 1.0 / 2.2) * 255.0));
        return t;
    }();
    return table;
}

uchar toByte(float v) {
    if (!(v > 0.0f)) return 0;  // also catches NaN
    if (v >= 1.0f) return 255;
    return gammaTable()[int(v * kGammaSteps + 0.5f)];
}

bool isIdName(const std::string& n) {
    std::string l = n;
    std::transform(l.begin(), l.end(), l.begin(), ::tolower);
    return l == "id" || l.ends_with("_id") || l.ends_with(".id") || l == "cellid" ||
           l.find("cell") != std::string::npos || l.find("label") != std::string::npos;
}

bool looksLikeNormal(const Image& img) {
    if (img.channelCount() < 3) return false;
    auto name = [&](int c) {
        std::string l = img.channelName(c);
        std::transform(l.begin(), l.end(), l.begin(), ::tolower);
        return l;
    };
    const std::string a = name(0);
    return (a == "nx" || a.starts_with("normal") || a == "n.x") && name(1) != "g";
}

int channelByName(const Image& img, std::initializer_list<const char*> names) {
    for (const char* n : names) {
        const int c = img.channelIndex(n);
        if (c >= 0) return c;
    }
    return -1;
}

}  // namespace

QRgb falseColor(long long id) {
    uint64_t h = uint64_t(id) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    // Bright, saturated colours: avoid near-black so cells stay visible.
    return qRgb(64 + int(h & 0xBF), 64 + int((h >> 8) & 0xBF), 64 + int((h >> 16) & 0xBF));
}

PreviewMode resolvePreviewMode(const Image& image, const PreviewOptions& o) {
    if (o.mode != PreviewMode::Auto) return o.mode;
    if (image.channelCount() == 0) return PreviewMode::Grey;
    if (o.channel >= 0 && o.channel < image.channelCount())
        return isIdName(image.channelName(o.channel)) ? PreviewMode::FalseColor
                                                      : PreviewMode::Grey;
    if (looksLikeNormal(image)) return PreviewMode::Normal;
    if (image.channelCount() >= 3) return PreviewMode::Rgb;
    return isIdName(image.channelName(0)) ? PreviewMode::FalseColor : PreviewMode::Grey;
}

QImage previewImage(const Image& image, const PreviewOptions& o) {
    if (image.empty() || image.channelCount() == 0) return {};
    const PreviewMode mode = resolvePreviewMode(image, o);
    const int w = image.width(), h = image.height();
    int ow = w, oh = h;
    if (o.maxSize > 0 && std::max(w, h) > o.maxSize) {
        const double s = double(o.maxSize) / std::max(w, h);
        ow = std::max(1, int(w * s));
        oh = std::max(1, int(h * s));
    }
    const int chosen = (o.channel >= 0 && o.channel < image.channelCount()) ? o.channel : 0;
    int rgb[3] = {chosen, chosen, chosen};
    if (mode == PreviewMode::Rgb || mode == PreviewMode::Normal) {
        const int r = channelByName(image, {"r", "R", "red", "x", "nx"});
        const int g = channelByName(image, {"g", "G", "green", "y", "ny"});
        const int b = channelByName(image, {"b", "B", "blue", "z", "nz"});
        const int n = image.channelCount();
        rgb[0] = r >= 0 ? r : 0;
        rgb[1] = g >= 0 ? g : std::min(1, n - 1);
        rgb[2] = b >= 0 ? b : std::min(2, n - 1);
    }

    // Scale and offset: exposure, or the min..max of the shown channels.
    float scale = std::exp2(o.exposure), offset = 0.0f;
    if (o.normalize && mode != PreviewMode::FalseColor && mode != PreviewMode::Normal) {
        float lo = INFINITY, hi = -INFINITY;
        const int count = mode == PreviewMode::Rgb ? 3 : 1;
        for (int k = 0; k < count; ++k) {
            const float* p = image.channel(rgb[k]);
            for (size_t i = 0; i < image.pixelCount(); ++i)
                if (std::isfinite(p[i])) {
                    lo = std::min(lo, p[i]);
                    hi = std::max(hi, p[i]);
                }
        }
        if (hi > lo) {
            scale *= 1.0f / (hi - lo);
            offset = -lo;
        } else if (std::isfinite(lo)) {
            offset = -lo + 0.5f;  // a constant image shows as mid grey
        }
    }

    QImage out(ow, oh, QImage::Format_RGB32);
    for (int y = 0; y < oh; ++y) {
        const int sy = int((long long)y * h / oh);
        auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < ow; ++x) {
            const int sx = int((long long)x * w / ow);
            switch (mode) {
                case PreviewMode::FalseColor:
                    line[x] = falseColor(std::llround(image.at(sx, sy, chosen)));
                    break;
                case PreviewMode::Normal: {
                    auto n = [&](int k) {
                        return uchar(std::clamp(image.at(sx, sy, rgb[k]) * 0.5f + 0.5f, 0.0f, 1.0f) *
                                     255.0f + 0.5f);
                    };
                    line[x] = qRgb(n(0), n(1), n(2));
                    break;
                }
                case PreviewMode::Rgb:
                    line[x] = qRgb(toByte((image.at(sx, sy, rgb[0]) + offset) * scale),
                                   toByte((image.at(sx, sy, rgb[1]) + offset) * scale),
                                   toByte((image.at(sx, sy, rgb[2]) + offset) * scale));
                    break;
                default: {
                    const uchar v = toByte((image.at(sx, sy, chosen) + offset) * scale);
                    line[x] = qRgb(v, v, v);
                }
            }
        }
    }
    return out;
}

QImage previewSites(const SiteSet& sites, int size) {
    QImage out(size, size, QImage::Format_RGB32);
    out.fill(QColor(24, 24, 28));
    QPainter p(&out);
    p.setRenderHint(QPainter::Antialiasing);
    const qreal pen = std::max(1.0, size / 256.0);
    for (const auto& site : sites.sites()) {
        if (site.vertices.empty()) continue;
        QPainterPath path;
        path.moveTo(site.vertices[0].x * size, site.vertices[0].y * size);
        for (size_t i = 1; i < site.vertices.size(); ++i)
            path.lineTo(site.vertices[i].x * size, site.vertices[i].y * size);
        // Vertices are stored unwrapped: draw the 3×3 copies so border crossings show.
        const glm::vec2 first = site.vertices[0];
        const QColor colour = QColor::fromRgb(falseColor(site.id));
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const qreal ox = (dx - std::floor(first.x)) * size;
                const qreal oy = (dy - std::floor(first.y)) * size;
                p.save();
                p.translate(ox, oy);
                if (site.vertices.size() == 1) {
                    p.setPen(Qt::NoPen);
                    p.setBrush(colour);
                    p.drawEllipse(path.currentPosition(), pen * 1.5, pen * 1.5);
                } else {
                    p.setPen(QPen(colour, pen, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
                    p.setBrush(Qt::NoBrush);
                    p.drawPath(path);
                }
                p.restore();
            }
    }
    return out;
}

QImage previewCoords(const CoordMap& map, int maxSize) {
    const int w = map.width(), h = map.height();
    if (w <= 0 || h <= 0) return {};
    int ow = w, oh = h;
    if (maxSize > 0 && std::max(w, h) > maxSize) {
        const double s = double(maxSize) / std::max(w, h);
        ow = std::max(1, int(w * s));
        oh = std::max(1, int(h * s));
    }
    const float su = map.sourceWidth() > 0 ? 1.0f / map.sourceWidth() : 1.0f;
    const float sv = map.sourceHeight() > 0 ? 1.0f / map.sourceHeight() : 1.0f;
    QImage out(ow, oh, QImage::Format_RGB32);
    for (int y = 0; y < oh; ++y) {
        const int sy = int((long long)y * h / oh);
        auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < ow; ++x) {
            const int sx = int((long long)x * w / ow);
            auto byte = [](float v) { return uchar(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
            line[x] = qRgb(byte(map.u(sx, sy) * su), byte(map.v(sx, sy) * sv),
                           uchar((map.material(sx, sy) * 64) & 0xFF));
        }
    }
    return out;
}

QImage previewData(const DataPtr& data, const PreviewOptions& options) {
    if (auto img = dataAs<Image>(data)) return previewImage(*img, options);
    if (auto sites = dataAs<SiteSet>(data))
        return previewSites(*sites, options.maxSize > 0 ? options.maxSize : 512);
    if (auto coords = dataAs<CoordMap>(data)) return previewCoords(*coords, options.maxSize);
    // A BTF shows its frontal-light, frontal-view image (linear RGB, as btf.source's preview);
    // the 3D view shows it under any light.
    if (auto btf = dataAs<Btf>(data)) return previewImage(btfFrontalImage(*btf), options);
    return {};
}

QImage thumbnailOf(const DataPtr& data, int size) {
    PreviewOptions o;
    o.maxSize = size;
    o.normalize = true;
    return previewData(data, o);
}

QString describeData(const DataPtr& data) {
    if (!data) return QObject::tr("no value");
    if (auto img = dataAs<Image>(data)) {
        QStringList names;
        for (const auto& n : img->channelNames()) names << QString::fromStdString(n);
        return QObject::tr("%1×%2 · %3 channel(s) (%4)")
            .arg(img->width())
            .arg(img->height())
            .arg(img->channelCount())
            .arg(names.join(", "));
    }
    if (auto sites = dataAs<SiteSet>(data)) return QObject::tr("%1 sites").arg(sites->size());
    if (auto c = dataAs<CoordMap>(data))
        return QObject::tr("coordinate map %1×%2 into %3×%4")
            .arg(c->width())
            .arg(c->height())
            .arg(c->sourceWidth())
            .arg(c->sourceHeight());
    if (auto btf = dataAs<Btf>(data))
        return QObject::tr("BTF %1×%2, %3 lights × %4 views")
            .arg(btf->width())
            .arg(btf->height())
            .arg(btf->lights().directions.size())
            .arg(btf->views().directions.size());
    return QObject::tr("%1 (%2 KiB)")
        .arg(QString::fromUtf8(portTypeName(data->portType()).data()))
        .arg(data->memoryBytes() / 1024);
}

}  // namespace mg
