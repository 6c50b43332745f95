#pragma once
// SVG export of a SiteSet (and optionally its cracks) for illustrators and vector tools.
// The drawing is one tile, sizePx × sizePx, with (u, v) ∈ [0,1)² mapped to (u·size, v·size)
// (v points down, as in the textures). Every site is exactly one <polyline id="site-ID">
// (a point site is a zero-length polyline with round caps, which renders as a dot); the parts
// of a site that cross the tile border are drawn again by <use> copies shifted by ±1 tile,
// clipped to the tile. Crack lines, when a cell-id map is given, are one <path class="cracks">
// that follows the texel edges between texels of different id (including across the wrap).
#include <string>

#include "graph/image.h"
#include "graph/site_set.h"

namespace mg {

// Throws mg::Error when sizePx < 1 or cellIds is given but empty.
std::string siteSetToSvg(const SiteSet& sites, int sizePx, const Image* cellIds = nullptr);

// Atomic write of siteSetToSvg; throws mg::Error naming the file on failure.
void writeSiteSetSvg(const SiteSet& sites, const std::string& path, int sizePx,
                     const Image* cellIds = nullptr);

// The SVG written next to a site JSON file: same path with the extension replaced by ".svg".
std::string siteSvgPathFor(const std::string& jsonPath);

}  // namespace mg
