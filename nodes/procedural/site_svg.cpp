#include "nodes/procedural/site_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/common.hpp>

#include "graph/atomic_file.h"
#include "graph/error.h"

namespace mg {

namespace {

void appendNumber(std::string& out, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    // Trim trailing zeros: smaller files, same geometry.
    std::string s(buf);
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    out += s;
}

void appendPoint(std::string& out, double x, double y) {
    appendNumber(out, x);
    out += ',';
    appendNumber(out, y);
}

// Crack segments from a cell-id map, in texel units: vertical edges between horizontal
// neighbours and horizontal edges between vertical ones; runs along one line are merged.
std::string crackPath(const Image& ids, double scaleX, double scaleY) {
    const int w = ids.width(), h = ids.height();
    std::string d;
    auto segment = [&](double x0, double y0, double x1, double y1) {
        d += 'M';
        appendPoint(d, x0 * scaleX, y0 * scaleY);
        d += 'L';
        appendPoint(d, x1 * scaleX, y1 * scaleY);
    };
    // Vertical edges at x = 1..w (x = w is the wrap edge between column w−1 and 0; it is also
    // drawn at x = 0 so the tile shows both of its borders).
    for (int x = 1; x <= w; ++x) {
        int runStart = -1;
        for (int y = 0; y <= h; ++y) {
            const bool edge = y < h && ids.at(x - 1, y) != ids.atWrapped(x, y);
            if (edge && runStart < 0) runStart = y;
            if (!edge && runStart >= 0) {
                segment(x, runStart, x, y);
                if (x == w) segment(0, runStart, 0, y);
                runStart = -1;
            }
        }
    }
    for (int y = 1; y <= h; ++y) {
        int runStart = -1;
        for (int x = 0; x <= w; ++x) {
            const bool edge = x < w && ids.at(x, y - 1) != ids.atWrapped(x, y);
            if (edge && runStart < 0) runStart = x;
            if (!edge && runStart >= 0) {
                segment(runStart, y, x, y);
                if (y == h) segment(runStart, 0, x, 0);
                runStart = -1;
            }
        }
    }
    return d;
}

}  // namespace

std::string siteSetToSvg(const SiteSet& sites, int sizePx, const Image* cellIds) {
    if (sizePx < 1) throw Error("site SVG: size must be >= 1 pixel, got " + std::to_string(sizePx));
    if (cellIds && cellIds->empty()) throw Error("site SVG: the cell-id map is empty");
    const double s = double(sizePx);
    const std::string size = std::to_string(sizePx);
    std::string out;
    out.reserve(sites.size() * 120 + 1024);
    out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    out +=
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
        "version=\"1.1\" width=\"" +
        size + "\" height=\"" + size + "\" viewBox=\"0 0 " + size + " " + size + "\">\n";
    out += "<defs><clipPath id=\"tile\"><rect x=\"0\" y=\"0\" width=\"" + size + "\" height=\"" +
           size + "\"/></clipPath></defs>\n";
    out +=
        "<rect x=\"0\" y=\"0\" width=\"" + size + "\" height=\"" + size + "\" fill=\"white\"/>\n";
    if (cellIds) {
        out +=
            "<path class=\"cracks\" fill=\"none\" stroke=\"#8a6a4a\" stroke-width=\"1\" "
            "clip-path=\"url(#tile)\" d=\"";
        out += crackPath(*cellIds, s / cellIds->width(), s / cellIds->height());
        out += "\"/>\n";
    }
    const double stroke = std::max(1.0, s / 512.0);
    out += "<g class=\"sites\" fill=\"none\" stroke=\"#202020\" stroke-width=\"";
    appendNumber(out, stroke);
    out += "\" stroke-linecap=\"round\" stroke-linejoin=\"round\" clip-path=\"url(#tile)\">\n";
    std::string copies;
    for (const Site& site : sites.sites()) {
        if (site.vertices.empty()) continue;
        const std::string id = "site-" + std::to_string(site.id);
        out += "<polyline id=\"" + id + "\" points=\"";
        glm::vec2 lo = site.vertices[0], hi = site.vertices[0];
        for (size_t k = 0; k < site.vertices.size(); ++k) {
            const glm::vec2 v = site.vertices[k];
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
            if (k) out += ' ';
            appendPoint(out, v.x * s, v.y * s);
        }
        if (site.vertices.size() == 1) {  // a dot: zero-length polyline
            out += ' ';
            appendPoint(out, site.vertices[0].x * s, site.vertices[0].y * s);
        }
        out += "\"/>\n";
        // Copies one tile away wherever the (unwrapped) polyline leaves the tile.
        const float margin = float(stroke / s);
        for (int ty = -1; ty <= 1; ++ty)
            for (int tx = -1; tx <= 1; ++tx) {
                if (tx == 0 && ty == 0) continue;
                const bool hitsX = hi.x + tx + margin >= 0.0f && lo.x + tx - margin <= 1.0f;
                const bool hitsY = hi.y + ty + margin >= 0.0f && lo.y + ty - margin <= 1.0f;
                if (!hitsX || !hitsY) continue;
                copies +=
                    "<use xlink:href=\"#" + id + "\" href=\"#" + id + "\" transform=\"translate(";
                appendPoint(copies, tx * s, ty * s);
                copies += ")\"/>\n";
            }
    }
    out += copies;
    out += "</g>\n</svg>\n";
    return out;
}

void writeSiteSetSvg(const SiteSet& sites, const std::string& path, int sizePx,
                     const Image* cellIds) {
    writeFileAtomic(path, siteSetToSvg(sites, sizePx, cellIds));
}

std::string siteSvgPathFor(const std::string& jsonPath) {
    return std::filesystem::path(jsonPath).replace_extension(".svg").string();
}

}  // namespace mg
