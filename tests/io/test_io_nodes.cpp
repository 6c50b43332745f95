// The I/O nodes through a Graph and an Evaluator (io.image_read, io.image_write), the output
// writer that drivers use, and writeDataFile behind `--write NODE.PORT=FILE`.
#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

#include <QTemporaryDir>
#include <QtTest>
#include <filesystem>
#include <functional>

#include "graph/coord_map.h"
#include "graph/error.h"
#include "graph/evaluator.h"
#include "graph/atomic_file.h"
#include "graph/site_set.h"
#include "nodes/io/image_file.h"
#include "nodes/io/output_writer.h"
#include "nodes/io/value_file.h"
#include "nodes/procedural/site_file.h"
#include "nodes/register_all.h"

using namespace mg;
namespace fs = std::filesystem;

namespace {

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

NodeRegistry ioRegistry() {
    NodeRegistry r;
    registerIoNodes(r);
    return r;
}

// A 3-channel image whose values are exact in half and distinct per texel and channel.
Image gradient(int w, int h, float offset = 0.0f) {
    Image img(w, h, {"R", "G", "B"});
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                img.at(x, y, c) = offset + float(c * 64 + y * w + x) / 256.0f;
    return img;
}

std::vector<std::string> filesUnder(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

class TestIoNodes : public QObject {
    Q_OBJECT
    NodeRegistry registry = ioRegistry();
    QTemporaryDir tmp;
    fs::path dir() const { return tmp.path().toStdString(); }

private slots:
    void imageReadReturnsTheFilesValues() {
        const std::string file = (dir() / "in.exr").string();
        const Image img = gradient(8, 4);
        writeImageFile(img, file);
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto out = dataAs<Image>(eval.evaluate(PortRef{"read", "image"}));
        QVERIFY(out);
        QVERIFY(*out == img);
    }

    void imageReadResolvesAgainstTheGraphFolder() {
        writeImageFile(gradient(4, 4), (dir() / "relative.exr").string());
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", std::string("relative.exr"));
        g.settings().baseDir = dir().string();
        ValueCache cache;
        Evaluator eval(g, cache);
        QVERIFY(*dataAs<Image>(eval.evaluate(PortRef{"read", "image"})) == gradient(4, 4));
    }

    void imageReadExtractsOneChannel() {
        const std::string file = (dir() / "channels.exr").string();
        writeImageFile(gradient(8, 4), file);
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        g.setParam("read", "channel", std::string("G"));
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto out = dataAs<Image>(eval.evaluate(PortRef{"read", "image"}));
        QCOMPARE(out->channelNames(), std::vector<std::string>{"G"});
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 8; ++x) QCOMPARE(out->at(x, y), float(64 + y * 8 + x) / 256.0f);

        g.setParam("read", "channel", std::string("Z"));
        Evaluator again(g, cache);
        const NodeResult r = again.evaluate("read");
        QVERIFY(!r.ok());
        QVERIFY2(r.error.find("'Z'") != std::string::npos &&
                     r.error.find("R, G, B") != std::string::npos,
                 r.error.c_str());
    }

    void imageReadDecodesSrgb() {
        const std::string file = (dir() / "srgb.png").string();
        Image img(2, 1, {"Y", "A"});
        img.at(0, 0, 0) = 128.0f / 255.0f;
        img.at(1, 0, 0) = 10.0f / 255.0f;
        img.at(0, 0, 1) = 128.0f / 255.0f;
        writeImageFile(img, file, {ImageWriteOptions::Depth::U8});
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        g.setParam("read", "colorspace", std::string("srgb"));
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto out = dataAs<Image>(eval.evaluate(PortRef{"read", "image"}));
        const double v = 128.0 / 255.0;
        QVERIFY(std::abs(out->at(0, 0, 0) - std::pow((v + 0.055) / 1.055, 2.4)) < 1e-6);
        QVERIFY(std::abs(out->at(1, 0, 0) - 10.0 / 255.0 / 12.92) < 1e-7);
        QCOMPARE(out->at(0, 0, 1), 128.0f / 255.0f);  // alpha stays linear
    }

    void imageReadErrorsNameTheFile() {
        Graph g(registry);
        g.addNode("io.image_read", "read");
        ValueCache cache;
        {
            Evaluator eval(g, cache);
            const NodeResult r = eval.evaluate("read");
            QVERIFY(!r.ok());
            QVERIFY2(r.error.find("'file'") != std::string::npos, r.error.c_str());
        }
        const std::string missing = (dir() / "nowhere.png").string();
        g.setParam("read", "file", missing);
        Evaluator eval(g, cache);
        const NodeResult r = eval.evaluate("read");
        QVERIFY(!r.ok());
        QVERIFY2(
            r.error.find(missing) != std::string::npos && r.error.find("read") != std::string::npos,
            r.error.c_str());
    }

    void cacheKeyFollowsTheFileOnDisk() {
        const std::string file = (dir() / "changing.exr").string();
        writeImageFile(gradient(8, 4), file);
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        ValueCache cache;
        uint64_t firstKey;
        {
            Evaluator eval(g, cache);
            firstKey = eval.hash("read");
            QVERIFY(*dataAs<Image>(eval.evaluate(PortRef{"read", "image"})) == gradient(8, 4));
        }
        {
            // Nothing changed: served from the cache.
            Evaluator eval(g, cache);
            QCOMPARE(eval.hash("read"), firstKey);
            eval.evaluate("read");
            QCOMPARE(eval.runs().size(), size_t(1));
            QVERIFY(eval.runs()[0].cached);
        }
        // New content and a later modification time: a new key, and the new values.
        const auto before = fs::last_write_time(file);
        writeImageFile(gradient(8, 4, 1.0f), file);
        fs::last_write_time(file, before + std::chrono::seconds(5));
        Evaluator eval(g, cache);
        QVERIFY(eval.hash("read") != firstKey);
        QVERIFY(*dataAs<Image>(eval.evaluate(PortRef{"read", "image"})) == gradient(8, 4, 1.0f));
        QVERIFY(!eval.runs()[0].cached);
    }

    void imageWritePassesThroughAndWritesNothing() {
        const fs::path folder = dir() / "passthrough";
        fs::create_directories(folder);
        const std::string file = (folder / "in.exr").string();
        writeImageFile(gradient(4, 4), file);
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.addNode("io.image_write", "write");
        g.setParam("read", "file", file);
        g.connect({"read", "image"}, {"write", "image"});
        QVERIFY(g.defOf("write").isOutput);
        QCOMPARE(g.outputs(), (std::vector<PortRef>{PortRef{"write", "image"}}));
        ValueCache cache;
        Evaluator eval(g, cache);
        const DataPtr read = eval.evaluate(PortRef{"read", "image"});
        const DataPtr written = eval.evaluate(PortRef{"write", "image"});
        QCOMPARE(written.get(), read.get());  // the same value, not a copy
        QCOMPARE(filesUnder(folder), std::vector<std::string>{"in.exr"});  // compute wrote nothing
    }

    void writeOutputNodesWritesExpandedNames() {
        const fs::path out = dir() / "out";
        const std::string file = (dir() / "source.exr").string();
        const Image img = gradient(8, 4);
        writeImageFile(img, file, {ImageWriteOptions::Depth::Float});
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        g.addNode("io.image_write", "height");  // default pattern {graph}_{node}.exr, half
        g.addNode("io.image_write", "albedo");
        g.addNode("io.image_write", "full");
        g.setName("albedo", "Albedo map");
        g.setParam("albedo", "filename", std::string("maps/{name}_{graph}.png"));
        g.setParam("albedo", "depth", std::string("8"));
        g.setParam("full", "filename", std::string("{node}.exr"));
        g.setParam("full", "depth", std::string("float"));
        for (const char* n : {"height", "albedo", "full"})
            g.connect({"read", "image"}, {n, "image"});

        ValueCache cache;
        Evaluator eval(g, cache);
        const auto written = writeOutputNodes(eval, g, out, "leather");
        QCOMPARE(written.size(), size_t(3));
        QCOMPARE(written[0].node, std::string("height"));
        QCOMPARE(written[0].port, std::string("image"));
        QCOMPARE(written[0].file, (out / "leather_height.exr").string());
        QCOMPARE(written[1].file, (out / "maps" / "Albedo map_leather.png").string());
        QCOMPARE(written[2].file, (out / "full.exr").string());
        QCOMPARE(filesUnder(out), (std::vector<std::string>{"full.exr", "leather_height.exr",
                                                            "maps/Albedo map_leather.png"}));

        // Contents: half (values exact in half), 8-bit quantised, float bit-exact.
        QVERIFY(readImageFile(written[0].file) == img);
        {
            Imf::InputFile f(written[0].file.c_str());
            QCOMPARE(f.header().channels().findChannel("R")->type, Imf::HALF);
            Imf::InputFile full(written[2].file.c_str());
            QCOMPARE(full.header().channels().findChannel("R")->type, Imf::FLOAT);
        }
        const Image png = readImageFile(written[1].file);
        QVERIFY(png.sameShape(img));
        for (size_t i = 0; i < img.pixels().size(); ++i)
            QCOMPARE(png.pixels()[i], float(std::lround(img.pixels()[i] * 255.0f)) / 255.0f);
        QVERIFY(readImageFile(written[2].file) == img);
    }

    void srgbPreviewsAreEncodedAndExrRefusesIt() {
        const fs::path out = dir() / "srgb";
        const std::string file = (dir() / "linear.exr").string();
        Image img(3, 1, {"Y"});
        img.at(0, 0) = 0.0f;
        img.at(1, 0) = 0.5f;
        img.at(2, 0) = 1.0f;
        writeImageFile(img, file, {ImageWriteOptions::Depth::Float});
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.setParam("read", "file", file);
        g.addNode("io.image_write", "preview");
        g.setParam("preview", "filename", std::string("preview.png"));
        g.setParam("preview", "depth", std::string("16"));
        g.setParam("preview", "colorspace", std::string("srgb"));
        g.connect({"read", "image"}, {"preview", "image"});
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto written = writeOutputNodes(eval, g, out, "g");
        const Image png = readImageFile(written.at(0).file);
        // sRGB(0.5) = 1.055·0.5^(1/2.4) − 0.055 = 0.735357…, quantised to 16 bits.
        QCOMPARE(png.at(0, 0), 0.0f);
        QVERIFY(std::abs(png.at(1, 0) - 0.7353570f) < 1.0f / 65535.0f);
        QCOMPARE(png.at(2, 0), 1.0f);
        // Reading it back with sRGB decoding returns the linear value.
        Image decoded = png;
        decodeSrgbInPlace(decoded);
        QVERIFY(std::abs(decoded.at(1, 0) - 0.5f) < 1e-4f);
        g.setParam("preview", "filename", std::string("preview.exr"));
        g.setParam("preview", "depth", std::string("auto"));
        const std::string e = errorOf([&] { writeOutputNodes(eval, g, out, "g"); });
        QVERIFY2(e.find("EXR files hold linear values") != std::string::npos, e.c_str());
    }

    void sitesWriteAlsoWritesAnSvgWithCracks() {
        NodeRegistry all;
        registerBuiltinNodes(all);
        const fs::path out = dir() / "svg";
        Graph g(all);
        g.addNode("sites.polyline", "sites");
        g.setParam("sites", "count", 12ll);
        g.addNode("crack.voronoi", "crack");
        g.setParam("crack", "resolution", 64ll);
        g.connect({"sites", "sites"}, {"crack", "sites"});
        g.addNode("io.sites_write", "out");
        g.setParam("out", "filename", std::string("{graph}_sites.json"));
        g.setParam("out", "svg", true);
        g.connect({"sites", "sites"}, {"out", "sites"});
        g.connect({"crack", "cell_id"}, {"out", "cells"});
        ValueCache cache;
        Evaluator eval(g, cache);
        const auto written = writeOutputNodes(eval, g, out, "pattern");
        QCOMPARE(written.size(), size_t(2));
        QCOMPARE(written[0].file, (out / "pattern_sites.json").string());
        QCOMPARE(written[1].file, (out / "pattern_sites.svg").string());
        QCOMPARE(readSiteSetJson(written[0].file).size(), size_t(12));
        const std::string svg = readFile(written[1].file);
        QVERIFY(svg.find("class=\"cracks\"") != std::string::npos);
        int polylines = 0;
        for (size_t p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++polylines;
        QCOMPARE(polylines, 12);
        // Without svg only the JSON is written.
        g.setParam("out", "svg", false);
        Evaluator again(g, cache);
        QCOMPARE(writeOutputNodes(again, g, dir() / "svg2", "pattern").size(), size_t(1));
    }

    void unsafePatternsAreRefused_data() {
        QTest::addColumn<QString>("pattern");
        QTest::addColumn<QString>("expected");
        QTest::newRow("dotdot") << "../escape.exr"
                                << "..";
        QTest::newRow("inner dotdot") << "maps/../../escape.exr"
                                      << "..";
        QTest::newRow("absolute") << "/tmp/mesograph_escape.exr"
                                  << "absolute";
        QTest::newRow("unknown placeholder") << "{colour}.exr"
                                             << "{colour}";
        QTest::newRow("unclosed") << "{graph.exr"
                                  << "'{'";
        QTest::newRow("empty") << ""
                               << "no file name";
    }
    void unsafePatternsAreRefused() {
        QFETCH(QString, pattern);
        QFETCH(QString, expected);
        const fs::path out = dir() / "refused";
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.addNode("io.image_write", "w");
        g.setParam("read", "file", (dir() / "does-not-matter.exr").string());
        g.setParam("w", "filename", pattern.toStdString());
        g.connect({"read", "image"}, {"w", "image"});
        ValueCache cache;
        Evaluator eval(g, cache);
        const std::string msg = errorOf([&] { writeOutputNodes(eval, g, out, "g"); });
        QVERIFY2(msg.find(expected.toStdString()) != std::string::npos &&
                     msg.find("'w'") != std::string::npos,
                 msg.c_str());
        QVERIFY(eval.runs().empty());  // refused before evaluating anything
        QVERIFY(!fs::exists(out));
        QVERIFY(!fs::exists(dir().parent_path() / "escape.exr"));
        QVERIFY(!fs::exists("/tmp/mesograph_escape.exr"));
    }

    void nodeNamesCannotEscapeThroughPlaceholders() {
        Graph g(registry);
        g.addNode("io.image_write", "w");
        g.setName("w", "../../etc/x");
        const fs::path p = expandOutputPattern("{name}.exr", "a/b", g.node("w"));
        QCOMPARE(p.string(), std::string(".._.._etc_x.exr"));
        QCOMPARE(expandOutputPattern("{graph}_{node}.exr", "a/b", g.node("w")).string(),
                 std::string("a_b_w.exr"));
    }

    void twoNodesWritingOneFileAreRefused() {
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.addNode("io.image_write", "a");
        g.addNode("io.image_write", "b");
        g.setParam("a", "filename", std::string("same.exr"));
        g.setParam("b", "filename", std::string("same.exr"));
        ValueCache cache;
        Evaluator eval(g, cache);
        const std::string msg = errorOf([&] { writeOutputNodes(eval, g, dir() / "dup", "g"); });
        QVERIFY2(msg.find("'a'") != std::string::npos && msg.find("'b'") != std::string::npos &&
                     msg.find("same.exr") != std::string::npos,
                 msg.c_str());
    }

    void failedEvaluationCarriesTheEvaluatorsMessage() {
        const std::string missing = (dir() / "absent.exr").string();
        Graph g(registry);
        g.addNode("io.image_read", "read");
        g.addNode("io.image_write", "w");
        g.setParam("read", "file", missing);
        g.connect({"read", "image"}, {"w", "image"});
        ValueCache cache;
        Evaluator eval(g, cache);
        const std::string msg = errorOf([&] { writeOutputNodes(eval, g, dir() / "failed", "g"); });
        QVERIFY2(msg.find("'w'") != std::string::npos && msg.find(missing) != std::string::npos,
                 msg.c_str());
        QVERIFY(!fs::exists(dir() / "failed" / "g_w.exr"));
    }

    void writeDataFileWritesImagesAndSiteSets() {
        const auto image = std::make_shared<const Image>(gradient(4, 2));
        const std::string exr = (dir() / "port.exr").string();
        writeDataFile(image, exr);
        QVERIFY(readImageFile(exr) == *image);
        {
            Imf::InputFile f(exr.c_str());
            QCOMPARE(f.header().channels().findChannel("G")->type, Imf::HALF);  // .exr default
        }
        const std::string png = (dir() / "port.png").string();
        writeDataFile(image, png);
        const Image back = readImageFile(png);
        for (size_t i = 0; i < back.pixels().size(); ++i)
            QCOMPARE(back.pixels()[i],
                     float(std::lround(image->pixels()[i] * 65535.0f)) / 65535.0f);

        std::vector<Site> sites(2);
        sites[0].id = 3;
        sites[0].vertices = {{0.25f, 0.5f}};
        sites[1].id = 9;
        sites[1].vertices = {{0.1f, 0.2f}, {0.3f, 0.4f}};
        sites[1].depth = 0.5f;
        const auto siteSet = std::make_shared<const SiteSet>(sites);
        const std::string json = (dir() / "sites.json").string();
        writeDataFile(siteSet, json);
        QVERIFY(readSiteSetJson(json) == *siteSet);

        const std::string wrongExt = (dir() / "sites.exr").string();
        QVERIFY(errorOf([&] { writeDataFile(siteSet, wrongExt); }).find(".json") !=
                std::string::npos);
        QVERIFY(!fs::exists(wrongExt));
    }

    void writeDataFileRefusesOtherTypes() {
        const auto coords = std::make_shared<const CoordMap>(2, 2, 4, 4);
        const std::string file = (dir() / "coords.exr").string();
        const std::string msg = errorOf([&] { writeDataFile(coords, file); });
        QVERIFY2(msg.find("writing coords values is not supported yet") != std::string::npos &&
                     msg.find(file) != std::string::npos,
                 msg.c_str());
        QVERIFY(!errorOf([&] { writeDataFile(nullptr, file); }).empty());
        QVERIFY(!fs::exists(file));
    }

    void defaultExtensions() {
        QCOMPARE(defaultExtension(PortType::Image), std::string(".exr"));
        QCOMPARE(defaultExtension(PortType::SiteSet), std::string(".json"));
        QCOMPARE(defaultExtension(PortType::Btf), std::string(".mgbtf"));
        QCOMPARE(defaultExtension(PortType::BtfDatabase), std::string(".mgbtf"));
    }
};

QTEST_GUILESS_MAIN(TestIoNodes)
#include "test_io_nodes.moc"
