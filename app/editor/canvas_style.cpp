#include "canvas_style.h"

#include <cstdint>

namespace mg {

QColor portColor(PortType type) {
    switch (type) {
        case PortType::Image: return QColor(120, 200, 120);
        case PortType::SiteSet: return QColor(240, 165, 50);
        case PortType::CoordMap: return QColor(80, 165, 230);
        case PortType::Btf: return QColor(210, 100, 210);
        case PortType::BtfDatabase: return QColor(230, 85, 85);
    }
    return Qt::gray;
}

QColor categoryColor(const QString& category) {
    // FNV-1a: stable across runs (qHash is seeded per process).
    uint32_t h = 2166136261u;
    for (const QChar c : category) h = (h ^ c.unicode()) * 16777619u;
    return QColor::fromHsv(int(h % 360), 70, 95);
}

}  // namespace mg
