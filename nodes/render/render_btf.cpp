#include "nodes/render/render_btf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_data.h"

namespace mg {

namespace {

void checkAngle(float theta, float phi, const char* what) {
    if (!std::isfinite(theta) || theta < 0.0f || theta > 90.0f)
        throw Error(std::string("render.btf: ") + what + " θ must be in [0, 90] degrees, got " +
                    std::to_string(theta));
    if (!std::isfinite(phi))
        throw Error(std::string("render.btf: ") + what + " φ is not a finite number");
}

// The 9 (light, view) index pairs with non-zero weight and their products, in the order
// BtfInterpolator::sample accumulates them (view outer, light inner), so sums agree bit for bit.
struct PairWeights {
    int count = 0;
    int light[9], view[9];
    float weight[9];
};

PairWeights pairWeights(const BtfInterpolator& interp, const glm::vec3& wi, const glm::vec3& wo) {
    const DirectionWeights lw = interp.lightTriangulation().weights(wi);
    const DirectionWeights vw = interp.viewTriangulation().weights(wo);
    PairWeights p;
    for (int j = 0; j < 3; ++j) {
        if (vw.weight[j] == 0.0f) continue;
        for (int i = 0; i < 3; ++i) {
            if (lw.weight[i] == 0.0f) continue;
            p.light[p.count] = lw.index[i];
            p.view[p.count] = vw.index[j];
            p.weight[p.count] = lw.weight[i] * vw.weight[j];
            ++p.count;
        }
    }
    return p;
}

}  // namespace

glm::vec3 BtfRenderDirections::light() const {
    return directionFromDegrees(lightTheta, lightPhi);
}
glm::vec3 BtfRenderDirections::view() const {
    return directionFromDegrees(viewTheta, viewPhi);
}

float BtfRenderSettings::scale() const {
    return intensity * std::exp2(exposure);
}

Image renderBtf(const Btf& btf, const BtfRenderDirections& directions,
                const BtfRenderSettings& settings, const CancelToken* cancel) {
    const BtfInterpolator interp(btf);
    return renderBtf(interp, btf, directions, settings, cancel);
}

Image renderBtf(const BtfInterpolator& interp, const Btf& btf,
                const BtfRenderDirections& directions, const BtfRenderSettings& settings,
                const CancelToken* cancel) {
    checkAngle(directions.lightTheta, directions.lightPhi, "light");
    checkAngle(directions.viewTheta, directions.viewPhi, "view");
    const float scale = settings.scale();
    if (!std::isfinite(scale) || scale < 0.0f)
        throw Error("render.btf: intensity × 2^exposure must be a finite number ≥ 0");

    const PairWeights pw = pairWeights(interp, directions.light(), directions.view());
    return blendedBtfImage(btf, DirectionBlend{pw.count, pw.light, pw.view, pw.weight}, scale,
                           cancel);
}

ContactSheetLayout contactSheetLayout(BtfContactSheet mode, const BtfRenderDirections& base) {
    ContactSheetLayout layout;
    switch (mode) {
        case BtfContactSheet::ViewElevations:
            layout.columns = 4;
            layout.rows = 1;
            for (float theta : {0.0f, 30.0f, 45.0f, 60.0f}) {
                BtfRenderDirections d = base;
                d.viewTheta = theta;
                layout.cells.push_back(d);
            }
            break;
        case BtfContactSheet::LightAzimuths:
            layout.columns = 3;
            layout.rows = 2;
            for (int i = 0; i < 6; ++i) {
                BtfRenderDirections d = base;
                d.lightPhi = base.lightPhi + 60.0f * float(i);
                layout.cells.push_back(d);
            }
            break;
    }
    return layout;
}

Image renderBtfContactSheet(const Btf& btf, const ContactSheetLayout& layout,
                            const BtfRenderSettings& settings, int separator, float separatorValue,
                            const CancelToken* cancel, const ProgressFn& progress) {
    if (layout.columns < 1 || layout.rows < 1 ||
        layout.cells.size() != size_t(layout.columns) * size_t(layout.rows))
        throw Error("render.btf: contact sheet layout has " + std::to_string(layout.cells.size()) +
                    " cells for " + std::to_string(layout.columns) + "×" +
                    std::to_string(layout.rows));
    if (separator < 0) throw Error("render.btf: separator width must be ≥ 0");
    const int w = btf.width(), h = btf.height();
    const int sheetW = layout.columns * w + (layout.columns - 1) * separator;
    const int sheetH = layout.rows * h + (layout.rows - 1) * separator;
    Image sheet(sheetW, sheetH, {"R", "G", "B"}, separatorValue);

    const BtfInterpolator interp(btf);
    for (size_t i = 0; i < layout.cells.size(); ++i) {
        if (cancel) cancel->checkCancelled();
        const Image cell = renderBtf(interp, btf, layout.cells[i], settings, cancel);
        const int x0 = int(i % layout.columns) * (w + separator);
        const int y0 = int(i / layout.columns) * (h + separator);
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < h; ++y) {
                const float* src = cell.row(c, y);
                std::copy(src, src + w, sheet.row(c, y0 + y) + x0);
            }
        if (progress) progress(float(i + 1) / float(layout.cells.size()));
    }
    return sheet;
}

}  // namespace mg
