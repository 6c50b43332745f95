// Renders the example pictures of docs/heightfield-edits.md: one sample heightfield through
// every edit node, each shown tiled 2×2 so that a seam would be visible. The pictures go to
// $MG_DOC_IMAGES_DIR when set (regenerate on purpose: MG_DOC_IMAGES_DIR=docs/images), else to
// a temporary folder. Checks that every picture is seamless and reads back as written.
#include <QtTest>

#include <filesystem>

#include "edit_test_util.h"
#include "nodes/edit/blend.h"
#include "nodes/edit/blur.h"
#include "nodes/edit/invert.h"
#include "nodes/edit/levels.h"
#include "nodes/edit/normalize.h"
#include "nodes/edit/transform.h"
#include "nodes/edit/warp.h"
#include "nodes/io/image_file.h"
#include "nodes/procedural/perlin.h"

using namespace mg;
using namespace edittest;

namespace {

constexpr int kSize = 128;

// fBm hills plus a raised "L" (asymmetric, so turns and mirrors show), normalised to [0,1].
Image sampleHeightfield() {
    FractalParams fbm;
    fbm.octaves = 5;
    Image img = normalizeRange(fractalNoiseImage(kSize, kSize, 4, fbm, 7), 0.0f, 0.6f);
    img.setChannelName(0, "height");
    for (int y = 24; y < 88; ++y)
        for (int x = 36; x < 52; ++x) img.at(x, y) += 0.35f;
    for (int y = 72; y < 88; ++y)
        for (int x = 52; x < 84; ++x) img.at(x, y) += 0.35f;
    return img;
}

Image tiled2x2(const Image& in) {
    Image out(2 * in.width(), 2 * in.height(), in.channelNames());
    for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x) out.at(x, y) = in.atWrapped(x, y);
    return out;
}

}  // namespace

class TestEditDocImages : public QObject {
    Q_OBJECT

    std::filesystem::path dir;
    QTemporaryDir temp;

    void writePicture(const std::string& name, const Image& img) {
        QVERIFY2(seamless(img, 2.5), name.c_str());
        const Image picture = tiled2x2(img);
        const std::string path = (dir / ("edit_" + name + ".png")).string();
        ImageWriteOptions options;
        options.depth = ImageWriteOptions::Depth::U8;
        writeImageFile(picture, path, options);
        const Image back = readImageFile(path);
        QCOMPARE(back.width(), picture.width());
        double err = 0.0;
        for (size_t i = 0; i < picture.pixelCount(); ++i) {
            const double v = std::clamp(double(picture.pixels()[i]), 0.0, 1.0);
            err = std::max(err, std::fabs(v - back.pixels()[i]));
        }
        QVERIFY2(err <= 0.5 / 255 + 1e-6, name.c_str());
    }

private slots:
    void initTestCase() {
        const QByteArray target = qgetenv("MG_DOC_IMAGES_DIR");
        dir = target.isEmpty() ? std::filesystem::path(temp.path().toStdString())
                               : std::filesystem::path(target.toStdString());
        std::filesystem::create_directories(dir);
    }

    void renderExamples() {
        const Image h = sampleHeightfield();
        writePicture("input", h);
        writePicture("blur", gaussianBlur(h, 4.0f));
        writePicture("levels", levels(h, {0.3f, 0.8f, 0.0f, 1.0f, 0.6f, true}));
        writePicture("invert", invert(h));
        writePicture("normalize", normalizeRange(levels(h, {0.0f, 1.0f, 0.3f, 0.6f, 1.0f, true})));

        // Blend: lerp from the heightfield to its inverse through a stripe mask.
        Image stripes = Image::single(kSize, kSize, "mask");
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x)
                stripes.at(x, y) = 0.5f + 0.5f * std::cos(6.2831853f * 3.0f * float(x) / kSize);
        BlendOptions mix;
        mix.mode = BlendMode::Lerp;
        writePicture("blend", blend(h, invert(h), &stripes, mix));

        TransformParams turn;
        turn.rotationDegrees = 90.0;
        turn.offset = {0.25, 0.0};
        writePicture("transform_rot90", transformImage(h, turn));
        TransformParams lattice;
        lattice.rotationDegrees = 45.0;  // with keep_tiling: 45° at scale 1/sqrt(2)
        writePicture("transform_rot45", transformImage(h, lattice));
        TransformParams repeat;
        repeat.scale = {0.5, 0.5};
        writePicture("transform_scale", transformImage(h, repeat));

        NoiseWarpParams noise;
        noise.periods = 3;
        noise.octaves = 2;
        noise.amount = 0.06f;
        noise.seed = 3;
        writePicture("warp_noise", warpByNoise(h, noise));
    }
};

QTEST_GUILESS_MAIN(TestEditDocImages)
#include "test_edit_doc_images.moc"
