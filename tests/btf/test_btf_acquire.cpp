// Synthetic acquisition: analytic flat cases, energy, shadowing, parallax, inter-reflection,
// determinism, cancellation, and the btf.acquire / btf.source nodes.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/btf/btf_file.h"
#include "nodes/btf/btf_loader.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

const double kPi = std::numbers::pi;

// Independent GGX reference in double (flat surface, n = z).
double ggxReference(double albedo, double rough, double f0, glm::dvec3 wi, glm::dvec3 wo) {
    double a = rough * rough, a2 = a * a;
    glm::dvec3 h = glm::normalize(wi + wo);
    double D = a2 / (kPi * std::pow(h.z * h.z * (a2 - 1) + 1, 2));
    auto lambda = [&](double c) { return (-1 + std::sqrt(1 + a2 * (1 - c * c) / (c * c))) / 2; };
    double G = 1 / (1 + lambda(wi.z) + lambda(wo.z));
    double F = f0 + (1 - f0) * std::pow(1 - glm::dot(wo, h), 5);
    return albedo / kPi + D * G * F / (4 * wi.z * wo.z);
}

bool closeHalf(double got, double want) { return std::abs(got - want) <= 1e-3 * std::abs(want) + 1e-6; }

Image groove(int n, float depthTexels) {
    // A groove along y, 4 texels wide, `depthTexels` deep, centred at x = n/2.
    Image h = Image::single(n, n);
    for (int y = 0; y < n; ++y)
        for (int x = n / 2 - 2; x < n / 2 + 2; ++x) h.at(x, y) = -depthTexels;
    return h;
}

}  // namespace

class TestBtfAcquire : public QObject {
    Q_OBJECT
private slots:
    void flatLambertIsAlbedoOverPiTimesCosine() {
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        p.albedo = glm::vec3(1.0f, 0.5f, 0.25f);
        p.depth = 3.0f;
        Image flat = Image::single(4, 4, "height", 2.0f);
        BtfData btf = acquireBtf(flat, nullptr, p, bonn81Sampling(), bonn81Sampling());
        for (int v = 0; v < 81; ++v)
            for (int l = 0; l < 81; ++l) {
                double cosL = btf.lights().directions[l].z;
                glm::vec3 c = btf.value(3, 1, l, v);
                QVERIFY(closeHalf(c.x, cosL / kPi));
                QVERIFY(closeHalf(c.y, 0.5 * cosL / kPi));
                QVERIFY(closeHalf(c.z, 0.25 * cosL / kPi));
            }
    }

    void energySanityWhiteLambertAtNormalIncidence() {
        // Albedo 1, frontal light: radiance 1/π = 0.3183099 towards every view, so the exitance
        // ∫ L cosθ dω = 1 equals the unit irradiance (all light reflected, none created).
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        p.albedo = glm::vec3(1.0f);
        BtfData btf = acquireBtf(Image::single(2, 2), nullptr, p, bonn81Sampling(), bonn81Sampling());
        double exitance = 0;
        for (int v = 0; v < 81; ++v) {
            QVERIFY(closeHalf(btf.value(0, 0, 0, v).y, 1 / kPi));
            exitance += btf.value(0, 0, 0, v).y;
        }
        exitance = exitance / 81 * kPi;  // constant radiance: mean × ∫ cosθ dω = mean × π
        QVERIFY(std::abs(exitance - 1.0) < 1e-3);
    }

    void flatGgxMatchesTheAnalyticBrdf() {
        AcquireParams p;
        p.brdf = {BrdfModel::Ggx, 0.5f, 0.2f, glm::vec3(1.0f)};
        p.albedo = glm::vec3(0.3f);
        BtfData btf = acquireBtf(Image::single(3, 3, "height", -1.0f), nullptr, p,
                                 bonn81Sampling(), smallSampling());
        for (int v = 0; v < 13; ++v)
            for (int l = 0; l < 81; ++l) {
                glm::dvec3 wi = btf.lights().directions[l], wo = btf.views().directions[v];
                double want = ggxReference(0.3, 0.5, 0.2, wi, wo) * wi.z;
                QVERIFY2(closeHalf(btf.value(1, 2, l, v).x, want),
                         qPrintable(QString("l %1 v %2: %3 vs %4").arg(l).arg(v).arg(btf.value(1, 2, l, v).x).arg(want)));
            }
    }

    void deepGrooveShadowsWhatTheFlatCaseLights() {
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        const int n = 16;
        BtfData g = acquireBtf(groove(n, 8.0f), nullptr, p, bonn81Sampling(), bonn81Sampling());
        BtfData f = acquireBtf(Image::single(n, n), nullptr, p, bonn81Sampling(), bonn81Sampling());
        // Groove bottom centre, frontal view, light at 60° across the groove (φ = 0): the
        // 2-texel half-width against 8 texels of wall blocks it; flat it is lit (cos 60° / π · ρ).
        const int l60 = 1 + 6 + 12 + 18;  // first direction of the 60° ring, φ = 0
        QVERIFY(std::abs(bonn81Sampling().directions[l60].z - 0.5f) < 1e-6f);
        QVERIFY(closeHalf(f.value(n / 2, 5, l60, 0).x, 0.8 * 0.5 / kPi));
        QCOMPARE(g.value(n / 2, 5, l60, 0).x, 0.0f);
        // Frontal light still reaches the bottom.
        QVERIFY(closeHalf(g.value(n / 2, 5, 0, 0).x, 0.8 / kPi));
        // Light along the groove (φ = 90°) is not blocked.
        const int l60along = l60 + 5;  // 60° ring has 20 azimuths: index 5 is φ = 90°
        QVERIFY(closeHalf(g.value(n / 2, 5, l60along, 0).x, 0.8 * 0.5 / kPi));
        // Overall, the groove has many zero values the flat field lacks.
        int zerosG = 0, zerosF = 0;
        for (int l = 0; l < 81; ++l) {
            zerosG += g.value(n / 2, 3, l, 0).x == 0.0f;
            zerosF += f.value(n / 2, 3, l, 0).x == 0.0f;
        }
        QCOMPARE(zerosF, 0);
        QVERIFY(zerosG > 20);
    }

    void viewRaysLookIntoHolesWithParallax() {
        // Albedo: red on the groove floor, green on top. Frontal view at the groove centre sees
        // the floor; at 75° across the groove the ray hits the far wall or the top instead.
        const int n = 16;
        Image h = groove(n, 8.0f);
        Image albedo(n, n, {"R", "G", "B"});
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                bool floor = h.at(x, y) < 0;
                albedo.at(x, y, 0) = floor ? 1.0f : 0.0f;
                albedo.at(x, y, 1) = floor ? 0.0f : 1.0f;
            }
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        p.shadows = false;
        BtfData btf = acquireBtf(h, &albedo, p, smallSampling(), bonn81Sampling());
        glm::vec3 frontal = btf.value(n / 2, 4, 0, 0);
        QVERIFY(frontal.x > 0.3f && frontal.y == 0.0f);
        const int v75 = 81 - 24;  // 75°, φ = 0
        glm::vec3 grazing = btf.value(n / 2, 4, 0, v75);
        QVERIFY2(grazing.x < 0.05f, "a grazing view into a deep groove must not see its floor");
        // Texels are where view rays cross the mean-height plane (-2 here): at 75° the ray of
        // texel 13 enters the top surface 2·tan 75° = 7.5 texels further, at x = 20.5 ≡ 4.5, top.
        QVERIFY(btf.value(13, 4, 0, v75).x == 0.0f && btf.value(13, 4, 0, v75).y > 0.0f);
        // ... while texel 2's ray passes over the top and meets the groove's near wall.
        QVERIFY(btf.value(2, 4, 0, v75).x > 0.0f);
    }

    void interreflectionOnlyAdds() {
        const int n = 16;
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        BtfData off = acquireBtf(groove(n, 4.0f), nullptr, p, smallSampling(), smallSampling());
        p.interreflection = true;
        BtfData on = acquireBtf(groove(n, 4.0f), nullptr, p, smallSampling(), smallSampling());
        bool someMore = false;
        for (int x = 0; x < n; ++x)
            for (int l = 0; l < 13; ++l) {
                float a = off.value(x, 3, l, 0).x, b = on.value(x, 3, l, 0).x;
                QVERIFY(b >= a);
                someMore |= b > a + 1e-3f;
            }
        QVERIFY(someMore);
        // A flat field has nothing to bounce from.
        BtfData flat = acquireBtf(Image::single(4, 4), nullptr, p, smallSampling(), smallSampling());
        QVERIFY(closeHalf(flat.value(1, 1, 0, 0).x, 0.8 / kPi));
    }

    void deterministicForAnyThreadCount() {
        Image h = Image::single(24, 20);
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 24; ++x)
                h.at(x, y) = 3.0f * std::sin(x * 0.7f) * std::cos(y * 0.45f);
        AcquireParams p;
        p.interreflection = true;
        setThreadCount(1);
        BtfData a = acquireBtf(h, nullptr, p, smallSampling(), bonn81Sampling());
        setThreadCount(2);
        BtfData b = acquireBtf(h, nullptr, p, smallSampling(), bonn81Sampling());
        QVERIFY(std::memcmp(a.values().data(), b.values().data(), a.values().size() * 2) == 0);
    }

    void cancellationAndBadInput() {
        CancelToken token;
        token.cancel();
        QVERIFY_THROWS_EXCEPTION(Cancelled, acquireBtf(Image::single(64, 64), nullptr, {}, smallSampling(),
                                                       smallSampling(), &token));
        Image wrongSize(3, 3, {"R", "G", "B"});
        QVERIFY_THROWS_EXCEPTION(Error, acquireBtf(Image::single(4, 4), &wrongSize, {}, smallSampling(), smallSampling()));
        AcquireParams p;
        p.depth = -1;
        QVERIFY_THROWS_EXCEPTION(Error, acquireBtf(Image::single(4, 4), nullptr, p, smallSampling(), smallSampling()));
    }

    void nodesAcquireAndLoad() {
        const NodeRegistry& reg = builtinRegistry();
        QVERIFY(reg.find("btf.acquire") && reg.find("btf.source"));
        QTemporaryDir dir;
        std::string file = dir.filePath("n.mgbtf").toStdString();
        std::string heightFile = dir.filePath("h.exr").toStdString();
        writeImageFile(groove(8, 2.0f), heightFile, {ImageWriteOptions::Depth::Float});
        AcquireParams p;
        p.brdf.model = BrdfModel::Lambert;
        writeMgbtf(file, acquireBtf(groove(8, 2.0f), nullptr, p, smallSampling(), smallSampling()));
        {
            // io.image_read → btf.acquire gives the same BTF as the algorithm called directly.
            Graph g(reg);
            g.addNode("io.image_read", "h");
            g.setParam("h", "file", heightFile);
            g.addNode("btf.acquire", "acq");
            g.setParam("acq", "brdf", std::string("lambert"));
            g.setParam("acq", "sampling", std::string("small"));
            g.connect(PortRef{"h", "image"}, PortRef{"acq", "height"});
            ValueCache cache;
            Evaluator ev(g, cache);
            auto btf = dataAs<Btf>(ev.evaluate(PortRef{"acq", "btf"}));
            QVERIFY(btf);
            QCOMPARE(hashBtfContent(*btf), hashBtfContent(*loadBtf(file)));
        }
        Graph g(reg);
        std::string src = g.addNode("btf.source", "src");
        g.setParam(src, "file", file);
        ValueCache cache;
        Evaluator ev(g, cache);
        auto btf = dataAs<Btf>(ev.evaluate(PortRef{src, "btf"}));
        auto preview = dataAs<Image>(ev.evaluate(PortRef{src, "preview"}));
        QVERIFY(btf && preview);
        QCOMPARE(btf->width(), 8);
        QCOMPARE(preview->channelCount(), 3);
        QCOMPARE(preview->at(4, 2, 0), btf->value(4, 2, 0, 0).x);
        QVERIFY(closeHalf(preview->at(4, 2, 1), 0.8 / kPi));
        g.setParam(src, "file", dir.filePath("missing.mgbtf").toStdString());
        Evaluator ev2(g, cache);
        NodeResult r = ev2.evaluate(src);
        QVERIFY(!r.ok());
        QVERIFY(r.error.find("missing.mgbtf") != std::string::npos);
    }
};

QTEST_MAIN(TestBtfAcquire)
#include "test_btf_acquire.moc"
