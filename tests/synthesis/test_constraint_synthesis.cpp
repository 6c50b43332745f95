// Constraint synthesis: valid coordinates, self-reproduction, guidance against unconstrained
// synthesis, determinism across thread counts, the window kernels' bound pruning against the
// exhaustive scan, the kernels for fixed k and the processor against the generic reference,
// the compact kernel's half-float runtime vectors, tiling (wrap seam vs interior), the disk cache
// (round trip, corrupted files rejected and rebuilt), the node (outputs, cancellation leaves no
// cache entry) and the synthesized BTF view.
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <Imath/half.h>

#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "graph/parallel.h"
#include "nodes/btf/acquire.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"
#include "nodes/synthesis/jitter.h"
#include "nodes/synthesis/synthesis_pipeline.h"
#include "nodes/synthesis/synthesized_btf.h"

using namespace mg;

namespace {

const double kPi = 3.14159265358979323846;

// A tileable heightfield with cells of varying size: sums of periodic bumps.
Image bumpyField(int w, int h, int seed) {
    Image img = Image::single(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double u = double(x) / w, v = double(y) / h;
            double s = 0;
            for (int i = 0; i < 6; ++i) {
                const int fx = 2 + (seed * 7 + i * 3) % 5, fy = 2 + (seed * 5 + i * 2) % 4;
                const double phase = 0.7 * i + seed;
                s += std::pow(std::abs(std::sin(kPi * (fx * u + 0.3 * i) + phase) *
                                       std::sin(kPi * (fy * v + 0.2 * i))),
                              3.0) /
                     (1 + i);
            }
            img.at(x, y) = float(4.0 * s);
        }
    return img;
}

// Height + finite-difference normals (4 channels): the synthesis must not care what they mean.
Image simpleFeatures(const Image& height) {
    const int w = height.width(), h = height.height();
    Image f(w, h, {"height", "normal.x", "normal.y", "normal.z"});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float dx = 0.5f * (height.atWrapped(x + 1, y) - height.atWrapped(x - 1, y));
            const float dy = 0.5f * (height.atWrapped(x, y + 1) - height.atWrapped(x, y - 1));
            const float n = std::sqrt(dx * dx + dy * dy + 1);
            f.at(x, y, 0) = height.at(x, y);
            f.at(x, y, 1) = -dx / n;
            f.at(x, y, 2) = -dy / n;
            f.at(x, y, 3) = 1 / n;
        }
    return f;
}

ConstraintSynthesisOptions options(SynthesisNeighbourhood mode) {
    ConstraintSynthesisOptions o;
    o.precompute.neighbourhood = mode;
    o.precompute.k = mode == SynthesisNeighbourhood::Compact ? 4 : 8;
    o.synthesis.correctionPasses = mode == SynthesisNeighbourhood::Compact ? 2 : 1;
    return o;
}

double mean(const Image& img) {
    double s = 0;
    for (float v : img.pixels()) s += v;
    return s / double(img.pixelCount());
}

// Fraction of horizontal neighbour pairs copied from horizontally adjacent source texels.
bool coherentPair(const CoordMap& c, int x0, int y0, int x1, int y1) {
    const int du = wrapIndex(int(c.u(x1, y1)) - int(c.u(x0, y0)), c.sourceWidth());
    const int dv = wrapIndex(int(c.v(x1, y1)) - int(c.v(x0, y0)), c.sourceHeight());
    return du == wrapIndex(x1 - x0, c.sourceWidth()) && dv == wrapIndex(y1 - y0, c.sourceHeight());
}

double coherentFraction(const CoordMap& c) {
    int ok = 0;
    for (int y = 0; y < c.height(); ++y)
        for (int x = 0; x < c.width(); ++x) ok += coherentPair(c, x, y, (x + 1) % c.width(), y);
    return double(ok) / double(c.width() * c.height());
}

struct Fixture {
    Image sourceHeight, targetHeight, sourceFeatures, targetFeatures;
    SynthesisSource source;
    Image targetAppearance;
};

// k: the k-coherence set size; dims: the appearance dimensions; 0 for the defaults.
Fixture makeFixture(SynthesisNeighbourhood mode, int size = 64, int k = 0, int dims = 0) {
    Fixture f;
    f.sourceHeight = bumpyField(size, size, 1);
    f.targetHeight = bumpyField(size, size, 4);
    f.sourceFeatures = simpleFeatures(f.sourceHeight);
    f.targetFeatures = simpleFeatures(f.targetHeight);
    ConstraintSynthesisOptions o = options(mode);
    if (k > 0) o.precompute.k = k;
    if (dims > 0) o.dims = dims;
    f.source = buildSynthesisSource(f.sourceFeatures, o);
    f.targetAppearance = projectNeighbourhoods(f.source.appearance, f.targetFeatures);
    return f;
}

}  // namespace

class TestConstraintSynthesis : public QObject {
    Q_OBJECT

    QTemporaryDir cacheDir_;

private slots:
    void initTestCase() {
        QVERIFY(cacheDir_.isValid());
        qputenv("XDG_CACHE_HOME", cacheDir_.path().toUtf8());
        setThreadCount(2);
    }

    void coordinatesIndexValidSourceTexels() {
        // 8 appearance dimensions fill one 8-float block per texel, 12 are padded to 16: the
        // kernels and the error's sum run over the padded width.
        for (auto mode : {SynthesisNeighbourhood::Compact, SynthesisNeighbourhood::Window5})
            for (int dims : {8, 12}) {
                const Fixture f = makeFixture(mode, 64, 0, dims);
                QCOMPARE(f.source.precompute.paddedDims, dims == 8 ? 8 : 16);
                // A target of another size than the source.
                Image target = simpleFeatures(bumpyField(48, 40, 3));
                const Image ta = projectNeighbourhoods(f.source.appearance, target);
                const SynthesisResult r =
                    synthesize(f.source.precompute, ta, options(mode).synthesis);
                QCOMPARE(r.coords.width(), 48);
                QCOMPARE(r.coords.height(), 40);
                QCOMPARE(r.coords.sourceWidth(), 64);
                for (int y = 0; y < 40; ++y)
                    for (int x = 0; x < 48; ++x) {
                        const float u = r.coords.u(x, y), v = r.coords.v(x, y);
                        QVERIFY(u >= 0 && u < 64 && v >= 0 && v < 64);
                        QCOMPARE(u, std::floor(u));
                        QCOMPARE(v, std::floor(v));
                        // The error image is the appearance distance at the chosen texel.
                        double s = 0;
                        for (int d = 0; d < ta.channelCount(); ++d) {
                            const double t =
                                ta.at(x, y, d) - f.source.sourceAppearance.at(int(u), int(v), d);
                            s += t * t;
                        }
                        QVERIFY(std::abs(r.guidanceError.at(x, y) - std::sqrt(s)) < 1e-3);
                    }
            }
    }

    void selfSynthesisReproducesTheSource() {
        // Each mode's default k (kernels with k fixed at compile time) and another k (the
        // kernels that read k at run time).
        for (auto [mode, k] : {std::pair{SynthesisNeighbourhood::Compact, 4},
                               std::pair{SynthesisNeighbourhood::Compact, 5},
                               std::pair{SynthesisNeighbourhood::Window5, 8},
                               std::pair{SynthesisNeighbourhood::Window5, 5}}) {
            const Fixture f = makeFixture(mode, 64, k);
            const SynthesisResult r =
                synthesize(f.source.precompute, f.source.sourceAppearance, options(mode).synthesis);
            const double spread = std::sqrt(f.source.appearance.eigenvalues[0]);
            QVERIFY2(mean(r.guidanceError) < 0.02 * spread,
                     qPrintable(QString("k %3: error %1, spread %2")
                                    .arg(mean(r.guidanceError))
                                    .arg(spread)
                                    .arg(k)));
            QVERIFY2(coherentFraction(r.coords) > 0.9,
                     qPrintable(QString("k %2: coherent %1").arg(coherentFraction(r.coords)).arg(k)));
            const Image h = lookupThroughCoords(f.sourceHeight, r.coords);
            double rms = 0;
            for (size_t i = 0; i < h.pixelCount(); ++i)
                rms += std::pow(h.pixels()[i] - f.sourceHeight.pixels()[i], 2);
            QVERIFY(std::sqrt(rms / double(h.pixelCount())) < 0.02);
        }
    }

    void guidanceBeatsUnconstrainedSynthesis() {
        for (auto mode : {SynthesisNeighbourhood::Compact, SynthesisNeighbourhood::Window5}) {
            const Fixture f = makeFixture(mode);
            SynthesisParams guided = options(mode).synthesis, free = guided;
            free.guidance = 0;
            const double eGuided =
                mean(synthesize(f.source.precompute, f.targetAppearance, guided).guidanceError);
            const double eFree =
                mean(synthesize(f.source.precompute, f.targetAppearance, free).guidanceError);
            QVERIFY2(eGuided < 0.5 * eFree,
                     qPrintable(QString("guided %1, free %2").arg(eGuided).arg(eFree)));
            // The heightfield follows the target: its correlation with the target is high.
            const SynthesisResult r = synthesize(f.source.precompute, f.targetAppearance, guided);
            const Image h = lookupThroughCoords(f.sourceHeight, r.coords);
            const double mh = mean(h), mt = mean(f.targetHeight);
            double sht = 0, shh = 0, stt = 0;
            for (size_t i = 0; i < h.pixelCount(); ++i) {
                const double a = h.pixels()[i] - mh, b = f.targetHeight.pixels()[i] - mt;
                sht += a * b;
                shh += a * a;
                stt += b * b;
            }
            QVERIFY2(sht / std::sqrt(shh * stt) > 0.8,
                     qPrintable(QString("correlation %1").arg(sht / std::sqrt(shh * stt))));
        }
    }

    void deterministicAcrossThreadCounts() {
        // Compact (2×2 lattice, in place) and 5×5 (3×3 lattice on a 64² torus: staged).
        for (auto mode : {SynthesisNeighbourhood::Compact, SynthesisNeighbourhood::Window5}) {
            setThreadCount(1);
            const Fixture a = makeFixture(mode);
            const SynthesisResult ra =
                synthesize(a.source.precompute, a.targetAppearance, options(mode).synthesis);
            setThreadCount(2);
            const Fixture b = makeFixture(mode);
            const SynthesisResult rb =
                synthesize(b.source.precompute, b.targetAppearance, options(mode).synthesis);
            QVERIFY(a.source.sourceAppearance == b.source.sourceAppearance);
            QVERIFY(a.source.precompute.levels[1].kCoherence ==
                    b.source.precompute.levels[1].kCoherence);
            QVERIFY(ra.coords.uPlane() == rb.coords.uPlane());
            QVERIFY(ra.coords.vPlane() == rb.coords.vPlane());
            QVERIFY(ra.guidanceError == rb.guidanceError);
            // Another seed gives another result.
            SynthesisParams other = options(mode).synthesis;
            other.seed = 99;
            const SynthesisResult rc = synthesize(b.source.precompute, b.targetAppearance, other);
            QVERIFY(rc.coords.uPlane() != rb.coords.uPlane());
        }
    }

    void boundPruningMatchesTheExhaustiveScan() {
        // The window kernels rule candidates out by a lower bound from the runtime projection;
        // the result must be the plain scan's (least distance, first on ties), also for loose
        // bounds (few runtime dimensions) and for sources with plateaus (many exact ties).
        for (bool plateaus : {false, true})
            for (auto mode : {SynthesisNeighbourhood::Window3, SynthesisNeighbourhood::Window5})
                for (auto [dims, k] : {std::pair{2, 8}, std::pair{8, 8}, std::pair{16, 8},
                                       std::pair{8, 5}}) {
                    Image source = bumpyField(48, 48, 1), target = bumpyField(48, 48, 4);
                    if (plateaus)
                        for (Image* img : {&source, &target})
                            for (float& v : img->pixels()) v = std::min(v, 0.6f);
                    ConstraintSynthesisOptions o = options(mode);
                    o.precompute.runtimeDims = dims;
                    o.precompute.k = k;
                    const SynthesisSource s = buildSynthesisSource(simpleFeatures(source), o);
                    const Image t = projectNeighbourhoods(s.appearance, simpleFeatures(target));
                    const SynthesisResult pruned = synthesize(s.precompute, t, o.synthesis);
                    o.synthesis.exhaustive = true;
                    const SynthesisResult full = synthesize(s.precompute, t, o.synthesis);
                    QVERIFY2(pruned.coords.uPlane() == full.coords.uPlane() &&
                                 pruned.coords.vPlane() == full.coords.vPlane(),
                             qPrintable(QString("plateaus %1, window %2, %3 dims, k %4")
                                            .arg(plateaus)
                                            .arg(mode == SynthesisNeighbourhood::Window3 ? 3 : 5)
                                            .arg(dims)
                                            .arg(k)));
                }
    }

    void runtimeHalvesMatchTheFloats() {
        // The kernels' half-float copy of each level's runtime vectors (the compact kernel's
        // candidates, the window kernels' bounds): the float vectors times a power of two that
        // puts the largest component in [2^13, 2^14), rounded to the nearest half; and the
        // largest vector norm, which sizes the window kernels' allowance for that rounding.
        for (const SynthesisNeighbourhood mode :
             {SynthesisNeighbourhood::Compact, SynthesisNeighbourhood::Window5}) {
            const Fixture f = makeFixture(mode, mode == SynthesisNeighbourhood::Compact ? 64 : 32);
            const int RP = f.source.precompute.runtimePaddedDims;
            for (const SynthesisLevel& level : f.source.precompute.levels) {
                QCOMPARE(level.runtimeHalf.size(), level.runtime.size());
                int exponent = 0;
                QCOMPARE(std::frexp(level.runtimeHalfScale, &exponent), 0.5f);
                float largest = 0, largestNorm2 = 0;
                for (size_t i = 0; i < level.runtime.size(); i += RP) {
                    float norm2 = 0;
                    for (int r = 0; r < RP; ++r) {
                        largest = std::max(largest, std::abs(level.runtime[i + r]));
                        norm2 += level.runtime[i + r] * level.runtime[i + r];
                    }
                    largestNorm2 = std::max(largestNorm2, norm2);
                }
                QVERIFY(largest * level.runtimeHalfScale >= 8192 &&
                        largest * level.runtimeHalfScale < 16384);
                QCOMPARE(level.maxRuntimeNorm, std::sqrt(largestNorm2));
                // The allowance the window kernels add to their bounds covers every vector's
                // rounding, and is not loose by more than the factor it promises (2 · 2^-11).
                float worst = 0;
                for (size_t i = 0; i < level.runtime.size(); i += RP) {
                    float error2 = 0;
                    for (int r = 0; r < RP; ++r) {
                        Imath::half h;
                        h.setBits(level.runtimeHalf[i + r]);
                        const float e = float(h) / level.runtimeHalfScale - level.runtime[i + r];
                        error2 += e * e;
                    }
                    worst = std::max(worst, std::sqrt(error2));
                }
                QVERIFY2(worst <= level.runtimeHalfError(),
                         qPrintable(QString("%1 > %2").arg(worst).arg(level.runtimeHalfError())));
                QVERIFY(level.runtimeHalfError() <= std::ldexp(level.maxRuntimeNorm, -9));
                for (size_t i = 0; i < level.runtime.size(); ++i) {
                    Imath::half h;
                    h.setBits(level.runtimeHalf[i]);
                    const float scaled = level.runtime[i] * level.runtimeHalfScale;
                    // Half spacing below |scaled|: 2^(floor(log2 |scaled|) − 10), at least 2^−24.
                    const float ulp = std::max(std::ldexp(1.0f, std::ilogb(scaled) - 10),
                                               std::ldexp(1.0f, -24));
                    QVERIFY2(std::abs(float(h) - scaled) <= 0.5f * ulp,
                             qPrintable(QString("%1 → %2").arg(scaled).arg(float(h))));
                }
            }
        }
    }

    void fixedKKernelsMatchTheGenericOnes() {
        // The default k of each mode runs kernels with k fixed at compile time, which skip
        // duplicate bases; the reference (`exhaustive`) runs the generic ones and evaluates
        // duplicates again. Same coordinates, bit for bit.
        for (auto mode : {SynthesisNeighbourhood::Compact, SynthesisNeighbourhood::Window5}) {
            const Fixture f = makeFixture(mode);
            SynthesisParams p = options(mode).synthesis;
            const SynthesisResult fixed = synthesize(f.source.precompute, f.targetAppearance, p);
            p.exhaustive = true;
            const SynthesisResult generic = synthesize(f.source.precompute, f.targetAppearance, p);
            QVERIFY(fixed.coords.uPlane() == generic.coords.uPlane());
            QVERIFY(fixed.coords.vPlane() == generic.coords.vPlane());
        }
    }

    // The synthesis skips a level's jitter when the offsets of the extreme bit patterns are
    // both 0, which is right only if the offset never decreases as the bits grow. Checked for
    // every bit pattern, against round(amplitude · ζ) in double precision too.
    void jitterOffsetsAreMonotoneAndBounded() {
        for (float amplitude : {0.0f, 0.3f, 0.6f, 1.2f, 2.4f, 38.4f}) {
            int previous = jitterOffset(amplitude, 0);
            for (uint64_t bits = 1; bits <= 0xFFFFFF; ++bits) {
                const int offset = jitterOffset(amplitude, bits);
                if (offset < previous)
                    QFAIL(qPrintable(QString("amplitude %1: offset falls at bits %2")
                                         .arg(amplitude).arg(bits)));
                previous = offset;
                if (bits % 4099 == 0) {
                    const double z = double(bits) / double(0xFFFFFF) * 2 - 1;
                    QVERIFY(std::abs(offset - std::floor(amplitude * z + 0.5)) <= 1);
                }
            }
            QCOMPARE(jitterOffset(amplitude, 0), int(std::floor(0.5 - amplitude)));
            QCOMPARE(jitterOffset(amplitude, 0xFFFFFF), int(std::floor(amplitude + 0.5)));
        }
        // The default jitter (0.3 of the spacing) moves nothing at the finest level.
        QCOMPARE(jitterOffset(0.3f, 0), 0);
        QCOMPARE(jitterOffset(0.3f, 0xFFFFFF), 0);
    }

    void seamIsNoWorseThanInterior() {
        // Unconstrained synthesis: only coherence holds the texture together, so a seam that
        // the algorithm did not treat as interior would show as incoherent pairs there.
        const Fixture f = makeFixture(SynthesisNeighbourhood::Compact, 64);
        SynthesisParams p = options(SynthesisNeighbourhood::Compact).synthesis;
        const Image target = simpleFeatures(bumpyField(128, 128, 2));
        const Image ta = projectNeighbourhoods(f.source.appearance, target);
        double seamCoherent = 0, interiorCoherent = 0, seamError = 0, interiorError = 0;
        int seamCount = 0, interiorCount = 0, runs = 0;
        for (float guidance : {0.0f, 0.8f})
            for (uint64_t seed : {1, 2, 3}) {
                p.guidance = guidance;
                p.seed = seed;
                const SynthesisResult r = synthesize(f.source.precompute, ta, p);
                ++runs;
                const int W = 128;
                for (int i = 0; i < W; ++i)
                    for (int j = 0; j < W; ++j) {
                        // pairs (j, i) → (j+1, i) and (i, j) → (i, j+1); j = W−1 crosses the seam
                        const double c = coherentPair(r.coords, j, i, (j + 1) % W, i) +
                                         coherentPair(r.coords, i, j, i, (j + 1) % W);
                        const double e = r.guidanceError.at(j, i) + r.guidanceError.at(i, j);
                        const bool seam = j == W - 1 || j == 0;
                        (seam ? seamCoherent : interiorCoherent) += c;
                        (seam ? seamError : interiorError) += e;
                        (seam ? seamCount : interiorCount) += 2;
                    }
            }
        seamCoherent /= seamCount;
        interiorCoherent /= interiorCount;
        seamError /= seamCount;
        interiorError /= interiorCount;
        QVERIFY2(seamCoherent > interiorCoherent - 0.06,
                 qPrintable(QString("seam %1 interior %2").arg(seamCoherent).arg(interiorCoherent)));
        QVERIFY2(seamError < interiorError * 1.15,
                 qPrintable(QString("seam %1 interior %2").arg(seamError).arg(interiorError)));
        QVERIFY(runs == 6 && interiorCoherent > 0.2);
    }

    void windowSourceRoundTripsWithItsBoundAxes() {
        // Window modes store twice the metric's runtime axes (for the lower bound): the cache
        // file keeps them, and a loaded source synthesizes exactly what the built one does.
        const Fixture f = makeFixture(SynthesisNeighbourhood::Window5, 32);
        QCOMPARE(f.source.precompute.runtimePaddedDims, 16);
        QCOMPARE(f.source.precompute.levels[0].runtimePca.dims, 16);
        const std::string bytes = serializeSynthesisSource(f.source, 77);
        const auto loaded = deserializeSynthesisSource(bytes, 77);
        QVERIFY(loaded.has_value());
        for (size_t l = 0; l < f.source.precompute.levels.size(); ++l) {
            QVERIFY(loaded->precompute.levels[l].runtime == f.source.precompute.levels[l].runtime);
            QVERIFY(loaded->precompute.levels[l].kCoherence ==
                    f.source.precompute.levels[l].kCoherence);
        }
        const auto params = options(SynthesisNeighbourhood::Window5).synthesis;
        const SynthesisResult a = synthesize(f.source.precompute, f.targetAppearance, params);
        const SynthesisResult b = synthesize(loaded->precompute, f.targetAppearance, params);
        QVERIFY(a.coords.uPlane() == b.coords.uPlane() && a.coords.vPlane() == b.coords.vPlane());
    }

    void diskCacheRoundTripAndCorruption() {
        clearSynthesisMemoryCache();
        const Image height = bumpyField(32, 32, 5);
        const Image features = simpleFeatures(height);
        const auto o = options(SynthesisNeighbourhood::Compact);
        const uint64_t key = 0x1234abcdULL;
        std::filesystem::remove(synthesisCachePath(key));
        int builds = 0;
        auto build = [&] {
            ++builds;
            return buildSynthesisSource(features, o);
        };
        SynthesisCacheOrigin origin;
        auto built = cachedSynthesisSource(key, build, &origin);
        QCOMPARE(int(origin), int(SynthesisCacheOrigin::Built));
        QVERIFY(std::filesystem::is_regular_file(synthesisCachePath(key)));
        auto again = cachedSynthesisSource(key, build, &origin);
        QCOMPARE(int(origin), int(SynthesisCacheOrigin::Memory));
        QCOMPARE(again.get(), built.get());

        clearSynthesisMemoryCache();
        auto loaded = cachedSynthesisSource(key, build, &origin);
        QCOMPARE(int(origin), int(SynthesisCacheOrigin::Disk));
        QCOMPARE(builds, 1);
        QCOMPARE(serializeSynthesisSource(*loaded, key), serializeSynthesisSource(*built, key));
        for (size_t l = 0; l < built->precompute.levels.size(); ++l) {
            QVERIFY(loaded->precompute.levels[l].appearance == built->precompute.levels[l].appearance);
            QVERIFY(loaded->precompute.levels[l].guidanceTable ==
                    built->precompute.levels[l].guidanceTable);
        }
        const Image target = projectNeighbourhoods(loaded->appearance, simpleFeatures(bumpyField(32, 32, 6)));
        QVERIFY(synthesize(loaded->precompute, target, o.synthesis).coords.uPlane() ==
                synthesize(built->precompute, target, o.synthesis).coords.uPlane());

        // Wrong key, truncation and a flipped payload byte are all rejected.
        const std::string bytes = readFile(synthesisCachePath(key));
        QVERIFY(deserializeSynthesisSource(bytes, key).has_value());
        QVERIFY(!deserializeSynthesisSource(bytes, key + 1).has_value());
        QVERIFY(!deserializeSynthesisSource(bytes.substr(0, bytes.size() - 5), key).has_value());
        std::string flipped = bytes;
        flipped[bytes.size() / 2] ^= 0x40;
        QVERIFY(!deserializeSynthesisSource(flipped, key).has_value());
        // A file of an older format version (after the 8-byte magic) is rebuilt, not read.
        std::string older = bytes;
        const uint32_t olderVersion = kSynthesisCacheVersion - 1;
        std::memcpy(older.data() + 8, &olderVersion, sizeof olderVersion);
        QVERIFY(!deserializeSynthesisSource(older, key).has_value());

        // A corrupted file on disk is rebuilt and replaced by a valid one.
        writeFileAtomic(synthesisCachePath(key), flipped);
        clearSynthesisMemoryCache();
        auto rebuilt = cachedSynthesisSource(key, build, &origin);
        QCOMPARE(int(origin), int(SynthesisCacheOrigin::Built));
        QCOMPARE(builds, 2);
        QVERIFY(deserializeSynthesisSource(readFile(synthesisCachePath(key)), key).has_value());
        QCOMPARE(serializeSynthesisSource(*rebuilt, key), bytes);
    }

    void nodeProducesCoordsErrorAndHeight() {
        clearSynthesisMemoryCache();
        const NodeRegistry& reg = builtinRegistry();
        QVERIFY(reg.find("synthesis.constraint"));
        QVERIFY(reg.find("synthesis.btf_view"));
        Graph g(reg);
        const std::string src = g.addNode("density.perlin", "src");
        const std::string tgt = g.addNode("density.perlin", "tgt");
        g.setParam(src, "size", 32LL);
        g.setParam(tgt, "size", 32LL);
        g.setParam(tgt, "seed", 5LL);
        const std::string syn = g.addNode("synthesis.constraint", "syn");
        g.setParam(syn, "azimuths", 8LL);
        g.connect({src, "density"}, {syn, "source_height"});
        g.connect({tgt, "density"}, {syn, "target_height"});
        ValueCache cache;
        Evaluator ev(g, cache);
        NodeResult r = ev.evaluate(syn);
        QVERIFY2(r.ok(), r.error.c_str());
        auto coords = dataAs<CoordMap>(r.outputs->ports.at("coords"));
        auto err = dataAs<Image>(r.outputs->ports.at("guidance_error"));
        auto height = dataAs<Image>(r.outputs->ports.at("height"));
        QVERIFY(coords && err && height);
        QCOMPARE(coords->width(), 32);
        QCOMPARE(coords->sourceWidth(), 32);
        auto srcHeight = dataAs<Image>(ev.evaluate(PortRef{src, "density"}));
        QVERIFY(lookupThroughCoords(*srcHeight, *coords) == *height);

        // Only one of the feature inputs connected is refused with a message.
        g.connect({src, "density"}, {syn, "source_features"});
        Evaluator ev2(g, cache);
        NodeResult bad = ev2.evaluate(syn);
        QVERIFY(!bad.ok());
        QVERIFY(bad.error.find("target_features") != std::string::npos);
    }

    void cancellationLeavesNoCacheEntry() {
        clearSynthesisMemoryCache();
        const std::filesystem::path dir = synthesisCacheDir();
        std::filesystem::remove_all(dir);
        const NodeRegistry& reg = builtinRegistry();
        Graph g(reg);
        const std::string src = g.addNode("density.perlin", "src");
        const std::string tgt = g.addNode("density.perlin", "tgt");
        g.setParam(src, "size", 64LL);
        g.setParam(src, "seed", 11LL);
        g.setParam(tgt, "size", 64LL);
        const std::string syn = g.addNode("synthesis.constraint", "syn");
        g.setParam(syn, "azimuths", 8LL);
        g.connect({src, "density"}, {syn, "source_height"});
        g.connect({tgt, "density"}, {syn, "target_height"});
        ValueCache cache;
        CancelToken cancel;
        EvalCallbacks callbacks;
        float lastProgress = 0;
        callbacks.progress = [&](const std::string& node, float f) {
            // Cancel in the middle of the source precomputation.
            if (node == syn && f > 0.2f && f < 0.6f) cancel.cancel();
            if (node == syn) lastProgress = f;
        };
        Evaluator ev(g, cache, cancel, callbacks);
        bool cancelled = false;
        try {
            ev.evaluate(syn);
        } catch (const Cancelled&) {
            cancelled = true;
        }
        QVERIFY(cancelled);
        QVERIFY(lastProgress < 0.6f);
        size_t files = 0;
        if (std::filesystem::exists(dir))
            for (auto& e : std::filesystem::directory_iterator(dir)) {
                (void)e;
                ++files;
            }
        QCOMPARE(files, size_t(0));  // no cache file, no temporary left behind

        // A fresh evaluation completes and leaves exactly one cache file.
        Evaluator ev2(g, cache);
        QVERIFY(ev2.evaluate(syn).ok());
        files = 0;
        for (auto& e : std::filesystem::directory_iterator(dir)) {
            QVERIFY(e.path().extension() == ".mgsyn");
            ++files;
        }
        QCOMPARE(files, size_t(1));
    }

    void synthesizedBtfIsAViewThroughTheCoords() {
        const Image height = bumpyField(16, 16, 2);
        AcquireParams ap;
        auto source = std::make_shared<const BtfData>(
            acquireBtf(height, nullptr, ap, smallSampling(), smallSampling()));
        auto coords = std::make_shared<CoordMap>(8, 12, 16, 16);
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 8; ++x) {
                coords->u(x, y) = float((x * 5 + y) % 16);
                coords->v(x, y) = float((y * 3 + 1) % 16);
            }
        const SynthesizedBtf view(coords, source);
        QCOMPARE(view.width(), 8);
        QCOMPARE(view.height(), 12);
        QVERIFY(view.lights() == source->lights());
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 8; ++x)
                for (int l = 0; l < int(source->lights().directions.size()); l += 3)
                    for (int v = 0; v < int(source->views().directions.size()); v += 4)
                        QVERIFY(view.value(x, y, l, v) ==
                                source->value((x * 5 + y) % 16, (y * 3 + 1) % 16, l, v));
        // Wrapping on the target torus.
        QVERIFY(view.value(-1, 12, 0, 0) == view.value(7, 0, 0, 0));
        // blend() is the source's blend at the mapped texels, also past the chunk of texels
        // it hands to the source at once (256) and for texels outside the target (wrapped).
        const int light[] = {0, 5}, view2[] = {3, 3};
        const float weight[] = {0.75f, 0.25f};
        const DirectionBlend blend{2, light, view2, weight};
        std::vector<int> xs, ys, sx, sy;
        for (int i = 0; i < 300; ++i) {
            xs.push_back(i % 10 - 1), ys.push_back(i / 10 % 14 - 1);
            const int x = (xs.back() + 8) % 8, y = (ys.back() + 12) % 12;
            sx.push_back((x * 5 + y) % 16), sy.push_back((y * 3 + 1) % 16);
        }
        std::vector<glm::vec3> got(300), expected(300), byDefault(300);
        view.blend(xs.data(), ys.data(), 300, blend, got.data());
        source->blend(sx.data(), sy.data(), 300, blend, expected.data());
        view.Btf::blend(xs.data(), ys.data(), 300, blend, byDefault.data());
        for (int i = 0; i < 300; ++i) {
            QVERIFY(got[i] == expected[i]);
            QVERIFY(got[i] == byDefault[i]);
        }
        // A map for another source size is refused.
        auto wrong = std::make_shared<CoordMap>(4, 4, 8, 8);
        QVERIFY_THROWS_EXCEPTION(Error, SynthesizedBtf(wrong, source));
        QVERIFY(view.memoryBytes() < source->memoryBytes());
    }
};

QTEST_APPLESS_MAIN(TestConstraintSynthesis)
#include "test_constraint_synthesis.moc"
