// Bonn / UTIA image-set import: file-name parsing, layouts written here exactly as the
// downloads are laid out (Bonn: spaces, index prefix, one folder per view; UTIA: underscores),
// decoding of PNG (sRGB), JPEG (written with libjpeg here), Radiance HDR (RGBE, written here
// flat and run-length coded), EXR (XYZ → linear sRGB), and the errors for incomplete sets,
// duplicates, mismatched sizes and corrupt images.
#include <cstddef>
#include <cstdio>
// jpeglib.h needs size_t and FILE declared first
#include <Imath/half.h>
#include <jpeglib.h>

#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "expect_error.h"
#include "graph/atomic_file.h"
#include "graph/error.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/btf/import_image_set.h"
#include "nodes/io/image_file.h"

using namespace mg;
namespace fs = std::filesystem;

namespace {

float srgbToLinear(float s) {
    return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}
float asHalf(float v) {
    return float(Imath::half(v));
}

struct Pair {
    int tl, pl, tv, pv;
};
// 3 lights × 2 views, in the importer's sorted order (θ, then φ).
const std::vector<std::pair<int, int>> kLights = {{0, 0}, {15, 0}, {15, 180}};
const std::vector<std::pair<int, int>> kViews = {{0, 0}, {30, 90}};

// An 8-bit sRGB code for image (l, v), texel (x, y), channel c: distinct per image and texel.
int code(int l, int v, int x, int y, int c) {
    return (40 + 50 * l + 70 * v + 9 * x + 5 * y + 30 * c) % 256;
}

Image codesImage(int l, int v, int w, int h) {
    Image img(w, h, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) img.at(x, y, c) = code(l, v, x, y, c) / 255.0f;
    return img;
}

std::string deg(int d) {
    char b[8];
    std::snprintf(b, sizeof b, "%03d", d);
    return b;
}

// JPEG of constant-colour 8×8 blocks (so the DCT loses almost nothing), via libjpeg.
void writeJpeg(const std::string& path, int w, int h, const std::function<int(int, int, int)>& px,
               int quality = 100) {
    jpeg_compress_struct cinfo;
    jpeg_error_mgr jerr;
    cinfo.err = jpeg_std_error(&jerr);
    jpeg_create_compress(&cinfo);
    unsigned char* buf = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&cinfo, &buf, &size);
    cinfo.image_width = JDIMENSION(w);
    cinfo.image_height = JDIMENSION(h);
    cinfo.input_components = 3;
    cinfo.in_color_space = JCS_RGB;
    jpeg_set_defaults(&cinfo);
    jpeg_set_quality(&cinfo, quality, TRUE);
    // no chroma subsampling: every 8×8 block keeps its own colour
    for (int i = 0; i < cinfo.num_components; ++i)
        cinfo.comp_info[i].h_samp_factor = cinfo.comp_info[i].v_samp_factor = 1;
    jpeg_start_compress(&cinfo, TRUE);
    std::vector<unsigned char> row(size_t(w) * 3);
    while (cinfo.next_scanline < cinfo.image_height) {
        int y = int(cinfo.next_scanline);
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) row[x * 3 + c] = (unsigned char)px(x, y, c);
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&cinfo, &r, 1);
    }
    jpeg_finish_compress(&cinfo);
    writeFileAtomic(path, std::string(reinterpret_cast<char*>(buf), size));
    jpeg_destroy_compress(&cinfo);
    std::free(buf);
}

struct Rgbe {
    unsigned char r, g, b, e;
};
Rgbe rgbeAt(int x, int y) {
    return {(unsigned char)(100 + 10 * x), (unsigned char)(50 + 20 * y),
            (unsigned char)(7 * x + 3 * y), (unsigned char)(120 + (x + y) % 12)};
}
float rgbeValue(unsigned char m, unsigned char e) {
    return e ? (m + 0.5f) * std::ldexp(1.0f, int(e) - 136) : 0.0f;
}

// Radiance file: flat pixels or new-style RLE (with runs and literals), top-down or bottom-up.
std::string hdrBytes(int w, int h, bool rle, bool bottomUp, const std::function<Rgbe(int, int)>& px,
                     const std::string& extraHeader = "") {
    std::string out =
        "#?RADIANCE\n# written by a test\nFORMAT=32-bit_rle_rgbe\n" + extraHeader + "\n";
    out += std::string(bottomUp ? "+Y " : "-Y ") + std::to_string(h) + " +X " + std::to_string(w) +
           "\n";
    for (int line = 0; line < h; ++line) {
        int y = bottomUp ? h - 1 - line : line;
        if (!rle) {
            for (int x = 0; x < w; ++x) {
                Rgbe p = px(x, y);
                out += char(p.r), out += char(p.g), out += char(p.b), out += char(p.e);
            }
            continue;
        }
        out += char(2), out += char(2), out += char(w >> 8), out += char(w & 255);
        for (int c = 0; c < 4; ++c) {
            std::vector<unsigned char> v(w);
            for (int x = 0; x < w; ++x) {
                Rgbe p = px(x, y);
                v[x] = c == 0 ? p.r : c == 1 ? p.g : c == 2 ? p.b : p.e;
            }
            for (int x = 0; x < w;) {
                int run = 1;
                while (x + run < w && v[x + run] == v[x] && run < 127) ++run;
                if (run >= 3) {
                    out += char(128 + run), out += char(v[x]);
                    x += run;
                } else {
                    int n = std::min(w - x, 2);
                    out += char(n);
                    for (int i = 0; i < n; ++i) out += char(v[x + i]);
                    x += n;
                }
            }
        }
    }
    return out;
}

}  // namespace

class TestImportImageSet : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    std::string dir(const std::string& name) {
        std::string d = (tmp_.path() + "/").toStdString() + name;
        fs::remove_all(d);
        fs::create_directories(d);
        return d;
    }

    // UTIA layout: tlTTT_plPPP_tvTTT_pvPPP.png, 8-bit sRGB codes, optionally one pair missing.
    std::string writeUtiaPngSet(const std::string& name, int w, int h, int skip = -1) {
        std::string d = dir(name);
        ImageWriteOptions u8;
        u8.depth = ImageWriteOptions::Depth::U8;
        int i = 0;
        for (size_t v = 0; v < kViews.size(); ++v)
            for (size_t l = 0; l < kLights.size(); ++l, ++i) {
                if (i == skip) continue;
                std::string f = d + "/tl" + deg(kLights[l].first) + "_pl" + deg(kLights[l].second) +
                                "_tv" + deg(kViews[v].first) + "_pv" + deg(kViews[v].second) +
                                ".png";
                writeImageFile(codesImage(int(l), int(v), w, h), f, u8);
            }
        return d;
    }

private slots:
    void parseNames() {
        ImageSetAngles a;
        QVERIFY(parseImageSetName("00012 tl015 pl060 tv030 pv000", "", a));
        QCOMPARE(a.thetaLight, 15.0);
        QCOMPARE(a.phiLight, 60.0);
        QCOMPARE(a.thetaView, 30.0);
        QCOMPARE(a.phiView, 0.0);
        QVERIFY(parseImageSetName("tl075_pl345_tv060_pv270", "", a));
        QCOMPARE(a.phiLight, 345.0);
        QCOMPARE(a.phiView, 270.0);
        QVERIFY(parseImageSetName("TL15PL7.5TV30PV0", "", a));
        QCOMPARE(a.phiLight, 7.5);
        QVERIFY(parseImageSetName("00003 tl015 pl060", "tv045_pv120", a));
        QCOMPARE(a.thetaView, 45.0);
        QCOMPARE(a.phiView, 120.0);
        // the file name wins over the folder
        QVERIFY(parseImageSetName("tl015 pl060 tv030 pv000", "tv045_pv120", a));
        QCOMPARE(a.thetaView, 30.0);
        QVERIFY(!parseImageSetName("tl015 pl060", "", a));
        QVERIFY(!parseImageSetName("preview", "", a));
        QVERIFY(!parseImageSetName("tl015 pl060 tv030 pv000 tl020", "", a));  // contradictory
        QVERIFY(!parseImageSetName("styl015 pl060 tv030 pv000", "", a));      // "tl" inside a word
    }

    // Bonn UBO2003 layout: one folder per view, index prefix, spaces, JPEG.
    void bonnJpegPerViewFolders() {
        std::string d = dir("bonn");
        const int w = 16, h = 8;
        int index = 0;
        for (size_t v = 0; v < kViews.size(); ++v) {
            std::string folder = d + "/tv" + deg(kViews[v].first) + "_pv" + deg(kViews[v].second);
            fs::create_directories(folder);
            for (size_t l = 0; l < kLights.size(); ++l, ++index) {
                char name[128];
                std::snprintf(name, sizeof name, "/%05d tl%03d pl%03d tv%03d pv%03d.jpg", index,
                              kLights[l].first, kLights[l].second, kViews[v].first,
                              kViews[v].second);
                writeJpeg(folder + name, w, h, [&](int x, int y, int c) {
                    return code(int(l), int(v), x / 8 * 8, y / 8 * 8, c);
                });
            }
        }
        writeFileAtomic(d + "/readme.txt", "not an image");
        ImageSetLayout layout = scanImageSet(d);
        QVERIFY(layout.naming == ImageSetNaming::Bonn);
        QCOMPARE(int(layout.lights.directions.size()), 3);
        QCOMPARE(int(layout.views.directions.size()), 2);
        QCOMPARE(layout.lightAngles[2], glm::dvec2(15, 180));
        // φ from +x towards +y: (θ 30°, φ 90°) points along +y
        glm::vec3 v1 = layout.views.directions[1];
        QVERIFY(std::abs(v1.x) < 1e-6f && std::abs(v1.y - 0.5f) < 1e-6f &&
                std::abs(v1.z - std::sqrt(3.0f) / 2) < 1e-6f);
        QVERIFY(describeImageSet(layout).find("3 lights x 2 views") != std::string::npos);

        auto btf = loadBtf(d);
        QCOMPARE(btf->width(), w);
        QCOMPARE(btf->height(), h);
        QCOMPARE(summarizeBtf(d).format, std::string("image-set"));
        double worst = 0;
        for (int v = 0; v < 2; ++v)
            for (int l = 0; l < 3; ++l)
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        glm::vec3 got = btf->value(x, y, l, v);
                        for (int c = 0; c < 3; ++c) {
                            float s = code(l, v, x / 8 * 8, y / 8 * 8, c) / 255.0f;
                            // within ±3 codes of the sRGB value, measured in linear space
                            float lo = srgbToLinear(std::max(0.0f, s - 3 / 255.0f));
                            float hi = srgbToLinear(std::min(1.0f, s + 3 / 255.0f));
                            QVERIFY2(got[c] >= lo - 1e-3f && got[c] <= hi + 1e-3f,
                                     qPrintable(QString("(%1,%2,%3,%4,%5): %6 not in [%7,%8]")
                                                    .arg(x)
                                                    .arg(y)
                                                    .arg(l)
                                                    .arg(v)
                                                    .arg(c)
                                                    .arg(got[c])
                                                    .arg(lo)
                                                    .arg(hi)));
                            worst = std::max(worst, double(std::abs(got[c] - srgbToLinear(s))));
                        }
                    }
        qInfo("JPEG q100 worst linear error %.5f", worst);
    }

    void utiaPngSrgbDecode() {
        const int w = 5, h = 3;
        std::string d = writeUtiaPngSet("utia_png", w, h);
        ImageSetLayout layout = scanImageSet(d);
        QVERIFY(layout.naming == ImageSetNaming::Utia);
        auto btf = importImageSet(layout);
        for (int v = 0; v < 2; ++v)
            for (int l = 0; l < 3; ++l)
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        glm::vec3 got = btf->value(x, y, l, v);
                        for (int c = 0; c < 3; ++c)
                            QCOMPARE(got[c], asHalf(srgbToLinear(code(l, v, x, y, c) / 255.0f)));
                    }
        // known sRGB points: code 128 → 0.2158605, 255 → 1
        QVERIFY(std::abs(srgbToLinear(128 / 255.0f) - 0.2158605f) < 1e-6f);
    }

    void exrXyzConversion() {
        // UTIA EXRs hold XYZ in R,G,B-named channels; a Bonn-named EXR with X,Y,Z channels too.
        const double M[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                {-0.9692660, 1.8760108, 0.0415560},
                                {0.0556434, -0.2040259, 1.0572252}};
        ImageWriteOptions f32;
        f32.depth = ImageWriteOptions::Depth::Float;
        auto xyz = [](int l, int v, int x, int c) {
            return 0.1f + 0.05f * l + 0.2f * v + 0.01f * x + 0.3f * c;
        };
        for (int pass = 0; pass < 3; ++pass) {
            std::string d = dir("exr" + std::to_string(pass));
            for (size_t v = 0; v < kViews.size(); ++v)
                for (size_t l = 0; l < kLights.size(); ++l) {
                    std::vector<std::string> names = pass == 1
                                                         ? std::vector<std::string>{"X", "Y", "Z"}
                                                         : std::vector<std::string>{"R", "G", "B"};
                    Image img(4, 2, names);
                    for (int c = 0; c < 3; ++c)
                        for (int x = 0; x < 4; ++x)
                            for (int y = 0; y < 2; ++y) img.at(x, y, c) = xyz(int(l), int(v), x, c);
                    const char* sep = pass == 0 ? "_" : " ";
                    std::string f = d + "/tl" + deg(kLights[l].first) + sep + "pl" +
                                    deg(kLights[l].second) + sep + "tv" + deg(kViews[v].first) +
                                    sep + "pv" + deg(kViews[v].second) + ".exr";
                    writeImageFile(img, f, f32);
                }
            auto btf = loadBtf(d);
            const bool converted = pass != 2;  // pass 2: Bonn names, R,G,B channels → as stored
            for (int v = 0; v < 2; ++v)
                for (int l = 0; l < 3; ++l)
                    for (int x = 0; x < 4; ++x) {
                        glm::vec3 got = btf->value(x, 1, l, v);
                        for (int c = 0; c < 3; ++c) {
                            double want = xyz(l, v, x, c);
                            if (converted)
                                want = M[c][0] * xyz(l, v, x, 0) + M[c][1] * xyz(l, v, x, 1) +
                                       M[c][2] * xyz(l, v, x, 2);
                            QVERIFY2(
                                std::abs(got[c] - want) <= 1e-3 * std::max(1.0, std::abs(want)),
                                qPrintable(QString("pass %1: %2 want %3")
                                               .arg(pass)
                                               .arg(got[c])
                                               .arg(want)));
                        }
                    }
        }
        // D65 white (X 0.95047, Y 1, Z 1.08883) → linear sRGB (1, 1, 1)
        Image white(1, 1, {"X", "Y", "Z"});
        white.at(0, 0, 0) = 0.95047f;
        white.at(0, 0, 1) = 1.0f;
        white.at(0, 0, 2) = 1.08883f;
        xyzToLinearSrgbInPlace(white);
        for (int c = 0; c < 3; ++c) QVERIFY(std::abs(white.at(0, 0, c) - 1.0f) < 1e-3f);
        QCOMPARE(white.channelName(0), std::string("R"));
    }

    void radianceHdr() {
        const int w = 12, h = 3;
        for (int variant = 0; variant < 4; ++variant) {
            bool rle = variant & 1, bottomUp = variant & 2;
            std::string f = (tmp_.path() + "/v" + QString::number(variant) + ".hdr").toStdString();
            writeFileAtomic(f, hdrBytes(w, h, rle, bottomUp, rgbeAt));
            Image img = readRadianceHdr(f);
            QCOMPARE(img.width(), w);
            QCOMPARE(img.height(), h);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    Rgbe p = rgbeAt(x, y);
                    QCOMPARE(img.at(x, y, 0), rgbeValue(p.r, p.e));
                    QCOMPARE(img.at(x, y, 1), rgbeValue(p.g, p.e));
                    QCOMPARE(img.at(x, y, 2), rgbeValue(p.b, p.e));
                }
        }
        // a zero exponent is black; EXPOSURE is divided out
        std::string f = (tmp_.path() + "/exposure.hdr").toStdString();
        writeFileAtomic(f, hdrBytes(
                               8, 1, true, false,
                               [](int x, int) {
                                   return Rgbe{128, 64, 32, (unsigned char)(x ? 129 : 0)};
                               },
                               "EXPOSURE=2\n"));
        Image e = readRadianceHdr(f);
        QCOMPARE(e.at(0, 0, 0), 0.0f);
        QCOMPARE(e.at(3, 0, 0), rgbeValue(128, 129) / 2.0f);
        // old-style run: (1,1,1,n) repeats the previous pixel
        std::string old = "#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 5\n";
        old += std::string("\x80\x40\x20\x81", 4) + std::string("\x01\x01\x01\x03", 4) +
               std::string("\x10\x20\x30\x82", 4);
        writeFileAtomic(f, old);
        Image o = readRadianceHdr(f);
        QCOMPARE(o.at(3, 0, 1), rgbeValue(0x40, 0x81));
        QCOMPARE(o.at(4, 0, 2), rgbeValue(0x30, 0x82));
        // truncated or malformed files: errors naming the file
        std::string good = hdrBytes(w, h, true, false, rgbeAt);
        for (size_t cut = 0; cut < good.size(); cut += 3) {
            writeFileAtomic(f, good.substr(0, cut));
            expectError([&] { readRadianceHdr(f); }, {f});
        }
        writeFileAtomic(f, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+X 4 -Y 2\n");
        expectError([&] { readRadianceHdr(f); }, {f, "unsupported resolution line"});
        writeFileAtomic(f, "#?RADIANCE\nFORMAT=16-bit_whatever\n\n-Y 1 +X 1\nabcd");
        expectError([&] { readRadianceHdr(f); }, {f, "unsupported FORMAT"});

        // an HDR image set, UTIA names
        std::string d = dir("hdrset");
        for (size_t v = 0; v < kViews.size(); ++v)
            for (size_t l = 0; l < kLights.size(); ++l)
                writeFileAtomic(d + "/tl" + deg(kLights[l].first) + "_pl" + deg(kLights[l].second) +
                                    "_tv" + deg(kViews[v].first) + "_pv" + deg(kViews[v].second) +
                                    ".hdr",
                                hdrBytes(w, h, true, false, [&](int x, int y) {
                                    Rgbe p = rgbeAt(x, y);
                                    p.r = (unsigned char)(p.r + 3 * l + 5 * v);
                                    return p;
                                }));
        auto btf = loadBtf(d);
        Rgbe p = rgbeAt(7, 2);
        QCOMPARE(btf->value(7, 2, 2, 1).x, asHalf(rgbeValue((unsigned char)(p.r + 6 + 5), p.e)));
        QCOMPARE(btf->value(7, 2, 2, 1).y, asHalf(rgbeValue(p.g, p.e)));
    }

    void missingPairNamesIt() {
        // index 4 = view 1 (θ 30, φ 90) × light 1 (θ 15, φ 0)
        std::string d = writeUtiaPngSet("missing", 2, 2, 4);
        expectError([&] { scanImageSet(d); },
                    {d, "no image for light (θ 15°, φ 0°) × view (θ 30°, φ 90°)",
                     "tl015_pl000_tv030_pv090.png", "found 5 of 3 lights × 2 views"});
        expectError([&] { loadBtf(d); }, {"tl015_pl000_tv030_pv090.png"});
    }

    void duplicatePairAndSizeMismatch() {
        std::string d = writeUtiaPngSet("dup", 2, 2);
        fs::create_directories(d + "/sub");
        fs::copy_file(d + "/tl015_pl180_tv000_pv000.png",
                      d + "/sub/00001 tl015 pl180 tv000 pv000.png");
        expectError([&] { scanImageSet(d); },
                    {"both hold light (θ 15°, φ 180°) × view (θ 0°, φ 0°)"});

        d = writeUtiaPngSet("size", 4, 3);
        ImageWriteOptions u8;
        u8.depth = ImageWriteOptions::Depth::U8;
        writeImageFile(codesImage(0, 0, 4, 2), d + "/tl015_pl000_tv030_pv090.png", u8);
        expectError([&] { importImageSet(fs::path(d)); },
                    {"tl015_pl000_tv030_pv090.png' is 4 x 2", "is 4 x 3"});
    }

    void summaryDecodesOnlyTheFirstImage() {
        std::string d = writeUtiaPngSet("summary", 4, 3);
        const BtfSummary s = summarizeBtf(d);
        auto full = loadBtf(d);
        QCOMPARE(s.format, std::string("image-set"));
        QCOMPARE(s.description, describeImageSet(scanImageSet(d)));
        QCOMPARE(s.width, 4);
        QCOMPARE(s.height, 3);
        QCOMPARE(s.lights.directions, full->lights().directions);
        QCOMPARE(s.views.directions, full->views().directions);
        uint64_t sum = 0;
        for (const auto& e : fs::directory_iterator(d)) sum += fs::file_size(e.path());
        QCOMPARE(s.bytes, sum);
        // A corrupt image after the first: the summary does not see it, the import names it.
        writeFileAtomic(d + "/tl015_pl000_tv030_pv090.png", "garbage, not a PNG");
        QCOMPARE(summarizeBtf(d).width, 4);
        expectError([&] { loadBtf(d); }, {"tl015_pl000_tv030_pv090.png"});
    }

    void corruptImages() {
        std::string d = writeUtiaPngSet("corrupt", 2, 2);
        writeFileAtomic(d + "/tl015_pl000_tv030_pv090.png", "garbage, not a PNG");
        expectError([&] { importImageSet(fs::path(d)); }, {"tl015_pl000_tv030_pv090.png"});
        std::string j = d + "/bad.jpg";
        writeFileAtomic(j, std::string("\xFF\xD8\xFF\xE0 truncated jpeg", 20));
        expectError([&] { readJpegFile(j); }, {j});
        writeJpeg(j, 16, 16, [](int, int, int) { return 77; });
        std::string bytes = readFile(j);
        writeFileAtomic(j, bytes.substr(0, bytes.size() / 2));
        // libjpeg pads a truncated stream with a warning; the size must still come out right
        try {
            Image img = readJpegFile(j);
            QCOMPARE(img.width(), 16);
        } catch (const Error& e) {
            QVERIFY(std::string(e.what()).find(j) != std::string::npos);
        }
    }

    void progressCancelAndThreads() {
        std::string d = writeUtiaPngSet("threads", 9, 7);
        float last = 0;
        int calls = 0;
        ImageSetOptions o;
        o.progress = [&](float f) {
            last = std::max(last, f);
            ++calls;
        };
        setThreadCount(1);
        auto a = importImageSet(fs::path(d), o);
        QCOMPARE(last, 1.0f);
        QCOMPARE(calls, 6);
        setThreadCount(2);
        auto b = importImageSet(fs::path(d));
        QCOMPARE(a->contentHash(), b->contentHash());
        CancelToken cancel;
        cancel.cancel();
        o.cancel = &cancel;
        bool cancelled = false;
        try {
            importImageSet(fs::path(d), o);
        } catch (const Cancelled&) {
            cancelled = true;
        }
        QVERIFY(cancelled);
        QCOMPARE(summarizeBtf(d).bytes > 0, true);
        QVERIFY(summarizeBtf(d).description.find("UTIA names, png, 3 lights x 2 views") !=
                std::string::npos);
    }
};

QTEST_GUILESS_MAIN(TestImportImageSet)
#include "test_import_image_set.moc"
