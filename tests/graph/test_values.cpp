// Value types: Image addressing and wrap sampling, SiteSet centroids, hashing, cache sizes.
#include <QtTest>

#include "graph/coord_map.h"
#include "graph/error.h"
#include "graph/hash.h"
#include "graph/image.h"
#include "graph/site_set.h"

using namespace mg;

class TestValues : public QObject {
    Q_OBJECT
private slots:
    void planarLayoutAndChannels() {
        Image img(3, 2, {"r", "g"});
        img.at(2, 1, 1) = 5.0f;
        QCOMPARE(img.pixels()[1 * 6 + 1 * 3 + 2], 5.0f);
        QCOMPARE(img.channel(1)[5], 5.0f);
        QCOMPARE(img.row(1, 1)[2], 5.0f);
        QCOMPARE(img.channelIndex("g"), 1);
        QCOMPARE(img.channelIndex("b"), -1);
        QVERIFY_THROWS_EXCEPTION(Error, Image(0, 4, {"h"}));
        QVERIFY_THROWS_EXCEPTION(Error, Image(4, 4, {}));
    }

    void wrapAddressing() {
        QCOMPARE(wrapIndex(-1, 5), 4);
        QCOMPARE(wrapIndex(5, 5), 0);
        QCOMPARE(wrapIndex(-11, 5), 4);
        Image img = Image::single(4, 3);
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x) img.at(x, y) = float(10 * y + x);
        QCOMPARE(img.atWrapped(-1, -1), 23.0f);
        QCOMPARE(img.atWrapped(4, 3), 0.0f);
        QCOMPARE(img.sampleWrapped(1.0f, 2.0f), 21.0f);                  // exact at pixels
        QCOMPARE(img.sampleWrapped(1.5f, 0.0f), 1.5f);                   // linear between
        QCOMPARE(img.sampleWrapped(3.5f, 0.0f), 0.5f * 3.0f + 0.5f * 0.0f);  // across the seam
        QCOMPARE(img.sampleWrapped(-0.5f, 0.0f), img.sampleWrapped(3.5f, 0.0f));
    }

    void contentHashFollowsContent() {
        Image a = Image::single(4, 4, "h", 1.0f), b = a;
        QCOMPARE(a.contentHash(), b.contentHash());
        b.at(3, 3) = 1.0001f;
        QVERIFY(a.contentHash() != b.contentHash());
        Image c = a;
        c.setChannelName(0, "other");
        QVERIFY(a.contentHash() != c.contentHash());
        QCOMPARE(Hasher().add(2.0f).value(), Hasher().add(2.0).value());
        QCOMPARE(Hasher().add(0.0).value(), Hasher().add(-0.0).value());
        QVERIFY(Hasher().add("ab").add("c").value() != Hasher().add("a").add("bc").value());
    }

    void siteCentroids() {
        Site point{1, {{0.25f, 0.75f}}};
        QCOMPARE(point.centroid(), glm::vec2(0.25f, 0.75f));
        Site line{2, {{0.0f, 0.5f}, {0.5f, 0.5f}}};
        QCOMPARE(line.centroid(), glm::vec2(0.25f, 0.5f));
        // Unequal segments: length-weighted.
        Site bent{3, {{0.1f, 0.1f}, {0.3f, 0.1f}, {0.3f, 0.5f}}};
        glm::vec2 c = bent.centroid();
        QVERIFY(std::abs(c.x - (0.2f * 0.2f + 0.3f * 0.4f) / 0.6f) < 1e-6f);
        QVERIFY(std::abs(c.y - (0.1f * 0.2f + 0.3f * 0.4f) / 0.6f) < 1e-6f);
        // A site crossing the border is stored unwrapped; its centroid wraps into the tile.
        Site crossing{4, {{0.9f, 0.5f}, {1.3f, 0.5f}}};
        QVERIFY(std::abs(crossing.centroid().x - 0.1f) < 1e-6f);
    }

    void coordMapPlanes() {
        CoordMap m(4, 2, 16, 16);
        m.u(3, 1) = 7;
        m.v(3, 1) = 9;
        m.material(3, 1) = 2;
        QCOMPARE(m.uPlane()[7], 7.0f);
        QCOMPARE(m.materialPlane()[7], 2);
        CoordMap n = m;
        QCOMPARE(m.contentHash(), n.contentHash());
        n.v(0, 0) = 1;
        QVERIFY(m.contentHash() != n.contentHash());
        QVERIFY(m.memoryBytes() >= 8 * 12);
    }
};

QTEST_GUILESS_MAIN(TestValues)
#include "test_values.moc"
