#include "nodes/btf/import_image_set.h"

#include <cstddef>
#include <cstdio>
// jpeglib.h needs size_t and FILE declared first
#include <jpeglib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/io/image_file.h"

namespace mg {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool isImageExtension(const std::string& ext) {
    static const std::set<std::string> known = {".jpg", ".jpeg", ".png", ".exr", ".hdr", ".pic"};
    return known.count(lower(ext)) > 0;
}

// Angle tokens "tl015", "pl 60", "tv_30.5" in a name; false if a key repeats with another value.
bool angleTokens(const std::string& name, std::map<std::string, double>& out) {
    static const std::regex token("(tl|pl|tv|pv)[ _-]?([0-9]+(?:\\.[0-9]+)?)", std::regex::icase);
    for (auto it = std::sregex_iterator(name.begin(), name.end(), token);
         it != std::sregex_iterator(); ++it) {
        // a key glued to a preceding letter ("styl015") is part of a word, not a token
        const auto at = size_t(it->position(0));
        if (at > 0 && std::isalpha(static_cast<unsigned char>(name[at - 1]))) continue;
        std::string key = lower((*it)[1].str());
        double value = std::stod((*it)[2].str());
        auto [pos, inserted] = out.emplace(key, value);
        if (!inserted && pos->second != value) return false;
    }
    return true;
}

std::string degreesText(double d) {
    char buf[32];
    if (d == std::floor(d))
        std::snprintf(buf, sizeof buf, "%03d", int(d));
    else
        std::snprintf(buf, sizeof buf, "%g", d);
    return buf;
}

std::string angleText(const glm::dvec2& a) {
    std::ostringstream s;
    s << "θ " << a.x << "°, φ " << a.y << "°";
    return s.str();
}

std::string expectedName(ImageSetNaming naming, const glm::dvec2& light, const glm::dvec2& view,
                         const std::string& ext) {
    const char* sep = naming == ImageSetNaming::Utia ? "_" : " ";
    return "tl" + degreesText(light.x) + sep + "pl" + degreesText(light.y) + sep + "tv" +
           degreesText(view.x) + sep + "pv" + degreesText(view.y) + ext;
}

bool lessAngles(const glm::dvec2& a, const glm::dvec2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

// --- JPEG -----------------------------------------------------------------------------------

struct JpegErrorManager {
    jpeg_error_mgr base;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};

void jpegErrorExit(j_common_ptr cinfo) {
    auto* err = reinterpret_cast<JpegErrorManager*>(cinfo->err);
    (*cinfo->err->format_message)(cinfo, err->message);
    std::longjmp(err->jump, 1);
}

void jpegSilence(j_common_ptr, int) {}

// Decodes into `pixels` (interleaved RGB8); returns false with `message` set on failure.
// Only trivially destructible objects live between setjmp and longjmp.
bool decodeJpeg(const std::string& bytes, std::vector<unsigned char>& pixels, int& width,
                int& height, char* message) {
    jpeg_decompress_struct cinfo;
    JpegErrorManager err;
    cinfo.err = jpeg_std_error(&err.base);
    err.base.error_exit = jpegErrorExit;
    err.base.emit_message = jpegSilence;
    err.message[0] = '\0';
    if (setjmp(err.jump)) {
        std::strncpy(message, err.message, JMSG_LENGTH_MAX);
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
                 static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&cinfo, TRUE);
    if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
        std::strncpy(message, "CMYK JPEGs are not supported", JMSG_LENGTH_MAX);
        jpeg_destroy_decompress(&cinfo);
        return false;
    }
    cinfo.out_color_space = JCS_RGB;
    jpeg_start_decompress(&cinfo);
    width = int(cinfo.output_width);
    height = int(cinfo.output_height);
    pixels.resize(size_t(width) * height * 3);
    while (cinfo.output_scanline < cinfo.output_height) {
        JSAMPROW row = pixels.data() + size_t(cinfo.output_scanline) * width * 3;
        jpeg_read_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_decompress(&cinfo);
    jpeg_destroy_decompress(&cinfo);
    return true;
}

// --- Radiance HDR ---------------------------------------------------------------------------

struct HdrCursor {
    const std::string& path;
    const unsigned char* p;
    size_t size, at = 0;
    [[noreturn]] void fail(const std::string& what) const {
        throw Error("Radiance HDR '" + path + "': " + what);
    }
    unsigned char byte(const char* what) {
        if (at >= size) fail(std::string("truncated in ") + what);
        return p[at++];
    }
    std::string line() {
        std::string s;
        while (at < size && p[at] != '\n') s += char(p[at++]);
        if (at >= size) fail("truncated header");
        ++at;
        return s;
    }
};

void readHdrScanline(HdrCursor& in, int width, unsigned char* rgbe, int y) {
    const std::string where = "scanline " + std::to_string(y);
    if (width >= 8 && width < 0x8000 && in.at + 4 <= in.size && in.p[in.at] == 2 &&
        in.p[in.at + 1] == 2 && !(in.p[in.at + 2] & 0x80)) {
        // New-style RLE: four separately run-length coded component planes.
        int w = (in.p[in.at + 2] << 8) | in.p[in.at + 3];
        if (w != width)
            in.fail(where + " width " + std::to_string(w) + " ≠ " + std::to_string(width));
        in.at += 4;
        for (int c = 0; c < 4; ++c) {
            for (int x = 0; x < width;) {
                int count = in.byte(where.c_str());
                if (count > 128) {
                    count -= 128;
                    if (x + count > width) in.fail(where + " run overflows the line");
                    unsigned char v = in.byte(where.c_str());
                    for (int i = 0; i < count; ++i) rgbe[(x++) * 4 + c] = v;
                } else {
                    if (count == 0 || x + count > width) in.fail(where + " bad run length");
                    for (int i = 0; i < count; ++i) rgbe[(x++) * 4 + c] = in.byte(where.c_str());
                }
            }
        }
        return;
    }
    // Flat pixels, with old-style runs (1,1,1,n repeats the previous pixel n << shift times).
    int shift = 0;
    for (int x = 0; x < width;) {
        unsigned char px[4];
        for (auto& b : px) b = in.byte(where.c_str());
        if (px[0] == 1 && px[1] == 1 && px[2] == 1) {
            if (x == 0) in.fail(where + " starts with a repeat");
            long count = long(px[3]) << shift;
            if (x + count > width) in.fail(where + " run overflows the line");
            for (long i = 0; i < count; ++i, ++x) std::memcpy(rgbe + x * 4, rgbe + (x - 1) * 4, 4);
            shift += 8;
            if (shift > 16) in.fail(where + " bad run length");
        } else {
            std::memcpy(rgbe + x * 4, px, 4);
            ++x;
            shift = 0;
        }
    }
}

}  // namespace

// --- public: decoders -----------------------------------------------------------------------

Image readJpegFile(const std::string& path) {
    std::string bytes = readFile(path);
    std::vector<unsigned char> pixels;
    int w = 0, h = 0;
    char message[JMSG_LENGTH_MAX] = {};
    if (!decodeJpeg(bytes, pixels, w, h, message))
        throw Error("JPEG file '" + path + "': " + message);
    if (w <= 0 || h <= 0) throw Error("JPEG file '" + path + "': empty image");
    Image img(w, h, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c) {
        float* dst = img.channel(c);
        for (size_t i = 0, n = img.pixelCount(); i < n; ++i) dst[i] = pixels[i * 3 + c] / 255.0f;
    }
    return img;
}

Image readRadianceHdr(const std::string& path) {
    std::string bytes = readFile(path);
    HdrCursor in{path, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()};
    std::string first = in.line();
    if (first.rfind("#?", 0) != 0) in.fail("not a Radiance file (no '#?' signature)");
    bool xyz = false;
    double exposure = 1.0;
    for (;;) {
        std::string l = in.line();
        if (!l.empty() && l.back() == '\r') l.pop_back();
        if (l.empty()) break;
        if (l.rfind("FORMAT=", 0) == 0) {
            std::string f = l.substr(7);
            if (f == "32-bit_rle_xyze")
                xyz = true;
            else if (f != "32-bit_rle_rgbe")
                in.fail("unsupported FORMAT '" + f + "'");
        } else if (l.rfind("EXPOSURE=", 0) == 0) {
            double e = std::atof(l.c_str() + 9);
            if (!(e > 0)) in.fail("bad EXPOSURE '" + l + "'");
            exposure *= e;
        }
    }
    std::string res = in.line();
    char ya[3] = {}, xa[3] = {};
    int h = 0, w = 0;
    if (std::sscanf(res.c_str(), "%2s %d %2s %d", ya, &h, xa, &w) != 4 || std::string(xa) != "+X" ||
        (std::string(ya) != "-Y" && std::string(ya) != "+Y"))
        in.fail("unsupported resolution line '" + res + "' (expected '-Y H +X W' or '+Y H +X W')");
    if (w <= 0 || h <= 0 || w > 65535 || h > 65535)
        in.fail("implausible size " + std::to_string(w) + " x " + std::to_string(h));
    const bool bottomUp = std::string(ya) == "+Y";
    Image img(
        w, h,
        xyz ? std::vector<std::string>{"X", "Y", "Z"} : std::vector<std::string>{"R", "G", "B"});
    std::vector<unsigned char> rgbe(size_t(w) * 4);
    for (int line = 0; line < h; ++line) {
        readHdrScanline(in, w, rgbe.data(), line);
        const int y = bottomUp ? h - 1 - line : line;
        for (int x = 0; x < w; ++x) {
            const unsigned char* px = rgbe.data() + x * 4;
            float scale = px[3] ? float(std::ldexp(1.0, int(px[3]) - 136) / exposure) : 0.0f;
            for (int c = 0; c < 3; ++c)
                img.at(x, y, c) = px[3] ? (float(px[c]) + 0.5f) * scale : 0.0f;
        }
    }
    return img;
}

void xyzToLinearSrgbInPlace(Image& image) {
    if (image.channelCount() < 3) throw Error("XYZ → sRGB needs three channels");
    // IEC 61966-2-1 (sRGB, D65 white) inverse matrix.
    constexpr float m[3][3] = {{3.2404542f, -1.5371385f, -0.4985314f},
                               {-0.9692660f, 1.8760108f, 0.0415560f},
                               {0.0556434f, -0.2040259f, 1.0572252f}};
    float* X = image.channel(0);
    float* Y = image.channel(1);
    float* Z = image.channel(2);
    for (size_t i = 0, n = image.pixelCount(); i < n; ++i) {
        float x = X[i], y = Y[i], z = Z[i];
        X[i] = m[0][0] * x + m[0][1] * y + m[0][2] * z;
        Y[i] = m[1][0] * x + m[1][1] * y + m[1][2] * z;
        Z[i] = m[2][0] * x + m[2][1] * y + m[2][2] * z;
    }
    image.setChannelName(0, "R");
    image.setChannelName(1, "G");
    image.setChannelName(2, "B");
}

Image readMeasuredImage(const std::string& path, ExrColorSpace space, ImageSetNaming naming) {
    const std::string ext = lower(std::filesystem::path(path).extension().string());
    Image src;
    bool srgb = false, xyz = false;
    if (ext == ".jpg" || ext == ".jpeg") {
        src = readJpegFile(path);
        srgb = true;
    } else if (ext == ".png") {
        src = readImageFile(path);
        srgb = true;
    } else if (ext == ".hdr" || ext == ".pic") {
        src = readRadianceHdr(path);
        xyz = src.channelName(0) == "X";
    } else if (ext == ".exr") {
        src = readImageFile(path);
        const bool named =
            src.channelIndex("X") >= 0 && src.channelIndex("Y") >= 0 && src.channelIndex("Z") >= 0;
        xyz = space == ExrColorSpace::Xyz ||
              (space == ExrColorSpace::Auto && (named || naming == ImageSetNaming::Utia));
    } else {
        throw Error("image '" + path + "': unsupported extension (jpg, png, exr, hdr)");
    }
    // Pick the three colour channels (or one grey channel), in order.
    std::vector<int> pick;
    for (const auto& names :
         {std::vector<std::string>{"R", "G", "B"}, std::vector<std::string>{"X", "Y", "Z"}}) {
        std::vector<int> idx;
        for (const auto& n : names)
            if (int i = src.channelIndex(n); i >= 0) idx.push_back(i);
        if (idx.size() == 3) {
            pick = idx;
            break;
        }
    }
    if (pick.empty()) {
        int grey = src.channelIndex("Y") >= 0 ? src.channelIndex("Y") : -1;
        if (grey < 0 && src.channelCount() >= 1 && src.channelCount() <= 2 &&
            src.channelName(0) != "A")
            grey = 0;
        if (grey < 0) {
            std::string names;
            for (const auto& n : src.channelNames()) names += (names.empty() ? "" : ",") + n;
            throw Error("image '" + path + "' has channels [" + names +
                        "]; expected R,G,B or X,Y,Z or one grey channel");
        }
        pick = {grey, grey, grey};
        xyz = false;  // a grey image is taken as luminance = R = G = B
    }
    Image out(src.width(), src.height(), {"R", "G", "B"});
    for (int c = 0; c < 3; ++c)
        std::copy(src.channel(pick[c]), src.channel(pick[c]) + src.pixelCount(), out.channel(c));
    if (srgb) decodeSrgbInPlace(out);
    if (xyz) xyzToLinearSrgbInPlace(out);
    return out;
}

// --- public: layout -------------------------------------------------------------------------

bool parseImageSetName(const std::string& fileStem, const std::string& folderName,
                       ImageSetAngles& out) {
    std::map<std::string, double> tokens;
    if (!angleTokens(fileStem, tokens)) return false;
    if (!tokens.count("tv") || !tokens.count("pv")) {
        std::map<std::string, double> folder;
        if (!angleTokens(folderName, folder)) return false;
        for (const char* k : {"tv", "pv"})
            if (!tokens.count(k) && folder.count(k)) tokens[k] = folder[k];
    }
    for (const char* k : {"tl", "pl", "tv", "pv"})
        if (!tokens.count(k)) return false;
    out = {tokens["tl"], tokens["pl"], tokens["tv"], tokens["pv"]};
    return true;
}

ImageSetLayout scanImageSet(const std::filesystem::path& dir) {
    namespace fs = std::filesystem;
    const std::string where = "image set '" + dir.string() + "'";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(where + ": not a folder");
    std::vector<fs::path> candidates;
    auto list = [&](const fs::path& d) {
        std::vector<fs::path> entries;
        for (const auto& e : fs::directory_iterator(d, ec)) entries.push_back(e.path());
        if (ec) throw Error(where + ": cannot list '" + d.string() + "': " + ec.message());
        return entries;
    };
    for (const auto& p : list(dir)) {
        if (fs::is_directory(p, ec)) {
            for (const auto& q : list(p))
                if (fs::is_regular_file(q, ec) && isImageExtension(q.extension().string()))
                    candidates.push_back(q);
        } else if (fs::is_regular_file(p, ec) && isImageExtension(p.extension().string())) {
            candidates.push_back(p);
        }
    }
    std::sort(candidates.begin(), candidates.end());

    struct Entry {
        fs::path file;
        glm::dvec2 light, view;
    };
    std::vector<Entry> entries;
    std::set<std::string> exts;
    for (const auto& f : candidates) {
        ImageSetAngles a;
        std::string folder = f.parent_path() == dir ? "" : f.parent_path().filename().string();
        if (!parseImageSetName(f.stem().string(), folder, a)) continue;
        for (double t : {a.thetaLight, a.thetaView})
            if (t > 90.0) throw Error(where + ": '" + f.string() + "' has θ > 90°");
        entries.push_back({f,
                           {a.thetaLight, std::fmod(a.phiLight, 360.0)},
                           {a.thetaView, std::fmod(a.phiView, 360.0)}});
        exts.insert(lower(f.extension().string().substr(1)));
    }
    if (entries.empty())
        throw Error(where +
                    ": no image named like 'tl015 pl060 tv030 pv000.jpg' or "
                    "'tl015_pl060_tv030_pv000.png' (.jpg .png .exr .hdr) in it or its sub-folders");

    ImageSetLayout layout;
    layout.root = dir;
    const std::string stem = entries.front().file.stem().string();
    layout.naming = stem.find(' ') == std::string::npos && stem.find('_') != std::string::npos
                        ? ImageSetNaming::Utia
                        : ImageSetNaming::Bonn;
    for (const auto& e : exts) layout.extensions += (layout.extensions.empty() ? "" : ", ") + e;

    auto collect = [&](auto member) {
        std::vector<glm::dvec2> v;
        for (const auto& e : entries) v.push_back(e.*member);
        std::sort(v.begin(), v.end(), lessAngles);
        v.erase(std::unique(v.begin(), v.end()), v.end());
        return v;
    };
    layout.lightAngles = collect(&Entry::light);
    layout.viewAngles = collect(&Entry::view);
    const size_t nl = layout.lightAngles.size(), nv = layout.viewAngles.size();
    auto indexOf = [](const std::vector<glm::dvec2>& v, const glm::dvec2& a) {
        return size_t(std::lower_bound(v.begin(), v.end(), a, lessAngles) - v.begin());
    };
    layout.files.assign(nl * nv, {});
    for (const auto& e : entries) {
        size_t slot =
            indexOf(layout.viewAngles, e.view) * nl + indexOf(layout.lightAngles, e.light);
        if (!layout.files[slot].empty())
            throw Error(where + ": '" + layout.files[slot].string() + "' and '" + e.file.string() +
                        "' both hold light (" + angleText(e.light) + ") × view (" +
                        angleText(e.view) + ")");
        layout.files[slot] = e.file;
    }
    const std::string ext = entries.front().file.extension().string();
    for (size_t v = 0; v < nv; ++v)
        for (size_t l = 0; l < nl; ++l)
            if (layout.files[v * nl + l].empty())
                throw Error(
                    where + ": no image for light (" + angleText(layout.lightAngles[l]) +
                    ") × view (" + angleText(layout.viewAngles[v]) +
                    "); expected a file named like '" +
                    expectedName(layout.naming, layout.lightAngles[l], layout.viewAngles[v], ext) +
                    "' (found " + std::to_string(entries.size()) + " of " + std::to_string(nl) +
                    " lights × " + std::to_string(nv) + " views)");
    for (const auto& a : layout.lightAngles)
        layout.lights.directions.push_back(directionFromDegrees(a.x, a.y));
    for (const auto& a : layout.viewAngles)
        layout.views.directions.push_back(directionFromDegrees(a.x, a.y));
    try {
        validateSampling(layout.lights, "light directions");
        validateSampling(layout.views, "view directions");
    } catch (const Error& e) {
        throw Error(where + ": " + e.what());
    }
    return layout;
}

std::string describeImageSet(const ImageSetLayout& layout) {
    std::ostringstream s;
    s << "image-set (" << (layout.naming == ImageSetNaming::Utia ? "UTIA" : "Bonn") << " names, "
      << layout.extensions << ", " << layout.lightAngles.size() << " lights x "
      << layout.viewAngles.size() << " views)";
    return s.str();
}

// --- public: import -------------------------------------------------------------------------

std::shared_ptr<BtfData> importImageSet(const std::filesystem::path& dir,
                                        const ImageSetOptions& options) {
    return importImageSet(scanImageSet(dir), options);
}

std::shared_ptr<BtfData> importImageSet(const ImageSetLayout& layout,
                                        const ImageSetOptions& options) {
    const size_t nl = layout.lights.directions.size(), nv = layout.views.directions.size();
    const size_t count = layout.files.size();
    if (count == 0 || count != nl * nv) throw Error("image set layout is empty or inconsistent");
    auto read = [&](size_t i) {
        return readMeasuredImage(layout.files[i].string(), options.exrColorSpace, layout.naming);
    };
    // The first image fixes the size; the others are decoded in parallel into the BTF.
    Image first = read(0);
    const int w = first.width(), h = first.height();
    auto btf = std::make_shared<BtfData>(w, h, layout.lights, layout.views);
    std::atomic<size_t> done{0};
    auto store = [&](size_t i, const Image& img) {
        if (img.width() != w || img.height() != h)
            throw Error("image set '" + layout.root.string() + "': '" + layout.files[i].string() +
                        "' is " + std::to_string(img.width()) + " x " +
                        std::to_string(img.height()) + " but '" + layout.files[0].string() +
                        "' is " + std::to_string(w) + " x " + std::to_string(h));
        const int light = int(i % nl), view = int(i / nl);
        const float* r = img.channel(0);
        const float* g = img.channel(1);
        const float* b = img.channel(2);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                size_t p = size_t(y) * w + x;
                btf->set(x, y, light, view, {r[p], g[p], b[p]});
            }
        size_t n = ++done;
        if (options.progress) options.progress(float(n) / float(count));
    };
    store(0, first);
    first = Image();
    parallelFor(
        1, int64_t(count), 1,
        [&](int64_t a, int64_t e) {
            for (int64_t i = a; i < e; ++i) {
                if (options.cancel) options.cancel->checkCancelled();
                store(size_t(i), read(size_t(i)));
            }
        },
        options.cancel);
    return btf;
}

}  // namespace mg
