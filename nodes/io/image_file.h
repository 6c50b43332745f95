#pragma once
// Image files: OpenEXR (any number of named channels, half / float / uint pixels) and PNG
// (8 and 16 bit; gray, gray+alpha, RGB, RGBA). The format follows the file extension
// (.exr, .png; case-insensitive). Reading gives float values as stored (EXR) or normalised to
// [0,1] (PNG), with no colour conversion. Every failure is an mg::Error naming the file; writes
// are atomic (a failed write leaves the previous file as it was). See docs/formats.md.
#include <string>

#include "graph/image.h"

namespace mg {

enum class ImageFormat { Exr, Png };

struct ImageWriteOptions {
    // Auto: half for EXR, 16-bit for PNG. U8/U16 are PNG depths, Half/Float EXR ones; asking
    // for a depth the format cannot store is an error naming the file.
    enum class Depth { Auto, U8, U16, Half, Float };
    Depth depth = Depth::Auto;
    // Apply the sRGB transfer curve before quantising (PNG only: EXR files hold linear values).
    // Previews meant for viewers use it; data (heightfields, masks) stays linear.
    bool srgb = false;
};

// The format of `path` by its extension; throws mg::Error naming the file and the supported
// extensions when it has none of them.
ImageFormat imageFormatForPath(const std::string& path);

// Parses the `depth` choice of output nodes: "auto", "8", "16", "half", "float".
// Throws mg::Error for anything else.
ImageWriteOptions::Depth parseImageDepth(const std::string& text);

// Channels get their names from the file (EXR) or the convention gray → "Y", RGB → "R","G","B",
// alpha "A" (PNG). EXR channel order: the order MesoGraph wrote (kept in a header attribute),
// otherwise per layer R, G, B, A first, then the rest alphabetically.
Image readImageFile(const std::string& path);

// Writes 1–4 channels to PNG (1 gray, 2 gray+alpha, 3 RGB, 4 RGBA; values clamped to [0,1] and
// rounded to nearest) or any number of uniquely named channels to EXR (ZIP compressed).
void writeImageFile(const Image& image, const std::string& path,
                    const ImageWriteOptions& options = {});

// sRGB transfer function → linear, in place, on every channel except alpha ("A" or "*.A").
void decodeSrgbInPlace(Image& image);
// The inverse: linear to sRGB-encoded values, alpha channels untouched.
void encodeSrgbInPlace(Image& image);

}  // namespace mg
