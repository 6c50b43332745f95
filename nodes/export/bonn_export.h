#pragma once
// Export of any BTF (a synthesized view included) as a Bonn-style image set (DESIGN §6): one
// image per (light, view) pair, named "tl%03d pl%03d tv%03d pv%03d.<ext>" with the angles in
// integer degrees (θ from the normal, φ the azimuth from +x towards +y of the tangent frame),
// in one folder per view "tv%03d_pv%03d/". nodes/btf/import_image_set.h reads it back.
//
// Encodings: Srgb8 / Srgb16 — PNG with the sRGB transfer curve (what Bonn's JPEG/PNG sets and
// the importer assume), values clamped to [0, 1]; LinearExr — half-float EXR, linear Rec.709,
// unclamped (HDR values such as specular peaks survive).
#include <filesystem>
#include <string>

#include "graph/btf.h"
#include "graph/cancel.h"

namespace mg {

enum class BonnEncoding { Srgb8, Srgb16, LinearExr };
BonnEncoding bonnEncodingFromName(const std::string& name);  // "srgb8", "srgb16", "exr"

struct BonnExportResult {
    int images = 0;
    size_t clippedValues = 0;  // PNG: values outside [0, 1] that were clamped
};

// The file name of one pair (angles rounded to integer degrees), e.g. "tl015 pl060 tv030 pv000".
std::string bonnImageStem(const glm::vec3& light, const glm::vec3& view);
std::string bonnViewFolder(const glm::vec3& view);  // "tv030_pv000"

// Writes the set into `dir`, which must not exist or be empty. Everything is written into a
// temporary sibling folder renamed to `dir` at the end, so a failure or cancel leaves nothing.
// Throws mg::Error when two directions round to the same angles or a file cannot be written.
BonnExportResult exportBonnImageSet(const Btf& btf, const std::filesystem::path& dir,
                                    BonnEncoding encoding, const CancelToken* cancel = nullptr,
                                    const ProgressFn& progress = {});

}  // namespace mg
