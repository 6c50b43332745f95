// btf.reconstruct: Frankot–Chellappa on analytic gradients, photometric stereo on flat and
// synthetic BTFs with ground truth (Lambert and glossy GGX, small and Bonn-81 light sets,
// smooth bumps and Voronoi cracks), the generic Btf path, determinism, errors, the node.
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/btf/reconstruct.h"
#include "nodes/io/image_file.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

const double kPi = std::numbers::pi;

// Smooth periodic bumps in [-1.5, 1.5] (heightfield units).
Image bumpField(int n) {
    Image img = Image::single(n, n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double u = 2 * kPi * x / n, v = 2 * kPi * y / n;
            img.at(x, y) = float(std::sin(2 * u) * std::cos(3 * v) + 0.5 * std::cos(u + 2 * v));
        }
    return img;
}

// A leather-like crack pattern from the procedural model (texels of height).
Image crackField(int n) {
    PolylineSiteParams sp;
    sp.count = 24;
    sp.length = 0.08f;
    SiteSet sites = generatePolylineSites(sp, nullptr, 11);
    CrackParams cp;
    cp.resolution = n;
    cp.crackWidth = 0.25f;
    cp.depth = 1.5f;
    cp.bulge = 1.0f;
    return computeVoronoiCracks(sites, cp).height;
}

// The acquisition's own normals: central differences of the scaled heightfield.
glm::vec3 trueNormal(const Image& h, float depth, int x, int y) {
    return glm::normalize(glm::vec3(-0.5f * depth * (h.atWrapped(x + 1, y) - h.atWrapped(x - 1, y)),
                                    -0.5f * depth * (h.atWrapped(x, y + 1) - h.atWrapped(x, y - 1)),
                                    1.0f));
}

AngularSampling frontalOnly() {
    return AngularSampling{{glm::vec3(0, 0, 1)}};
}

struct Accuracy {
    double pearson = 0, medianNormalDeg = 0, p90NormalDeg = 0, stdRatio = 0, albedoMedianErr = 0;
};

Accuracy measure(const Image& truth, float depth, const MesostructureReconstruction& r,
                 float albedo) {
    const int w = truth.width(), h = truth.height();
    const size_t n = truth.pixelCount();
    double mt = 0, mr = 0;
    for (size_t i = 0; i < n; ++i) mt += truth.channel(0)[i] * depth, mr += r.height.channel(0)[i];
    mt /= n, mr /= n;
    double stt = 0, srr = 0, str = 0;
    for (size_t i = 0; i < n; ++i) {
        double a = truth.channel(0)[i] * depth - mt, b = r.height.channel(0)[i] - mr;
        stt += a * a, srr += b * b, str += a * b;
    }
    Accuracy acc;
    acc.pearson = str / std::sqrt(stt * srr);
    acc.stdRatio = std::sqrt(srr / stt);
    std::vector<double> angles, albedoErr;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::vec3 t = trueNormal(truth, depth, x, y);
            glm::vec3 e(r.normals.at(x, y, 0), r.normals.at(x, y, 1), r.normals.at(x, y, 2));
            angles.push_back(std::acos(std::clamp(double(glm::dot(t, e)), -1.0, 1.0)) * 180 / kPi);
            albedoErr.push_back(std::abs(r.albedo.at(x, y, 1) - albedo));
        }
    std::sort(angles.begin(), angles.end());
    std::sort(albedoErr.begin(), albedoErr.end());
    acc.medianNormalDeg = angles[angles.size() / 2];
    acc.p90NormalDeg = angles[angles.size() * 9 / 10];
    acc.albedoMedianErr = albedoErr[albedoErr.size() / 2];
    return acc;
}

// Forwards value() only, so reconstruct takes its generic (virtual) path.
class ForwardingBtf final : public Btf {
public:
    explicit ForwardingBtf(const Btf& b) : b_(b) {}
    int width() const override { return b_.width(); }
    int height() const override { return b_.height(); }
    const AngularSampling& lights() const override { return b_.lights(); }
    const AngularSampling& views() const override { return b_.views(); }
    glm::vec3 value(int x, int y, int l, int v) const override { return b_.value(x, y, l, v); }
    size_t memoryBytes() const override { return 0; }
    uint64_t contentHash() const override { return 1; }

private:
    const Btf& b_;
};

}  // namespace

class TestReconstruct : public QObject {
    Q_OBJECT
private slots:
    // The analytic gradient of a band-limited periodic function integrates back to it up to
    // a constant (non-square, so the axes cannot be mixed up).
    void frankotChellappaRecoversPeriodicFunction() {
        const int w = 48, h = 32;
        std::vector<float> p(w * h), q(w * h), f(w * h);
        double mean = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double a = 2 * kPi * 2 * x / w, b = 2 * kPi * y / h,
                       c = 2 * kPi * (x / double(w) + 3.0 * y / h);
                f[y * w + x] = float(3 * std::sin(a) * std::cos(b) + 0.7 * std::sin(c) + 5.0);
                p[y * w + x] = float(3 * std::cos(a) * std::cos(b) * 2 * kPi * 2 / w +
                                     0.7 * std::cos(c) * 2 * kPi / w);
                q[y * w + x] = float(-3 * std::sin(a) * std::sin(b) * 2 * kPi / h +
                                     0.7 * std::cos(c) * 2 * kPi * 3 / h);
                mean += f[y * w + x];
            }
        mean /= w * h;
        std::vector<float> z = integrateGradientsFrankotChellappa(p, q, w, h);
        double worst = 0, zMean = 0;
        for (int i = 0; i < w * h; ++i) {
            worst = std::max(worst, std::abs(z[i] - (f[i] - mean)));
            zMean += z[i];
        }
        qInfo("Frankot–Chellappa on an analytic gradient: max error %.2e (amplitude 3.7)", worst);
        QVERIFY2(worst < 1e-4, qPrintable(QString::number(worst)));
        QVERIFY(std::abs(zMean / (w * h)) < 1e-6);
        // A constant gradient is not periodic: it has no integrable part, the result is flat.
        std::vector<float> ramp(w * h, 0.25f), zero(w * h, 0.0f);
        z = integrateGradientsFrankotChellappa(ramp, zero, w, h);
        for (float v : z) QVERIFY(std::abs(v) < 1e-5);
        QVERIFY_THROWS_EXCEPTION(Error, integrateGradientsFrankotChellappa(p, q, w + 1, h));
    }

    // Normals of a tilted-plane-free periodic surface go through integrateNormals unchanged.
    void integrateNormalsMatchesGradients() {
        const int n = 32;
        Image nrm(n, n, {"x", "y", "z"});
        std::vector<float> p(n * n), q(n * n);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                double u = 2 * kPi * x / n, v = 2 * kPi * y / n;
                p[y * n + x] = float(0.4 * std::cos(u) * std::cos(v));
                q[y * n + x] = float(-0.4 * std::sin(u) * std::sin(v));
                glm::vec3 m = glm::normalize(glm::vec3(-p[y * n + x], -q[y * n + x], 1.0f));
                nrm.at(x, y, 0) = m.x, nrm.at(x, y, 1) = m.y, nrm.at(x, y, 2) = m.z;
            }
        Image z = integrateNormals(nrm);
        std::vector<float> ref = integrateGradientsFrankotChellappa(p, q, n, n);
        for (int i = 0; i < n * n; ++i) QVERIFY(std::abs(z.channel(0)[i] - ref[i]) < 1e-4);
        // 0.4 n/(2π) sin u cos v is the surface: amplitude 0.4·32/(2π) ≈ 2.04 texels.
        QVERIFY(std::abs(z.at(8, 0) - 0.4 * n / (2 * kPi)) < 1e-3);
    }

    // A flat Lambertian sample: normal (0,0,1), the albedo exactly (half-float storage), zero
    // height — with every light set and every rejection setting.
    void flatLambertIsExact() {
        Image flat = Image::single(8, 6, "height", 0.0f);
        AcquireParams ap;
        ap.brdf.model = BrdfModel::Lambert;
        ap.albedo = glm::vec3(0.6f, 0.3f, 0.9f);
        for (const AngularSampling& lights : {smallSampling(), bonn81Sampling()}) {
            BtfData btf = acquireBtf(flat, nullptr, ap, lights, frontalOnly());
            for (float low : {0.0f, 0.2f, 0.5f}) {
                ReconstructParams rp;
                rp.rejectLow = low;
                MesostructureReconstruction r = reconstructMesostructure(btf, rp);
                for (int y = 0; y < 6; ++y)
                    for (int x = 0; x < 8; ++x) {
                        QVERIFY(std::abs(r.normals.at(x, y, 2) - 1.0f) < 1e-5);
                        QVERIFY(std::abs(r.normals.at(x, y, 0)) < 2e-3);
                        QVERIFY(std::abs(r.albedo.at(x, y, 0) - 0.6f) < 2e-3);
                        QVERIFY(std::abs(r.albedo.at(x, y, 1) - 0.3f) < 2e-3);
                        QVERIFY(std::abs(r.albedo.at(x, y, 2) - 0.9f) < 2e-3);
                        QVERIFY(std::abs(r.height.at(x, y)) < 1e-3);
                    }
            }
        }
    }

    // Ground truth: Pearson correlation of the heights ≥ 0.9, median normal error ≤ 10°.
    void accuracyOnSyntheticBtf_data() {
        QTest::addColumn<QString>("field");
        QTest::addColumn<bool>("glossy");
        QTest::addColumn<bool>("bonn");
        QTest::addColumn<bool>("bounce");
        for (QString field : {"bumps", "cracks"})
            for (bool glossy : {false, true})
                for (bool bonn : {false, true})
                    QTest::newRow(qPrintable(field + (glossy ? " ggx" : " lambert") +
                                             (bonn ? " bonn81" : " small13")))
                        << field << glossy << bonn << false;
        // Inter-reflection lights the shadows a little: they are no longer exactly dark.
        QTest::newRow("cracks ggx bonn81 interreflection")
            << QString("cracks") << true << true << true;
    }
    void accuracyOnSyntheticBtf() {
        QFETCH(QString, field);
        QFETCH(bool, glossy);
        QFETCH(bool, bonn);
        QFETCH(bool, bounce);
        const int n = 64;
        const bool bumps = field == "bumps";
        const Image truth = bumps ? bumpField(n) : crackField(n);
        const float depth = bumps ? 4.0f : 3.0f;
        AcquireParams ap;
        ap.depth = depth;
        ap.albedo = glm::vec3(0.7f);
        ap.brdf.model = glossy ? BrdfModel::Ggx : BrdfModel::Lambert;
        ap.brdf.roughness = 0.3f;
        ap.brdf.specular = 0.04f;
        ap.interreflection = bounce;
        BtfData btf = acquireBtf(truth, nullptr, ap, bonn ? bonn81Sampling() : smallSampling(),
                                 frontalOnly());
        MesostructureReconstruction r = reconstructMesostructure(btf, {});
        Accuracy a = measure(truth, depth, r, 0.7f);
        qInfo(
            "%s %s %s%s: height Pearson %.4f (std ratio %.3f), normal error median %.2f deg, "
            "90th percentile %.2f deg, albedo median abs error %.4f",
            qPrintable(field), glossy ? "ggx(r0.3,F0 0.04)" : "lambert",
            bonn ? "bonn81" : "small13", bounce ? " +bounce" : "", a.pearson, a.stdRatio,
            a.medianNormalDeg, a.p90NormalDeg, a.albedoMedianErr);
        QVERIFY2(a.pearson >= 0.9, qPrintable(QString::number(a.pearson)));
        // Inter-reflection brightens concave regions under every light, so photometric
        // stereo sees them flatter (Nayar et al. 1991): the relief shrinks (std ratio ≈ 0.5)
        // and the normals tilt less; only the shape (correlation) is required there.
        if (!bounce)
            QVERIFY2(a.medianNormalDeg <= 10.0, qPrintable(QString::number(a.medianNormalDeg)));
        else
            QVERIFY2(a.medianNormalDeg <= 15.0, qPrintable(QString::number(a.medianNormalDeg)));
    }

    // Without rejection, cast shadows bias the normals: the robust selection must do better.
    void rejectionHelpsWithShadows() {
        const Image truth = crackField(64);
        AcquireParams ap;
        ap.depth = 1.0f;
        ap.brdf.model = BrdfModel::Ggx;
        ap.brdf.roughness = 0.3f;
        BtfData btf = acquireBtf(truth, nullptr, ap, bonn81Sampling(), frontalOnly());
        ReconstructParams plain;
        plain.rejectLow = plain.rejectHigh = plain.rejectDark = 0.0f;
        plain.refineIterations = 0;
        Accuracy a = measure(truth, 1.0f, reconstructMesostructure(btf, plain), 0.7f);
        Accuracy b = measure(truth, 1.0f, reconstructMesostructure(btf, {}), 0.7f);
        qInfo(
            "plain least squares: median %.2f deg, p90 %.2f deg; robust: median %.2f deg, "
            "p90 %.2f deg",
            a.medianNormalDeg, a.p90NormalDeg, b.medianNormalDeg, b.p90NormalDeg);
        QVERIFY(b.medianNormalDeg < a.medianNormalDeg);
        QVERIFY(b.p90NormalDeg < a.p90NormalDeg);
    }

    void genericBtfPathAndDeterminism() {
        const Image truth = bumpField(40);
        AcquireParams ap;
        ap.depth = 3.0f;
        BtfData btf = acquireBtf(truth, nullptr, ap, smallSampling(), smallSampling());
        setThreadCount(1);
        MesostructureReconstruction a = reconstructMesostructure(btf, {});
        setThreadCount(2);
        MesostructureReconstruction b = reconstructMesostructure(btf, {});
        MesostructureReconstruction c = reconstructMesostructure(ForwardingBtf(btf), {});
        QCOMPARE(a.view, 0);  // the small set's first direction is the zenith
        QVERIFY(a.height == b.height && a.normals == b.normals && a.albedo == b.albedo);
        QVERIFY(a.height == c.height && a.normals == c.normals && a.albedo == c.albedo);
        // Output scaling and normalisation.
        ReconstructParams scaled;
        scaled.heightScale = 2.5f;
        MesostructureReconstruction s = reconstructMesostructure(btf, scaled);
        for (size_t i = 0; i < a.height.pixelCount(); ++i)
            QCOMPARE(s.height.channel(0)[i], a.height.channel(0)[i] * 2.5f);
        ReconstructParams unit;
        unit.normalisation = HeightNormalisation::UnitRange;
        MesostructureReconstruction u = reconstructMesostructure(btf, unit);
        auto [lo, hi] =
            std::minmax_element(u.height.channel(0), u.height.channel(0) + u.height.pixelCount());
        QCOMPARE(*lo, 0.0f);
        QCOMPARE(*hi, 1.0f);
    }

    void badInputsGiveErrors() {
        BtfData btf = acquireBtf(Image::single(4, 4), nullptr, {}, smallSampling(), frontalOnly());
        ReconstructParams p;
        p.rejectLow = 0.5f;
        p.rejectHigh = 0.4f;  // 13 lights − 6 − 5 = 2 < 3
        QVERIFY_THROWS_EXCEPTION(Error, reconstructMesostructure(btf, p));
        p = {};
        p.rejectHigh = -0.1f;
        QVERIFY_THROWS_EXCEPTION(Error, reconstructMesostructure(btf, p));
        AngularSampling two{{glm::vec3(0, 0, 1), glm::normalize(glm::vec3(1, 0, 1))}};
        BtfData tiny = acquireBtf(Image::single(4, 4), nullptr, {}, two, frontalOnly());
        QVERIFY_THROWS_EXCEPTION(Error, reconstructMesostructure(tiny, {}));
    }

    void nodeMatchesTheAlgorithm() {
        QTemporaryDir dir;
        const std::string file = dir.filePath("h.exr").toStdString();
        const Image truth = bumpField(24);
        writeImageFile(truth, file, {ImageWriteOptions::Depth::Float});
        Graph g(builtinRegistry());
        g.addNode("io.image_read", "h");
        g.setParam("h", "file", file);
        g.addNode("btf.acquire", "a");
        g.setParam("a", "brdf", std::string("lambert"));
        g.setParam("a", "sampling", std::string("small"));
        g.setParam("a", "depth", 3.0);
        g.addNode("btf.reconstruct", "r");
        g.setParam("r", "heightScale", 2.0);
        g.connect(PortRef{"h", "image"}, PortRef{"a", "height"});
        g.connect(PortRef{"a", "btf"}, PortRef{"r", "btf"});
        ValueCache cache;
        Evaluator ev(g, cache);
        auto height = dataAs<Image>(ev.evaluate(PortRef{"r", "height"}));
        auto normals = dataAs<Image>(ev.evaluate(PortRef{"r", "normals"}));
        auto albedo = dataAs<Image>(ev.evaluate(PortRef{"r", "albedo"}));
        QVERIFY(height && normals && albedo);
        AcquireParams ap;
        ap.brdf.model = BrdfModel::Lambert;
        ap.depth = 3.0f;
        BtfData btf = acquireBtf(truth, nullptr, ap, smallSampling(), smallSampling());
        ReconstructParams rp;
        rp.heightScale = 2.0f;
        MesostructureReconstruction r = reconstructMesostructure(btf, rp);
        QVERIFY(*height == r.height);
        QVERIFY(*normals == r.normals);
        QVERIFY(*albedo == r.albedo);
        QCOMPARE(normals->channelCount(), 3);
        QCOMPARE(albedo->channelCount(), 3);
    }
};

QTEST_MAIN(TestReconstruct)
#include "test_reconstruct.moc"
