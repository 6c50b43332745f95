// Image files: EXR and PNG round trips with exact values, files written by other encoders,
// every kind of bad file giving an mg::Error that names it, and atomic writes.
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>
#include <sys/resource.h>
#include <unistd.h>

#include <QTemporaryDir>
#include <QtTest>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/io/image_file.h"

using namespace mg;
namespace fs = std::filesystem;

namespace {

const unsigned char kPalettePng[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x02, 0x02, 0x03, 0x00, 0x00, 0x00, 0xe0, 0x1a, 0x8e,
    0x89, 0x00, 0x00, 0x00, 0x0c, 0x50, 0x4c, 0x54, 0x45, 0xff, 0x00, 0x00, 0x00, 0x80, 0xff, 0x0a,
    0x14, 0x1e, 0xc8, 0x64, 0x32, 0x10, 0x3a, 0x83, 0x4a, 0x00, 0x00, 0x00, 0x03, 0x74, 0x52, 0x4e,
    0x53, 0xff, 0x80, 0x00, 0x7f, 0x6d, 0x68, 0x78, 0x00, 0x00, 0x00, 0x0c, 0x49, 0x44, 0x41, 0x54,
    0x78, 0xda, 0x63, 0x90, 0x60, 0x78, 0x02, 0x00, 0x01, 0x30, 0x00, 0xfd, 0x68, 0x30, 0xcf, 0xdf,
    0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

const unsigned char kInterlacedPng[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x04, 0x10, 0x02, 0x00, 0x00, 0x01, 0xee,
    0xc6, 0x8e, 0xc2, 0x00, 0x00, 0x00, 0x88, 0x49, 0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60,
    0x60, 0x78, 0x95, 0xc0, 0xc0, 0xce, 0xe0, 0xc0, 0x73, 0xeb, 0x00, 0x90, 0x52, 0x60, 0x7b,
    0x34, 0x01, 0x48, 0xb1, 0xb1, 0xbd, 0x72, 0x63, 0x60, 0x57, 0xe3, 0x79, 0x54, 0xa6, 0xf7,
    0xda, 0x4d, 0xe8, 0xd6, 0xb2, 0xd8, 0xf3, 0x0c, 0x02, 0xcc, 0xcf, 0x2a, 0x18, 0xd8, 0x0d,
    0x38, 0xef, 0xad, 0x00, 0xca, 0x8b, 0x71, 0x3e, 0x8b, 0x13, 0xaf, 0x34, 0xe3, 0xbf, 0xd7,
    0xe7, 0x16, 0xcb, 0xc0, 0xcc, 0xfc, 0x2a, 0x98, 0x81, 0x5d, 0x98, 0xed, 0x59, 0x36, 0xf7,
    0x01, 0x65, 0xce, 0x47, 0xcd, 0xe2, 0x95, 0xc6, 0x3c, 0xf7, 0x66, 0x2b, 0x1b, 0x39, 0xf3,
    0xdf, 0xda, 0xac, 0xf7, 0x9a, 0x81, 0x93, 0xf3, 0x95, 0x25, 0x03, 0xbb, 0x24, 0xcf, 0xb3,
    0x40, 0x65, 0x23, 0x4d, 0xfe, 0x47, 0x99, 0x6e, 0xb1, 0x96, 0x42, 0xf7, 0x1a, 0x33, 0x3b,
    0x3c, 0x45, 0x6f, 0xcd, 0xec, 0xd9, 0x0c, 0x00, 0x5a, 0xec, 0x28, 0xb0, 0x03, 0x69, 0x39,
    0xf0, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
};

// The message of the mg::Error `f` throws; fails the test (returns "") when it throws none.
std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

std::vector<std::string> numberedNames(int n) {
    std::vector<std::string> names;
    for (int i = 0; i < n; ++i) names.push_back("feature" + std::to_string(i));
    return names;
}

// Deterministic values spanning signs and magnitudes (not representable in half).
Image noiseImage(int w, int h, std::vector<std::string> names, float lo, float hi,
                 unsigned seed = 7) {
    Image img(w, h, std::move(names));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    for (float& v : img.pixels()) v = dist(rng);
    return img;
}

std::vector<std::string> filesIn(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

void writeBytes(const fs::path& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

Imf::PixelType exrChannelType(const std::string& path, const std::string& channel) {
    Imf::InputFile file(path.c_str());
    return file.header().channels().findChannel(channel.c_str())->type;
}

}  // namespace

class TestImageFile : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;
    std::string path(const std::string& name) const {
        return (fs::path(tmp.path().toStdString()) / name).string();
    }

private slots:
    void exrFloatRoundTripIsBitExact_data() {
        QTest::addColumn<int>("channels");
        QTest::newRow("1") << 1;
        QTest::newRow("3") << 3;
        QTest::newRow("29") << 29;
    }
    void exrFloatRoundTripIsBitExact() {
        QFETCH(int, channels);
        Image img = noiseImage(37, 21, numberedNames(channels), -1e6f, 1e6f);
        img.at(0, 0, 0) = 1e-42f;  // a float denormal
        img.at(1, 0, 0) = -0.0f;
        img.at(2, 0, 0) = std::numeric_limits<float>::infinity();
        const std::string file = path("float" + std::to_string(channels) + ".exr");
        writeImageFile(img, file, {ImageWriteOptions::Depth::Float});
        QCOMPARE(exrChannelType(file, "feature0"), Imf::FLOAT);
        const Image back = readImageFile(file);
        QCOMPARE(back.width(), 37);
        QCOMPARE(back.height(), 21);
        // Names and their order survive (EXR itself sorts channels: feature10 < feature2).
        QCOMPARE(back.channelNames(), img.channelNames());
        QCOMPARE(back.pixels().size(), img.pixels().size());
        QVERIFY(std::memcmp(back.pixels().data(), img.pixels().data(),
                            img.pixels().size() * sizeof(float)) == 0);
    }

    void exrHalfRoundTrip_data() { exrFloatRoundTripIsBitExact_data(); }
    void exrHalfRoundTrip() {
        QFETCH(int, channels);
        // Values representable in half (11 significant bits): k/256 in [-8, 8), plus extremes.
        Image exact(16, 9, numberedNames(channels));
        int k = 0;
        for (float& v : exact.pixels()) v = float((k++ * 37) % 4096 - 2048) / 256.0f;
        exact.at(0, 0, 0) = 65504.0f;        // largest half
        exact.at(1, 0, 0) = 5.9604645e-08f;  // smallest half denormal (2^-24)
        const std::string file = path("half" + std::to_string(channels) + ".exr");
        writeImageFile(exact, file);  // Auto = half for EXR
        QCOMPARE(exrChannelType(file, "feature0"), Imf::HALF);
        const Image back = readImageFile(file);
        QCOMPARE(back.channelNames(), exact.channelNames());
        QVERIFY(back == exact);

        // Other values: the nearest half, i.e. within half a unit in the last place (2^-11
        // relative) for normal magnitudes.
        const Image noisy = noiseImage(16, 9, numberedNames(channels), -100.0f, 100.0f, 3);
        writeImageFile(noisy, file, {ImageWriteOptions::Depth::Half});
        const Image noisyBack = readImageFile(file);
        QVERIFY(noisyBack.sameShape(noisy));
        for (size_t i = 0; i < noisy.pixels().size(); ++i) {
            const float a = noisy.pixels()[i], b = noisyBack.pixels()[i];
            QVERIFY2(std::abs(a - b) <= std::abs(a) * 0x1p-11f + 0x1p-25f,
                     qPrintable(QString("%1 came back as %2").arg(a).arg(b)));
            QCOMPARE(b, float(Imath::half(a)));  // round to nearest, as Imath does
        }
    }

    void exrForeignFileWithOffsetWindowAndUint() {
        // A file another tool wrote: data window not at the origin, uint and half channels,
        // channels stored alphabetically and no MesoGraph order attribute.
        const std::string file = path("foreign.exr");
        const int x0 = -3, y0 = 5, w = 4, h = 3;
        Imath::Box2i window({x0, y0}, {x0 + w - 1, y0 + h - 1});
        Imf::Header header(Imath::Box2i({0, 0}, {9, 9}), window);
        for (const char* name : {"Z", "B", "G", "R", "A", "diffuse.G", "diffuse.R"})
            header.channels().insert(name, Imf::Channel(Imf::HALF));
        header.channels().insert("id", Imf::Channel(Imf::UINT));
        std::vector<Imath::half> halves(size_t(w) * h);
        std::vector<unsigned> ids(size_t(w) * h);
        for (int i = 0; i < w * h; ++i) {
            halves[i] = Imath::half(float(i) * 0.25f);
            ids[i] = unsigned(1000 + i * 7);
        }
        {
            Imf::OutputFile out(file.c_str(), header);
            Imf::FrameBuffer fb;
            for (const char* name : {"Z", "B", "G", "R", "A", "diffuse.G", "diffuse.R"})
                fb.insert(name, Imf::Slice::Make(Imf::HALF, halves.data(), window));
            fb.insert("id", Imf::Slice::Make(Imf::UINT, ids.data(), window));
            out.setFrameBuffer(fb);
            out.writePixels(h);
        }
        const Image img = readImageFile(file);
        QCOMPARE(img.width(), w);
        QCOMPARE(img.height(), h);
        const std::vector<std::string> expectedOrder = {"R", "G",  "B",         "A",
                                                        "Z", "id", "diffuse.R", "diffuse.G"};
        QCOMPARE(img.channelNames(), expectedOrder);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int i = y * w + x;
                QCOMPARE(img.at(x, y, img.channelIndex("G")), float(i) * 0.25f);
                QCOMPARE(img.at(x, y, img.channelIndex("diffuse.R")), float(i) * 0.25f);
                QCOMPARE(img.at(x, y, img.channelIndex("id")), float(1000 + i * 7));
            }
    }

    void pngRoundTripIsExactlyQuantised_data() {
        QTest::addColumn<int>("channels");
        QTest::addColumn<int>("bits");
        for (int bits : {8, 16})
            for (int channels : {1, 2, 3, 4})
                QTest::newRow(qPrintable(QString("%1ch-%2bit").arg(channels).arg(bits)))
                    << channels << bits;
    }
    void pngRoundTripIsExactlyQuantised() {
        QFETCH(int, channels);
        QFETCH(int, bits);
        const std::vector<std::vector<std::string>> names = {
            {}, {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
        const int maxValue = bits == 8 ? 255 : 65535;
        const int w = 19, h = 7;
        Image img(w, h, names[channels]);
        Image expected = img;
        int k = 0;
        for (int c = 0; c < channels; ++c)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x, ++k) {
                    // Quantisation levels, values 0.3 of a level off them (round to nearest),
                    // and out-of-range values (clamped).
                    const int q = (k * 2654435761u) % unsigned(maxValue + 1);
                    float v;
                    switch (k % 5) {
                        case 0:
                            v = float(q) / float(maxValue);
                            break;
                        case 1:
                            v = (float(q) + 0.3f) / float(maxValue);
                            break;
                        case 2:
                            v = (float(q) - 0.3f) / float(maxValue);
                            break;
                        case 3:
                            v = -0.25f - float(q) / float(maxValue);
                            break;
                        default:
                            v = 1.5f + float(q);
                            break;
                    }
                    img.at(x, y, c) = v;
                    const int level = k % 5 == 3                    ? 0
                                      : k % 5 == 4                  ? maxValue
                                      : k % 5 == 2 && q == 0        ? 0
                                      : k % 5 == 1 && q == maxValue ? maxValue
                                                                    : q;
                    expected.at(x, y, c) = float(level) / float(maxValue);
                }
        img.at(0, 0, 0) = std::numeric_limits<float>::quiet_NaN();  // NaN writes as 0
        expected.at(0, 0, 0) = 0.0f;
        const std::string file = path("rt.png");
        writeImageFile(img, file,
                       {bits == 8 ? ImageWriteOptions::Depth::U8 : ImageWriteOptions::Depth::U16});
        const Image back = readImageFile(file);
        QCOMPARE(back.channelNames(), names[channels]);
        QVERIFY(back.sameShape(expected));
        for (size_t i = 0; i < back.pixels().size(); ++i)
            QCOMPARE(back.pixels()[i], expected.pixels()[i]);
    }

    void pngAutoDepthIs16Bit() {
        Image img(3, 1, {"Y"});
        img.at(1, 0) = 1000.0f / 65535.0f;
        const std::string file = path("auto.png");
        writeImageFile(img, file);
        QCOMPARE(readImageFile(file).at(1, 0), 1000.0f / 65535.0f);
    }

    void pngWrittenByLibpngSimplifiedApi() {
        // 8-bit RGBA and gray+alpha, 16-bit gray, written by libpng itself (not our writer).
        const int w = 3, h = 2;
        const unsigned char rgba[w * h * 4] = {255, 0, 0, 255, 0,   255, 0,   128, 0, 0,  255, 0,
                                               1,   2, 3, 4,   100, 150, 200, 250, 7, 77, 177, 255};
        png_image image{};
        image.version = PNG_IMAGE_VERSION;
        image.width = w;
        image.height = h;
        image.format = PNG_FORMAT_RGBA;
        const std::string rgbaFile = path("libpng_rgba.png");
        QVERIFY(png_image_write_to_file(&image, rgbaFile.c_str(), 0, rgba, 0, nullptr));
        const Image a = readImageFile(rgbaFile);
        QCOMPARE(a.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 4; ++c)
                    QCOMPARE(a.at(x, y, c), float(rgba[(y * w + x) * 4 + c]) / 255.0f);

        const unsigned char ga[w * h * 2] = {0, 255, 128, 64, 255, 0, 33, 44, 55, 66, 77, 88};
        image = {};
        image.version = PNG_IMAGE_VERSION;
        image.width = w;
        image.height = h;
        image.format = PNG_FORMAT_GA;
        const std::string gaFile = path("libpng_ga.png");
        QVERIFY(png_image_write_to_file(&image, gaFile.c_str(), 0, ga, 0, nullptr));
        const Image b = readImageFile(gaFile);
        QCOMPARE(b.channelNames(), (std::vector<std::string>{"Y", "A"}));
        for (int i = 0; i < w * h; ++i) {
            QCOMPARE(b.at(i % w, i / w, 0), float(ga[2 * i]) / 255.0f);
            QCOMPARE(b.at(i % w, i / w, 1), float(ga[2 * i + 1]) / 255.0f);
        }

        const png_uint_16 gray[w * h] = {0, 1, 65535, 12345, 32768, 54321};
        image = {};
        image.version = PNG_IMAGE_VERSION;
        image.width = w;
        image.height = h;
        image.format = PNG_FORMAT_LINEAR_Y;  // 16-bit, stored as given
        const std::string grayFile = path("libpng_gray16.png");
        QVERIFY(png_image_write_to_file(&image, grayFile.c_str(), 0, gray, 0, nullptr));
        const Image g = readImageFile(grayFile);
        QCOMPARE(g.channelNames(), (std::vector<std::string>{"Y"}));
        for (int i = 0; i < w * h; ++i) QCOMPARE(g.at(i % w, i / w), float(gray[i]) / 65535.0f);
    }

    void pngPaletteWithTransparencyAndLowBitDepth() {
        // Hand-made 2-bit palette PNG with a tRNS chunk (chunks assembled with Python zlib, not
        // libpng, so both PNG decoders and encoders are checked independently).
        const std::string file = path("palette.png");
        writeBytes(file,
                   std::string(reinterpret_cast<const char*>(kPalettePng), sizeof kPalettePng));
        const Image img = readImageFile(file);
        QCOMPARE(img.channelNames(), (std::vector<std::string>{"R", "G", "B", "A"}));
        QCOMPARE(img.width(), 3);
        QCOMPARE(img.height(), 2);
        const int palette[4][4] = {
            {255, 0, 0, 255}, {0, 128, 255, 128}, {10, 20, 30, 0}, {200, 100, 50, 255}};
        const int index[2][3] = {{0, 1, 2}, {3, 2, 1}};
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x)
                for (int c = 0; c < 4; ++c)
                    QCOMPARE(img.at(x, y, c), float(palette[index[y][x]][c]) / 255.0f);
    }

    void pngInterlaced16BitRgb() {
        const std::string file = path("interlaced.png");
        writeBytes(file, std::string(reinterpret_cast<const char*>(kInterlacedPng),
                                     sizeof kInterlacedPng));
        const Image img = readImageFile(file);
        QCOMPARE(img.channelNames(), (std::vector<std::string>{"R", "G", "B"}));
        QCOMPARE(img.width(), 5);
        QCOMPARE(img.height(), 4);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x) {
                QCOMPARE(img.at(x, y, 0), float((x * 4099 + y * 771) & 0xffff) / 65535.0f);
                QCOMPARE(img.at(x, y, 1), float((60000 - x * 1000 - y * 13) & 0xffff) / 65535.0f);
                QCOMPARE(img.at(x, y, 2), float((x * y * 3001 + 7) & 0xffff) / 65535.0f);
            }
    }

    void extensionIsCaseInsensitive() {
        Image img(2, 2, {"R", "G", "B"}, 0.5f);
        writeImageFile(img, path("upper.EXR"));
        writeImageFile(img, path("upper.Png"), {ImageWriteOptions::Depth::U8});
        QCOMPARE(readImageFile(path("upper.EXR")).at(1, 1, 2), 0.5f);
        QCOMPARE(readImageFile(path("upper.Png")).at(1, 1, 2), 128.0f / 255.0f);
    }

    void missingFileNamesIt() {
        for (const char* name : {"missing.exr", "missing.png"}) {
            const std::string file = path(name);
            const std::string msg = errorOf([&] { readImageFile(file); });
            QVERIFY2(msg.find(file) != std::string::npos &&
                         msg.find("no such file") != std::string::npos,
                     msg.c_str());
        }
    }

    void truncatedFilesNameThem() {
        Image img = noiseImage(64, 48, {"R", "G", "B"}, 0.0f, 1.0f);
        const std::string exr = path("whole.exr"), png = path("whole.png");
        writeImageFile(img, exr, {ImageWriteOptions::Depth::Float});
        writeImageFile(img, png);
        for (const auto& [whole, cutName] :
             {std::pair{exr, "cut.exr"}, std::pair{png, "cut.png"}}) {
            const std::string bytes = readFile(whole);
            for (double fraction : {0.5, 0.9, 0.995}) {
                const std::string cut = path(cutName);
                writeBytes(cut, bytes.substr(0, size_t(double(bytes.size()) * fraction)));
                const std::string msg = errorOf([&] { readImageFile(cut); });
                QVERIFY2(
                    msg.find(cut) != std::string::npos,
                    qPrintable(
                        QString("%1 at %2: '%3'").arg(cutName).arg(fraction).arg(msg.c_str())));
            }
            // Cut inside the header too.
            const std::string cut = path(cutName);
            writeBytes(cut, bytes.substr(0, 20));
            const std::string msg = errorOf([&] { readImageFile(cut); });
            QVERIFY2(msg.find(cut) != std::string::npos, msg.c_str());
        }
    }

    void garbageFilesNameThem() {
        std::string garbage(4096, '\0');
        std::mt19937 rng(11);
        for (char& c : garbage) c = char(rng());
        for (const char* name : {"garbage.exr", "garbage.png", "empty.exr", "empty.png"}) {
            const std::string file = path(name);
            writeBytes(file, std::string(name).rfind("empty", 0) == 0 ? std::string() : garbage);
            const std::string msg = errorOf([&] { readImageFile(file); });
            QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
        }
        // A PNG signature followed by garbage: libpng's own error path (longjmp) is taken.
        const std::string file = path("badchunks.png");
        writeBytes(file, std::string("\x89PNG\r\n\x1a\n", 8) + garbage);
        const std::string msg = errorOf([&] { readImageFile(file); });
        QVERIFY2(msg.find(file) != std::string::npos && msg.find("PNG") != std::string::npos,
                 msg.c_str());
    }

    void pngWithBadCrcIsRefused() {
        Image img(8, 8, {"Y"}, 0.25f);
        const std::string file = path("crc.png");
        writeImageFile(img, file);
        std::string bytes = readFile(file);
        // Flip one byte of the IHDR's payload: its CRC no longer matches.
        bytes[16 + 3] ^= 0x01;
        writeBytes(file, bytes);
        const std::string msg = errorOf([&] { readImageFile(file); });
        QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
    }

    void unknownExtensionNamesFileAndSupported() {
        Image img(2, 2, {"Y"});
        for (const char* name : {"picture.tif", "noextension"}) {
            const std::string file = path(name);
            for (const std::string& msg : {errorOf([&] { readImageFile(file); }),
                                           errorOf([&] { writeImageFile(img, file); })}) {
                QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
                QVERIFY2(
                    msg.find(".exr") != std::string::npos && msg.find(".png") != std::string::npos,
                    msg.c_str());
            }
            QVERIFY(!fs::exists(file));
        }
    }

    void tooManyChannelsForPngSuggestsExr() {
        const Image img(4, 4, numberedNames(5));
        const std::string file = path("five.png");
        const std::string msg = errorOf([&] { writeImageFile(img, file); });
        QVERIFY2(msg.find(file) != std::string::npos && msg.find(".exr") != std::string::npos &&
                     msg.find('5') != std::string::npos,
                 msg.c_str());
        QVERIFY(!fs::exists(file));
    }

    void depthThatFormatCannotStoreIsRefused() {
        const Image img(2, 2, {"Y"});
        using D = ImageWriteOptions::Depth;
        for (auto [name, depth] : {std::pair{"d.exr", D::U8}, std::pair{"d.exr", D::U16},
                                   std::pair{"d.png", D::Half}, std::pair{"d.png", D::Float}}) {
            const std::string file = path(name);
            const std::string msg = errorOf([&] { writeImageFile(img, file, {depth}); });
            QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
            QVERIFY(!fs::exists(file));
        }
        QCOMPARE(parseImageDepth("16"), D::U16);
        QCOMPARE(parseImageDepth("half"), D::Half);
        QVERIFY(errorOf([] { parseImageDepth("12"); }).find("12") != std::string::npos);
    }

    void duplicateChannelNamesAreRefusedForExr() {
        const Image img(2, 2, {"R", "R"});
        const std::string file = path("dup.exr");
        const std::string msg = errorOf([&] { writeImageFile(img, file); });
        QVERIFY2(msg.find(file) != std::string::npos && msg.find("'R'") != std::string::npos,
                 msg.c_str());
        QVERIFY(!fs::exists(file));
    }

    void failedWriteKeepsOldFileAndLeavesNoTemp() {
        // Fail in the middle of writing: a file size limit makes write() fail with EFBIG
        // (works as root too, unlike a read-only folder).
        QTemporaryDir dir;
        const fs::path folder = dir.path().toStdString();
        for (const char* name : {"keep.exr", "keep.png"}) {
            const std::string file = (folder / name).string();
            writeImageFile(Image(4, 4, {"R", "G", "B"}, 0.75f), file,
                           {fs::path(name).extension() == ".png" ? ImageWriteOptions::Depth::U8
                                                                 : ImageWriteOptions::Depth::Half});
            const std::string before = readFile(file);
            QVERIFY(before.size() < 4096);

            const Image big = noiseImage(256, 256, {"R", "G", "B", "A"}, 0.0f, 1.0f);  // > 100 KB
            rlimit old{};
            QCOMPARE(getrlimit(RLIMIT_FSIZE, &old), 0);
            auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
            rlimit small = old;
            small.rlim_cur = 8192;
            QCOMPARE(setrlimit(RLIMIT_FSIZE, &small), 0);
            const std::string msg = errorOf([&] { writeImageFile(big, file); });
            setrlimit(RLIMIT_FSIZE, &old);
            std::signal(SIGXFSZ, oldHandler);

            QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
            QCOMPARE(readFile(file), before);
        }
        QCOMPARE(filesIn(folder), (std::vector<std::string>{"keep.exr", "keep.png"}));
    }

    void writeIntoMissingFolderFailsCleanly() {
        const fs::path folder = fs::path(tmp.path().toStdString()) / "no" / "such";
        for (const char* name : {"x.exr", "x.png"}) {
            const std::string file = (folder / name).string();
            const std::string msg = errorOf([&] { writeImageFile(Image(2, 2, {"Y"}), file); });
            QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
        }
        QVERIFY(!fs::exists(folder.parent_path()));
    }

    void readOnlyFolderKeepsOldFile() {
        if (geteuid() == 0)
            QSKIP("root writes into read-only folders; covered by the size-limit test");
        QTemporaryDir dir;
        const fs::path folder = dir.path().toStdString();
        const std::string file = (folder / "old.png").string();
        writeImageFile(Image(2, 2, {"Y"}, 0.5f), file);
        const std::string before = readFile(file);
        fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
        const std::string msg = errorOf([&] { writeImageFile(Image(2, 2, {"Y"}, 0.1f), file); });
        fs::permissions(folder, fs::perms::owner_all);
        QVERIFY2(msg.find(file) != std::string::npos, msg.c_str());
        QCOMPARE(readFile(file), before);
        QCOMPARE(filesIn(folder), std::vector<std::string>{"old.png"});
    }

    void srgbDecodingMatchesTheStandardCurveAndSkipsAlpha() {
        Image img(4, 1, {"R", "G", "B", "A"});
        const float values[4] = {0.0f, 0.04f, 0.5f, 1.0f};
        for (int c = 0; c < 4; ++c)
            for (int x = 0; x < 4; ++x) img.at(x, 0, c) = values[x];
        decodeSrgbInPlace(img);
        const float expected[4] = {0.0f, 0.04f / 12.92f, 0.21404114f, 1.0f};
        for (int c = 0; c < 3; ++c)
            for (int x = 0; x < 4; ++x) QVERIFY(std::abs(img.at(x, 0, c) - expected[x]) < 1e-6f);
        for (int x = 0; x < 4; ++x) QCOMPARE(img.at(x, 0, 3), values[x]);
    }
};

QTEST_GUILESS_MAIN(TestImageFile)
#include "test_image_file.moc"
