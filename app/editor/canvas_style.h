#pragma once
// Colours and sizes of the canvas, in one place.
#include <QColor>
#include <QString>

#include "graph/data.h"

namespace mg {

QColor portColor(PortType type);
// A stable, muted header colour per node category, so families read at a glance.
QColor categoryColor(const QString& category);

namespace canvas {
inline constexpr double kNodeWidth = 176.0;
inline constexpr double kHeaderHeight = 26.0;
inline constexpr double kPortRow = 20.0;
inline constexpr double kPortRadius = 5.5;
inline constexpr double kPortHitRadius = 10.0;
inline constexpr double kThumbnailSize = 96.0;
// Below this zoom, nodes draw as plain boxes (500 nodes stay smooth).
inline constexpr double kDetailZoom = 0.45;
}  // namespace canvas

}  // namespace mg
