// The fit → edit → morph chain of presets/leather-fit-morph.mgraph (docs/morph-fit.md,
// "From a measured material to a new one"), evaluated as a user runs it: a leather whose crack
// pattern is known (sites.polyline → crack.voronoi) is acquired as a BTF, its heightfield
// reconstructed from the BTF alone (photometric stereo + Frankot–Chellappa), its cracks fitted;
// the fitted sites must recover the hidden pattern (count within 10 %, regenerated crack mask
// dilated IoU ≥ 0.7), and the morph towards the imitation grain must start and end exactly at
// its inputs.
#include <QtTest>
#include <cmath>
#include <memory>

#include "graph/cache.h"
#include "graph/evaluator.h"
#include "graph/graph.h"
#include "graph/graph_file.h"
#include "graph/site_set.h"
#include "nodes/morph/fit_crack.h"
#include "nodes/register_all.h"

using namespace mg;

class TestFitChain : public QObject {
    Q_OBJECT

    template <typename T>
    static std::shared_ptr<const T> evaluate(Evaluator& eval, const char* node, const char* port) {
        auto value = dataAs<T>(eval.evaluate(PortRef{node, port}));
        if (!value) qFatal("%s.%s did not evaluate", node, port);
        return value;
    }

private slots:
    void reconstructedMaterialIsFittedThenMorphed() {
        Graph graph = loadGraph(MG_SOURCE_DIR "/presets/leather-fit-morph.mgraph",
                                builtinRegistry());
        ValueCache cache;
        Evaluator eval(graph, cache);
        const auto truth = evaluate<SiteSet>(eval, "hidden_sites", "sites");
        const auto fitted = evaluate<SiteSet>(eval, "fit", "sites");
        const auto hiddenMask = evaluate<Image>(eval, "hidden_crack", "crack_mask");
        const auto refitMask = evaluate<Image>(eval, "refit_crack", "crack_mask");

        // The dilation radius of docs/results.md: the crack's full width in texels.
        const double crackWidth = 0.14, size = hiddenMask->width();
        const double radius = crackWidth * size / std::sqrt(double(truth->size()));
        const double iou = dilatedMaskIoU(*hiddenMask, *refitMask, float(radius));
        const double countError = (double(fitted->size()) - double(truth->size())) /
                                  double(truth->size());
        qInfo("reconstructed leather: %zu hidden sites, fitted %zu (%+.1f %%), dilated IoU %.3f "
              "(radius %.2f texels)",
              truth->size(), fitted->size(), 100.0 * countError, iou, radius);
        QVERIFY(std::abs(countError) <= 0.10);
        QVERIFY(iou >= 0.7);
        // Against chance: the same masks shifted by half a cell overlap much less.
        Image shifted = *refitMask;
        const int shift = int(size / std::sqrt(double(truth->size())) / 2);
        for (int y = 0; y < shifted.height(); ++y)
            for (int x = 0; x < shifted.width(); ++x)
                shifted.at(x, y) = refitMask->atWrapped(x + shift, y + shift);
        QVERIFY(dilatedMaskIoU(*hiddenMask, shifted, float(radius)) < iou - 0.1);

        // The morph's ends are its inputs, exactly.
        graph.setParam("morph", "t", 0.0);
        Evaluator atStart(graph, cache);
        QVERIFY(*evaluate<SiteSet>(atStart, "morph", "sites") == *fitted);
        graph.setParam("morph", "t", 1.0);
        Evaluator atEnd(graph, cache);
        QVERIFY(*evaluate<SiteSet>(atEnd, "morph", "sites") ==
                *evaluate<SiteSet>(atEnd, "imitation", "sites"));
    }
};

QTEST_GUILESS_MAIN(TestFitChain)
#include "test_fit_chain.moc"
