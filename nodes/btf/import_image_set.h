#pragma once
// Measured BTFs stored as one image per (light, view) pair — Bonn UBO2003 / ATRIUM and UTIA
// downloads. The angles are integer (or decimal) degrees in the file name:
//   Bonn  "tl015 pl060 tv030 pv000.jpg"   spaces, optional index prefix ("00012 tl015 …"),
//                                         optional one folder per view ("tv030_pv000/…")
//   UTIA  "tl000_pl000_tv000_pv000.png"   underscores (.png / .exr)
// θ (tl, tv) is the polar angle from the surface normal, φ (pl, pv) the azimuth measured from
// the tangent-frame +x axis towards +y (z up): d = (sinθ cosφ, sinθ sinφ, cosθ).
// Images: JPEG and PNG are sRGB-encoded (decoded to linear), Radiance .hdr and EXR are linear;
// UTIA EXRs hold CIE XYZ, converted to linear sRGB (D65). See docs/btf.md, "Measured BTF import".
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "graph/cancel.h"
#include "graph/image.h"
#include "nodes/btf/btf_data.h"

namespace mg {

// Angles (degrees) parsed from one file name (tv/pv may come from the parent folder's name).
struct ImageSetAngles {
    double thetaLight = 0, phiLight = 0, thetaView = 0, phiView = 0;
};

// Parses "tlXXX plXXX tvXXX pvXXX" tokens (separated by spaces, underscores, dashes or
// nothing; case-insensitive) from a file name stem; view tokens missing from the file name are
// taken from `folderName`. Returns false if the name holds no complete set.
bool parseImageSetName(const std::string& fileStem, const std::string& folderName,
                       ImageSetAngles& out);

enum class ImageSetNaming { Bonn, Utia };

// The layout of an image set, found from file names alone (no image is decoded).
struct ImageSetLayout {
    std::filesystem::path root;
    ImageSetNaming naming = ImageSetNaming::Bonn;
    std::vector<glm::dvec2> lightAngles, viewAngles;  // (θ, φ) degrees, sorted by θ then φ
    AngularSampling lights, views;
    // files[v * nLights + l]: the image for light l under view v.
    std::vector<std::filesystem::path> files;
    std::string extensions;  // e.g. "jpg" or "exr, png"
};

// Scans `dir` and its immediate sub-folders for image files (.jpg .jpeg .png .exr .hdr)
// named as above. Throws mg::Error naming the folder if there is none, if two files give the
// same pair, or if the light × view grid is incomplete (the error names a missing pair by its
// angles and the file name expected for it).
ImageSetLayout scanImageSet(const std::filesystem::path& dir);

// How an EXR's three channels are interpreted.
enum class ExrColorSpace {
    Auto,  // channels X,Y,Z → XYZ; R,G,B → linear sRGB, except UTIA-named sets (XYZ)
    LinearSrgb,
    Xyz,
};

struct ImageSetOptions {
    ExrColorSpace exrColorSpace = ExrColorSpace::Auto;
    const CancelToken* cancel = nullptr;
    ProgressFn progress;
};

// Decodes every image of the set (in parallel) into an in-memory half BTF. All images must
// have the same size (mg::Error naming the first one that differs).
std::shared_ptr<BtfData> importImageSet(const std::filesystem::path& dir,
                                        const ImageSetOptions& options = {});
std::shared_ptr<BtfData> importImageSet(const ImageSetLayout& layout,
                                        const ImageSetOptions& options = {});

// One line for `btf info`.
std::string describeImageSet(const ImageSetLayout& layout);

// --- image decoders (each throws mg::Error naming the file) ---------------------------------

// Baseline/progressive JPEG via libjpeg: channels R, G, B in [0,1], still sRGB-encoded.
Image readJpegFile(const std::string& path);
// Radiance RGBE (.hdr / .pic): "#?RADIANCE" header, FORMAT=32-bit_rle_rgbe or _xyze, optional
// EXPOSURE (divided out), resolution "-Y H +X W" or "+Y H +X W"; flat, old-style and
// new-style run-length scanlines. Channels R, G, B (or X, Y, Z for xyze), linear,
// value = (mantissa + 0.5) · 2^(exponent − 136) as in Radiance's colr_color.
Image readRadianceHdr(const std::string& path);
// CIE XYZ → linear sRGB (D65), in place on three channels (renamed R, G, B).
void xyzToLinearSrgbInPlace(Image& image);
// Any image of a set as linear RGB (channels R, G, B), by extension: grey is replicated,
// alpha dropped; JPEG/PNG sRGB-decoded; EXR (and xyze HDR) converted from XYZ as `space` says
// (Auto: by channel names, and XYZ for UTIA-named sets).
Image readMeasuredImage(const std::string& path, ExrColorSpace space = ExrColorSpace::Auto,
                        ImageSetNaming naming = ImageSetNaming::Bonn);

}  // namespace mg
