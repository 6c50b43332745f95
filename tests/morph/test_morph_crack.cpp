// morph.crack: exact ends, the id rule, the correspondence is the optimum of the paper's cost,
// toroidal motion, spawned/retired sites, a smooth heightfield over a t sweep, determinism
// across thread counts and the node through Graph + Evaluator.
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <limits>
#include <glm/geometric.hpp>
#include <set>

#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/parallel.h"
#include "nodes/morph/morph_crack.h"
#include "nodes/procedural/crack_voronoi.h"
#include "nodes/procedural/sites.h"
#include "nodes/register_all.h"

using namespace mg;

namespace {

SiteSet leather(int count, float length, float orientation, float spread, uint64_t seed,
                int vertices = 4) {
    PolylineSiteParams p;
    p.count = count;
    p.length = length;
    p.orientationDeg = orientation;
    p.orientationSpreadDeg = spread;
    p.vertices = vertices;
    return generatePolylineSites(p, nullptr, seed);
}

double maxAbsDiff(const Image& a, const Image& b) {
    double m = 0.0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
        m = std::max(m, double(std::abs(a.pixels()[i] - b.pixels()[i])));
    return m;
}
double meanAbsDiff(const Image& a, const Image& b) {
    double s = 0.0;
    for (size_t i = 0; i < a.pixels().size(); ++i) s += std::abs(a.pixels()[i] - b.pixels()[i]);
    return s / double(a.pixels().size());
}

glm::dvec2 torus(glm::dvec2 d) { return d - glm::dvec2(std::round(d.x), std::round(d.y)); }

struct Sweep {
    double maxStep = 0.0, meanStep = 0.0;
};
// Crack heights over t = from, from + dt, ..., to: the largest and the mean per-texel change
// between neighbouring frames.
Sweep sweep(const SiteSet& a, const SiteSet& b, const MorphPlan& plan, double from, double to,
            double dt, const CrackParams& cp) {
    Sweep s;
    Image previous = computeVoronoiCracks(morphSites(a, b, plan, from), cp).height;
    int steps = 0;
    for (double t = from + dt; t <= to + 1e-9; t += dt, ++steps) {
        Image h = computeVoronoiCracks(morphSites(a, b, plan, t), cp).height;
        s.maxStep = std::max(s.maxStep, maxAbsDiff(previous, h));
        s.meanStep += meanAbsDiff(previous, h);
        previous = std::move(h);
    }
    s.meanStep /= std::max(steps, 1);
    return s;
}

}  // namespace

class TestMorphCrack : public QObject {
    Q_OBJECT
private slots:
    void endsReproduceTheInputsExactly() {
        const SiteSet a = leather(60, 0.04f, 0.0f, 90.0f, 1);
        const SiteSet b = leather(75, 0.06f, 30.0f, 20.0f, 2, 6);
        for (const auto& [x, y] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
            const MorphPlan plan = planMorph(*x, *y, {});
            QVERIFY(morphSites(*x, *y, plan, 0.0) == *x);
            QVERIFY(morphSites(*x, *y, plan, 1.0) == *y);
            QVERIFY(morphSites(*x, *y, plan, -0.5) == *x);
            QVERIFY(morphSites(*x, *y, plan, 2.0) == *y);
        }
    }

    // Between the ends every site of both patterns is present once; ids follow the rule of
    // morph_crack.h and are unique.
    void idsAndCounts() {
        const SiteSet a = leather(40, 0.04f, 0.0f, 90.0f, 3);
        const SiteSet b = leather(52, 0.05f, 0.0f, 90.0f, 4);
        const MorphPlan plan = planMorph(a, b, {});
        int matched = 0, spawned = 0;
        for (const auto& track : plan.tracks) {
            matched += track.kind == MorphTrack::Matched;
            spawned += track.kind == MorphTrack::Spawned;
        }
        QCOMPARE(matched, 40);
        QCOMPARE(spawned, 12);
        for (double t : {0.01, 0.3, 0.49, 0.5, 0.8, 0.99}) {
            const SiteSet m = morphSites(a, b, plan, t);
            QCOMPARE(int(m.size()), 52);
            std::set<int> ids;
            for (const Site& s : m.sites()) ids.insert(s.id);
            QCOMPARE(int(ids.size()), 52);
            const SiteSet& idSource = t < 0.5 ? a : b;
            for (int k = 0; k < matched; ++k) {
                const MorphTrack& track = plan.tracks[k];
                QCOMPARE(m.sites()[k].id, idSource.sites()[t < 0.5 ? track.a : track.b].id);
            }
            for (int k = matched; k < 52; ++k) {
                const int own = b.sites()[plan.tracks[k].b].id;
                if (t >= 0.5) QCOMPARE(m.sites()[k].id, own);
                else QVERIFY(m.sites()[k].id > 40);  // above A's largest id
                // Spawned depth grows linearly from 0.
                QVERIFY(std::abs(m.sites()[k].depth - float(t)) < 1e-6f);
            }
        }
    }

    // The plan's cost is the minimum of Σ λ|Δcog| + (1−λ) d_s over all injective maps.
    void correspondenceIsOptimal() {
        const SiteSet a = leather(5, 0.08f, 0.0f, 90.0f, 5);
        const SiteSet b = leather(7, 0.06f, 45.0f, 45.0f, 6, 5);
        for (double lambda : {1.0, 0.9, 0.3}) {
            MorphParams p;
            p.lambda = lambda;
            const MorphPlan plan = planMorph(a, b, p);
            double best = std::numeric_limits<double>::infinity();
            std::vector<int> perm{0, 1, 2, 3, 4, 5, 6};
            do {  // first five of every permutation: all injective maps (with repeats)
                double c = 0.0;
                for (int i = 0; i < 5; ++i)
                    c += morphPairCost(a.sites()[i], b.sites()[perm[i]], lambda, p.shape);
                best = std::min(best, c);
            } while (std::next_permutation(perm.begin(), perm.end()));
            QVERIFY2(std::abs(plan.cost - best) < 1e-9,
                     qPrintable(QString("λ %1: %2 vs %3").arg(lambda).arg(plan.cost).arg(best)));
        }
    }

    // B = A shifted across the tile border: matched to itself, centres move along the
    // shortest toroidal displacement, shapes unchanged.
    void toroidalTranslation() {
        const SiteSet a = leather(30, 0.04f, 0.0f, 90.0f, 7);
        const glm::vec2 shift(0.02f, -0.015f);
        std::vector<Site> moved = a.sites();
        for (Site& s : moved)
            for (auto& v : s.vertices) v += shift;
        const SiteSet b(moved);
        const MorphPlan plan = planMorph(a, b, {});
        QVERIFY(plan.cost < 30 * 0.9 * 0.026);
        for (const auto& track : plan.tracks) QCOMPARE(track.a, track.b);
        const SiteSet half = morphSites(a, b, plan, 0.5);
        for (size_t k = 0; k < a.size(); ++k) {
            const glm::dvec2 expected = unwrappedCentroid(a.sites()[k].vertices) + 0.5 * glm::dvec2(shift);
            const glm::dvec2 got = unwrappedCentroid(half.sites()[k].vertices);
            QVERIFY(glm::length(torus(got - expected)) < 1e-5);
            // Shape: vertex offsets from the centre as in A.
            const glm::dvec2 ca = unwrappedCentroid(a.sites()[k].vertices);
            for (size_t v = 0; v < a.sites()[k].vertices.size(); ++v) {
                const glm::dvec2 da = glm::dvec2(a.sites()[k].vertices[v]) - ca;
                const glm::dvec2 dh = glm::dvec2(half.sites()[k].vertices[v]) - got;
                QVERIFY(glm::length(da - dh) < 1e-5);
            }
        }
    }

    // Retired sites (A larger) shrink into a neighbour and fade out; spawned ones mirror that.
    void unmatchedSitesSplitFromAndMergeIntoNeighbours() {
        const SiteSet a = leather(50, 0.04f, 0.0f, 90.0f, 8);
        const SiteSet b = leather(40, 0.04f, 0.0f, 90.0f, 9);
        const MorphPlan plan = planMorph(a, b, {});
        int retired = 0;
        for (size_t k = 0; k < plan.tracks.size(); ++k) {
            const MorphTrack& track = plan.tracks[k];
            if (track.kind != MorphTrack::Retired) continue;
            ++retired;
            QVERIFY(track.parent >= 0);
            // Just before the end it is a tiny site at its anchor, on the parent's polyline.
            const SiteSet late = morphSites(a, b, plan, 0.999);
            const Site& site = late.sites()[k];
            QVERIFY(std::abs(site.depth - 0.001f * a.sites()[track.a].depth) < 1e-4f);
            const glm::dvec2 c = unwrappedCentroid(site.vertices);
            QVERIFY(glm::length(torus(c - track.anchor)) < 0.001 * 0.5);
        }
        QCOMPARE(retired, 10);
    }

    // Smoothness of the crack heightfield: with equal counts the largest per-texel change
    // between frames shrinks with the step over the whole sweep [0, 1]; with different counts
    // the mean change does over (0, 1), and the first step from t = 0 shrinks with Δt because
    // spawned sites enter crack.voronoi with their faded depth as presence (weighted cells,
    // spacing normalised by the summed presence) instead of appearing at once.
    void heightfieldChangesSmoothly() {
        CrackParams cp;
        cp.resolution = 128;
        const SiteSet a = leather(40, 0.05f, 0.0f, 90.0f, 10);
        const SiteSet b = leather(40, 0.07f, 60.0f, 15.0f, 11, 5);
        const MorphPlan plan = planMorph(a, b, {});
        const Sweep coarse = sweep(a, b, plan, 0.0, 1.0, 0.1, cp);
        const Sweep fine = sweep(a, b, plan, 0.0, 1.0, 0.025, cp);
        const float h0 = cp.crackWidth * (128.0f / std::sqrt(40.0f)) * 0.5f;
        const double amplitude = (cp.depth * 4.0 + cp.bulge) * h0;  // deepest crack to dome top
        qInfo("equal counts: max step %.3f (Δt 0.1) → %.3f (Δt 0.025), mean %.4f → %.4f; "
              "amplitude %.2f", coarse.maxStep, fine.maxStep, coarse.meanStep, fine.meanStep,
              amplitude);
        QVERIFY(coarse.maxStep < 0.8 * amplitude);
        QVERIFY(fine.maxStep < 0.75 * coarse.maxStep);
        QVERIFY(fine.meanStep < 0.4 * coarse.meanStep);

        const SiteSet c = leather(52, 0.05f, 60.0f, 15.0f, 12, 5);
        const MorphPlan unequal = planMorph(a, c, {});
        const Sweep uc = sweep(a, c, unequal, 0.05, 0.95, 0.1, cp);
        const Sweep uf = sweep(a, c, unequal, 0.05, 0.95, 0.025, cp);
        qInfo("40 → 52 sites in (0,1): max step %.3f → %.3f, mean %.4f → %.4f", uc.maxStep,
              uf.maxStep, uc.meanStep, uf.meanStep);
        QVERIFY(uc.maxStep < 0.8 * amplitude);
        QVERIFY(uf.meanStep < 0.4 * uc.meanStep);
        // The first frame after t = 0, where the spawned sites start to fade in.
        const Image start = computeVoronoiCracks(morphSites(a, c, unequal, 0.0), cp).height;
        const double firstCoarse = maxAbsDiff(
            start, computeVoronoiCracks(morphSites(a, c, unequal, 0.1), cp).height);
        const double firstFine = maxAbsDiff(
            start, computeVoronoiCracks(morphSites(a, c, unequal, 0.025), cp).height);
        qInfo("40 → 52 sites, first step from t = 0: max %.3f (Δt 0.1) → %.3f (Δt 0.025)",
              firstCoarse, firstFine);
        QVERIFY(firstFine < 0.6 * firstCoarse);
    }

    void deterministicForAnyThreadCount() {
        const SiteSet a = leather(80, 0.04f, 0.0f, 90.0f, 13);
        const SiteSet b = leather(90, 0.05f, 10.0f, 30.0f, 14);
        MorphParams p;
        p.stagger = 0.5;
        p.seed = 77;
        setThreadCount(1);
        const SiteSet one = morphSites(a, b, planMorph(a, b, p), 0.37);
        setThreadCount(2);
        const SiteSet two = morphSites(a, b, planMorph(a, b, p), 0.37);
        setThreadCount(0);
        QVERIFY(one == two);
        // Stagger: spawned sites not yet born are absent, so fewer than 90 sites may show.
        QVERIFY(one.size() <= 90 && one.size() >= 80);
    }

    void nodeThroughEvaluator() {
        NodeRegistry registry = builtinRegistry();
        QVERIFY(registry.find("morph.crack"));
        Graph graph(registry);
        graph.addNode("sites.polyline", "a");
        graph.addNode("sites.polyline", "b");
        graph.setParam("a", "count", 30LL);
        graph.setParam("b", "count", 36LL);
        graph.setParam("b", "seed", 5LL);
        graph.addNode("morph.crack", "morph");
        graph.connect({"a", "sites"}, {"morph", "a"});
        graph.connect({"b", "sites"}, {"morph", "b"});
        ValueCache cache;
        for (double t : {0.0, 0.4, 1.0}) {
            graph.setParam("morph", "t", t);
            Evaluator eval(graph, cache);
            auto out = dataAs<SiteSet>(eval.evaluate(PortRef{"morph", "sites"}));
            auto sa = dataAs<SiteSet>(eval.evaluate(PortRef{"a", "sites"}));
            auto sb = dataAs<SiteSet>(eval.evaluate(PortRef{"b", "sites"}));
            QVERIFY(out && sa && sb);
            if (t == 0.0) QVERIFY(*out == *sa);
            if (t == 1.0) QVERIFY(*out == *sb);
            if (t == 0.4) {
                QCOMPARE(int(out->size()), 36);
                QVERIFY(*out == morphSites(*sa, *sb, planMorph(*sa, *sb, {}), 0.4));
            }
        }
    }
};

QTEST_APPLESS_MAIN(TestMorphCrack)
#include "test_morph_crack.moc"
