#pragma once
// Rendered previews of any BTF (loaded, acquired, a synthesized view, a database blend): the
// spatial image for one distant point light and one view direction, and contact sheets that
// tile a small set of such renders into one image.
//
// A BTF value is radiance under unit irradiance with the light's cosine included (acquire.h),
// so a render under a light of irradiance E is E · value: pixel = intensity · 2^exposure ·
// btf(x, y, wi, wo), interpolated between the sampled directions exactly as BtfInterpolator does
// (3 light × 3 view barycentric weights on the triangulated hemisphere). The weights depend only
// on the two directions, so they are located once per render, not once per texel.
#include <glm/vec3.hpp>
#include <vector>

#include "graph/btf.h"
#include "graph/cancel.h"
#include "graph/image.h"

namespace mg {

class BtfInterpolator;

// One light/view pair, as angles in degrees: θ from the surface normal (0–90), φ the azimuth
// from +u towards +v.
struct BtfRenderDirections {
    float lightTheta = 30.0f, lightPhi = 0.0f;
    float viewTheta = 0.0f, viewPhi = 0.0f;
    glm::vec3 light() const;
    glm::vec3 view() const;
};

struct BtfRenderSettings {
    // Irradiance of the light in units of the BTF's unit irradiance. π renders a white
    // Lambertian surface facing the light as 1 (the BTF stores ρ/π · cos θ).
    float intensity = 3.14159265f;
    float exposure = 0.0f;  // photographic stops: × 2^exposure
    float scale() const;    // intensity · 2^exposure
};

// RGB image ("R", "G", "B", the BTF's size) for one light/view pair. Throws mg::Error for a
// θ outside [0, 90] or a non-finite setting; Cancelled when cancelled. Row-parallel,
// bit-identical for any thread count and equal to scale × BtfInterpolator::sample per texel.
Image renderBtf(const Btf& btf, const BtfRenderDirections& directions,
                const BtfRenderSettings& settings = {}, const CancelToken* cancel = nullptr);
// The same with an interpolator built by the caller (reused across the cells of a sheet).
Image renderBtf(const BtfInterpolator& interp, const Btf& btf,
                const BtfRenderDirections& directions, const BtfRenderSettings& settings,
                const CancelToken* cancel = nullptr);

enum class BtfContactSheet {
    ViewElevations,  // 4 × 1: view θ = 0, 30, 45, 60° at the given view φ; the given light
    LightAzimuths,  // 3 × 2: light φ = given + 0, 60, …, 300° at the given light θ; given view
};

struct ContactSheetLayout {
    int columns = 1, rows = 1;
    std::vector<BtfRenderDirections> cells;  // row-major, columns × rows
};

// The cells of a sheet mode around the base directions.
ContactSheetLayout contactSheetLayout(BtfContactSheet mode, const BtfRenderDirections& base);

// Cell (column c, row r) of a W×H render sits at x = c·(W + separator), y = r·(H + separator);
// the sheet is columns·W + (columns − 1)·separator wide (same for rows) and separator pixels
// hold `separatorValue` in every channel.
Image renderBtfContactSheet(const Btf& btf, const ContactSheetLayout& layout,
                            const BtfRenderSettings& settings = {}, int separator = 2,
                            float separatorValue = 1.0f, const CancelToken* cancel = nullptr,
                            const ProgressFn& progress = {});

}  // namespace mg
