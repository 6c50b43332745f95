// The inspector, the exposed panel, the 2D view and the preview conversions.
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>

#include "data_preview.h"
#include "graph/graph_file.h"
#include "map_input_row.h"
#include "nodes/io/image_file.h"
#include "nodes/register_all.h"
#include "nodes/btf/btf_data.h"
#include "editor_test_nodes.h"
#include "exposed_panel.h"
#include "image_view.h"
#include "inspector.h"

using namespace mg;

namespace {
template <typename T>
T* child(ParamEditor* e) {
    auto* w = e->valueWidget()->findChild<T*>();
    if (!w) w = qobject_cast<T*>(e->valueWidget());
    return w;
}
uchar gammaByte(float v) { return uchar(std::lround(std::pow(v, 1.0 / 2.2) * 255.0)); }
}  // namespace

class TestEditorPanels : public QObject {
    Q_OBJECT
private slots:
    void inspector_widgetsMatchTypes_andEditThroughUndo() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        Inspector inspector(&m);
        inspector.show();
        inspector.showNode("constant");
        QVERIFY(child<QSlider>(inspector.editor("value")));
        QVERIFY(child<QDoubleSpinBox>(inspector.editor("value")));
        QVERIFY(child<QSpinBox>(inspector.editor("count")));
        QVERIFY(child<QCheckBox>(inspector.editor("flag")));
        QVERIFY(child<QComboBox>(inspector.editor("mode")));
        QCOMPARE(child<QComboBox>(inspector.editor("mode"))->count(), 3);
        QCOMPARE(inspector.editor("offset")->valueWidget()->findChildren<QDoubleSpinBox*>().size(), 2);
        QVERIFY(child<QLineEdit>(inspector.editor("label")));
        QVERIFY(inspector.editor("path")->valueWidget()->findChild<QToolButton*>());  // browse

        // Typed entry in the spin box: one undoable edit, clamped to the hard range by the widget.
        auto* spin = child<QDoubleSpinBox>(inspector.editor("value"));
        QCOMPARE(spin->maximum(), 10.0);
        spin->setValue(2.5);
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 2.5);
        // The slider shows the soft range [0, 1]: 2.5 pins it at the end.
        auto* slider = child<QSlider>(inspector.editor("value"));
        QCOMPARE(slider->value(), slider->maximum());
        m.undoStack()->undo();
        QCOMPARE(spin->value(), 0.5);  // the widget follows the model
        QCOMPARE(slider->value(), 500);

        // A slider drag is one undo step.
        const int count = m.undoStack()->index();
        slider->setSliderDown(true);
        for (int v : {600, 700, 800}) slider->setValue(v);
        slider->setSliderDown(false);
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.8);
        QCOMPARE(m.undoStack()->index(), count + 1);
        QCOMPARE(spin->value(), 0.8);
        m.undoStack()->undo();
        QCOMPARE(std::get<double>(m.graph().param("constant", "value")), 0.5);

        // Other widgets.
        child<QCheckBox>(inspector.editor("flag"))->setChecked(true);
        QCOMPARE(std::get<bool>(m.graph().param("constant", "flag")), true);
        auto* combo = child<QComboBox>(inspector.editor("mode"));
        combo->setCurrentIndex(2);
        emit combo->activated(2);
        QCOMPARE(std::get<std::string>(m.graph().param("constant", "mode")), std::string("gamma"));
        child<QSpinBox>(inspector.editor("count"))->setValue(7);
        QCOMPARE(std::get<long long>(m.graph().param("constant", "count")), 7ll);
        auto spins = inspector.editor("offset")->valueWidget()->findChildren<QDoubleSpinBox*>();
        spins[1]->setValue(0.25);
        QCOMPARE(std::get<glm::dvec2>(m.graph().param("constant", "offset")), glm::dvec2(0.0, 0.25));
        auto* text = child<QLineEdit>(inspector.editor("label"));
        text->setText("world");
        emit text->editingFinished();
        QCOMPARE(std::get<std::string>(m.graph().param("constant", "label")), std::string("world"));

        // Reset to default.
        auto* reset = static_cast<QToolButton*>(inspector.editor("count")->resetButton());
        QVERIFY(reset->isEnabled());
        reset->click();
        QCOMPARE(std::get<long long>(m.graph().param("constant", "count")), 3ll);
        QVERIFY(!reset->isEnabled());
    }

    void expose_checkboxAndPanel() {
        GraphModel m(test::editorTestRegistry());
        m.addNode("test.constant", {0, 0});
        Inspector inspector(&m);
        ExposedPanel panel(&m);
        inspector.showNode("constant");
        auto* box = static_cast<QCheckBox*>(inspector.editor("value")->exposeBox());
        box->setChecked(true);
        QCOMPARE(m.graph().exposed().size(), size_t(1));
        QCOMPARE(m.graph().exposed().front().name, std::string("constant.value"));
        QCOMPARE(panel.tree()->topLevelItemCount(), 1);
        QCOMPARE(panel.tree()->topLevelItem(0)->text(0), QString("constant.value"));
        QCOMPARE(panel.tree()->topLevelItem(0)->text(2), QString("0.5"));
        m.undoStack()->undo();
        QVERIFY(m.graph().exposed().empty());
        QVERIFY(!box->isChecked());
        QCOMPARE(panel.tree()->topLevelItemCount(), 0);
    }

    // sites.polyline's optional density input is a 2D-map parameter in the inspector: it
    // shows the wire feeding it, loads an image file in one undo step, and clears.
    void inspector_mapInputs_acceptImageOrConnection() {
        GraphModel m(builtinRegistry());
        QString sites, perlin;
        QVERIFY(m.addNode("sites.polyline", {300, 0}, &sites).isEmpty());
        QVERIFY(m.addNode("density.perlin", {0, 0}, &perlin).isEmpty());
        Inspector inspector(&m);
        inspector.show();
        inspector.showNode(sites);
        MapInputRow* row = inspector.mapRow("density");
        QVERIFY(row);
        QCOMPARE(row->source(), QString());
        QVERIFY(!inspector.mapRow("sites"));  // only optional image inputs are maps
        const std::string before = graphToJson(m.graph());

        // A file: an io.image_read node wired in, one undo step.
        QTemporaryDir tmp;
        const QString file = tmp.filePath("density.exr");
        writeImageFile(Image::single(8, 8, "density", 0.5f), file.toStdString());
        row->askImageFile = [&] { return file; };
        row->findChildren<QToolButton*>().front()->click();
        const auto src = m.graph().sourceOf({sites.toStdString(), "density"});
        QVERIFY(src);
        QCOMPARE(m.graph().node(src->node).type, std::string("io.image_read"));
        QCOMPARE(std::get<std::string>(m.graph().param(src->node, "file")), file.toStdString());
        QTRY_VERIFY(inspector.mapRow("density") &&
                    inspector.mapRow("density")->source() == GraphModel::q(src->str()));
        m.undoStack()->undo();
        QCOMPARE(graphToJson(m.graph()), before);

        // A connection made on the canvas shows in the row; clearing disconnects it.
        QVERIFY(m.connectPorts({perlin.toStdString(), "density"}, {sites.toStdString(), "density"})
                    .isEmpty());
        QTRY_COMPARE(inspector.mapRow("density")->source(), perlin + ".density");
        inspector.mapRow("density")->clear();
        QVERIFY(!m.graph().sourceOf({sites.toStdString(), "density"}));
    }

    void preview_greyFalseColourNormalsCoords() {
        // Grey with exposure: 0.25 at +1 EV shows as 0.5.
        Image grey = Image::single(4, 2, "height", 0.25f);
        PreviewOptions o;
        o.exposure = 1.0f;
        QImage g = previewImage(grey, o);
        QCOMPARE(g.size(), QSize(4, 2));
        QCOMPARE(qRed(g.pixel(1, 1)), int(gammaByte(0.5f)));
        // Min..max: the range maps to black..white.
        Image ramp = Image::single(2, 1, "height");
        ramp.at(0, 0) = -3.0f;
        ramp.at(1, 0) = 5.0f;
        o = {};
        o.normalize = true;
        QImage r = previewImage(ramp, o);
        QCOMPARE(qRed(r.pixel(0, 0)), 0);
        QCOMPARE(qRed(r.pixel(1, 0)), 255);
        // Id maps resolve to false colour; equal ids share a colour, different ids differ.
        Image ids = Image::single(3, 1, "cell_id");
        ids.at(0, 0) = 7;
        ids.at(1, 0) = 7;
        ids.at(2, 0) = 8;
        QCOMPARE(resolvePreviewMode(ids, {}), PreviewMode::FalseColor);
        QImage f = previewImage(ids, {});
        QCOMPARE(f.pixel(0, 0), f.pixel(1, 0));
        QVERIFY(f.pixel(0, 0) != f.pixel(2, 0));
        QCOMPARE(f.pixel(0, 0), falseColor(7) | 0xFF000000u);
        // Normals: (0, 0, 1) is (128, 128, 255).
        Image n(1, 1, {"nx", "ny", "nz"});
        n.at(0, 0, 2) = 1.0f;
        QCOMPARE(resolvePreviewMode(n, {}), PreviewMode::Normal);
        QImage nn = previewImage(n, {});
        QCOMPARE(qRed(nn.pixel(0, 0)), 128);
        QCOMPARE(qBlue(nn.pixel(0, 0)), 255);
        // Coordinate maps: u, v over the source size as red, green.
        CoordMap cm(2, 1, 4, 4);
        cm.u(1, 0) = 4.0f;
        cm.v(1, 0) = 2.0f;
        QImage c = previewCoords(cm);
        QCOMPARE(qRed(c.pixel(1, 0)), 255);
        QCOMPARE(qGreen(c.pixel(1, 0)), 128);
        QCOMPARE(qRed(c.pixel(0, 0)), 0);
        // A BTF previews as its frontal image: the sampled light and view nearest to the normal.
        AngularSampling frontal;
        frontal.directions = {glm::vec3(0, 0, 1), glm::normalize(glm::vec3(0.5f, 0, 1))};
        auto btf = std::make_shared<BtfData>(2, 1, frontal, frontal);
        btf->set(1, 0, 0, 0, glm::vec3(0.25f));            // frontal light, frontal view
        btf->set(1, 0, 1, 0, glm::vec3(1.0f));             // another light: not shown
        QImage b = previewData(btf, {});
        QCOMPARE(b.size(), QSize(2, 1));
        QCOMPARE(qRed(b.pixel(1, 0)), int(gammaByte(0.25f)));
        QCOMPARE(qRed(b.pixel(0, 0)), 0);
        // Thumbnails downsample to the requested size.
        Image big = Image::single(300, 150, "height", 0.5f);
        QCOMPARE(thumbnailOf(std::make_shared<const Image>(big), 96).size(), QSize(96, 48));
    }

    void imageView_channelsReadoutTiling() {
        ImageView view;
        view.resize(400, 400);
        view.show();
        Image img(4, 4, {"r", "g", "b", "cell_id"});
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                img.at(x, y, 0) = x / 4.0f;
                img.at(x, y, 3) = float(y);
            }
        view.setData(std::make_shared<const Image>(img), {});
        QCOMPARE(view.channelCombo()->count(), 5);  // All + 4 channels
        QCOMPARE(view.shownImage().size(), QSize(4, 4));
        const QString readout = view.readout({2, 3});
        QVERIFY2(readout.contains("(2, 3)") && readout.contains("r=0.5") && readout.contains("cell_id=3"),
                 qPrintable(readout));
        // Picking the id channel shows it in false colour.
        view.channelCombo()->setCurrentIndex(4);
        emit view.channelCombo()->activated(4);
        QCOMPARE(view.shownImage().pixel(0, 1), falseColor(1) | 0xFF000000u);
        // Tiled: the pixel under a point one tile to the right wraps to the same texel.
        view.tileBox()->setChecked(true);
        ImageCanvas* canvas = view.canvas();
        // Fit: three tiles across the shorter side; aim at the middle of a texel.
        const double tile = std::min(canvas->width(), canvas->height()) * 0.96 / 3.0;
        const QPointF inTexel = QPointF(canvas->width() / 2.0, canvas->height() / 2.0) +
                                QPointF(tile / 8.0, tile / 8.0);
        const QPoint p = canvas->pixelAt(inTexel);
        QCOMPARE(p, QPoint(2, 2));
        QCOMPARE(canvas->pixelAt(inTexel + QPointF(tile, 0)), p);
        QCOMPARE(canvas->pixelAt(inTexel - QPointF(tile, tile)), p);
    }
};

QTEST_MAIN(TestEditorPanels)
#include "test_editor_panels.moc"
