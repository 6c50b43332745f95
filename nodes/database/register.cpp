// Node bindings of the BTF database family: database.source (open a .mgdb file),
// database.material (one material as a Btf) and database.blend (trait sliders → blended
// synthesized BTF). The algorithms live in btf_database.h and database_blend.h.
#include <filesystem>
#include <system_error>

#include "nodes/btf/btf_data.h"
#include "nodes/database/btf_database.h"
#include "nodes/database/database_blend.h"
#include "nodes/database/leather_demo.h"
#include "nodes/register_all.h"

namespace mg {

namespace {

// The blend's sliders: fixed names matching the demo database's traits (docs/database.md).
const char* const kBlendTraits[] = {"roughness", "glossiness", "grain_depth", "colour"};

NodeDef sourceNode() {
    NodeDef d;
    d.type = "database.source";
    d.label = "BTF Database";
    d.category = "BTF database";
    d.description =
        "Opens a jointly compressed BTF database (.mgdb, memory-mapped). With 'build demo' on, "
        "a missing file is created first as the synthetic leather demo database (what "
        "`mesograph-cli db demo -o FILE` writes; minutes at 64² Bonn 81).";
    d.outputs = {{"database", PortType::BtfDatabase, false, "the database"}};
    d.params = {
        ParamSpec::fileParam("file").withLabel("File").describe(".mgdb file to open"),
        ParamSpec::boolParam("build_demo", false).withLabel("Build demo if missing")
            .describe("if the file does not exist, build the leather demo database there"),
        ParamSpec::intParam("demo_size", 64, 16, 512).withLabel("Demo size")
            .describe("texels per side of the demo materials (when building)"),
        ParamSpec::enumParam("demo_sampling", {"bonn81", "small"}, "bonn81")
            .withLabel("Demo sampling")
            .describe("directions of the demo materials: Bonn 81 × 81 or 13 × 13"),
    };
    d.compute = [](ComputeContext& ctx) {
        const std::string file = ctx.getFile("file");
        if (file.empty()) throw Error("parameter 'file' is empty");
        std::error_code ec;
        if (!std::filesystem::exists(file, ec)) {
            if (!ctx.getBool("build_demo"))
                throw Error("database file '" + file + "' does not exist: create it with "
                            "`mesograph-cli db demo -o " + file + "` (or turn on 'build_demo')");
            ctx.setOutput("database",
                          openOrBuildLeatherDemo(file, int(ctx.getInt("demo_size")),
                                                 ctx.getString("demo_sampling"),
                                                 &ctx.cancelToken(),
                                                 [&ctx](float f) { ctx.progress(f); }));
            return;
        }
        ctx.setOutput("database", BtfDatabase::open(file));
    };
    return d;
}

NodeDef materialNode() {
    NodeDef d;
    d.type = "database.material";
    d.label = "Database Material";
    d.category = "BTF database";
    d.description = "One material of a database as a BTF, reconstructed from the compressed "
                    "tables on the fly.";
    d.inputs = {{"database", PortType::BtfDatabase, false, "the database"}};
    d.outputs = {{"btf", PortType::Btf, false, "the material"},
                 {"preview", PortType::Image, false, "RGB image, frontal light and view"}};
    d.params = {ParamSpec::intParam("material", 0, 0, 65535).withLabel("Material index")};
    d.compute = [](ComputeContext& ctx) {
        auto db = ctx.require<BtfDatabase>("database");
        const int index = int(ctx.getInt("material"));
        if (index >= db->materialCount())
            throw Error("parameter 'material': the database has " +
                        std::to_string(db->materialCount()) + " materials");
        auto btf = std::make_shared<const DatabaseMaterialBtf>(db, index);
        ctx.setOutput("preview", std::make_shared<const Image>(btfFrontalImage(*btf)));
        ctx.setOutput("btf", btf);
    };
    return d;
}

NodeDef blendNode() {
    NodeDef d;
    d.type = "database.blend";
    d.label = "Database Blend";
    d.category = "BTF database";
    d.description =
        "Trait sliders → weights w_i ∝ exp(−‖t − s_i‖² / 2σ²) over the database's materials "
        "(normalised; below the threshold dropped, the rest renormalised). Each active material "
        "is synthesized against the target heightfield (cached per material and target, so a "
        "slider change only re-blends) and its ABRDFs are mixed by weight.";
    d.inputs = {{"database", PortType::BtfDatabase, false, "database with heightfields"},
                {"target", PortType::Image, false, "target heightfield in texels"}};
    d.outputs = {{"btf", PortType::Btf, false, "the blended synthesized BTF"},
                 {"weights", PortType::Image, false,
                  "materials × 1 image, channel 'weight': every material's weight"},
                 {"preview", PortType::Image, false, "RGB image, frontal light and view"}};
    for (const char* t : kBlendTraits)
        d.params.push_back(ParamSpec::floatParam(t, 0.5, 0.0, 1.0).withHint(UiHint::Slider)
                               .describe("target score of the trait (ignored if the database "
                                         "has no trait of this name)"));
    d.params.push_back(ParamSpec::floatParam("kernel_width", 0.25, 0.001, 10.0).soft(0.02, 1.0)
                           .withLabel("Kernel width").describe("σ of the Gaussian in trait space"));
    d.params.push_back(ParamSpec::floatParam("threshold", 0.05, 0.0, 1.0)
                           .withHint(UiHint::Slider).withLabel("Threshold")
                           .describe("materials with a smaller weight are skipped"));
    d.params.push_back(ParamSpec::floatParam("guidance", 0.8, 0.0, 1.0).withHint(UiHint::Slider)
                           .withLabel("Guidance"));
    d.params.push_back(ParamSpec::intParam("seed", 0, 0, 1 << 30).withLabel("Seed"));
    d.uses = UsesSeed;
    d.compute = [](ComputeContext& ctx) {
        auto db = ctx.require<BtfDatabase>("database");
        auto target = ctx.require<Image>("target");
        // Sliders for the database's traits; traits without a slider sit at each material's
        // own score (they do not discriminate).
        std::vector<std::vector<float>> scores;
        std::vector<float> values;
        std::vector<int> used;
        for (size_t t = 0; t < db->traitNames().size(); ++t)
            for (const char* name : kBlendTraits)
                if (db->traitNames()[t] == name) {
                    used.push_back(int(t));
                    values.push_back(float(ctx.getFloat(name)));
                }
        if (used.empty())
            throw Error("the database has none of the traits roughness, glossiness, "
                        "grain_depth, colour");
        DatabaseSynthesisParams sp;
        sp.guidance = float(ctx.getFloat("guidance"));
        sp.seed = ctx.seed();
        // Reduce the database's scores to the used traits, then blend.
        for (int i = 0; i < db->materialCount(); ++i) {
            std::vector<float> s;
            for (int t : used) s.push_back(db->material(i).traits[size_t(t)]);
            scores.push_back(std::move(s));
        }
        const std::vector<float> w =
            traitBlendWeights(scores, values, float(ctx.getFloat("kernel_width")),
                              float(ctx.getFloat("threshold")));
        std::vector<BlendedDatabaseBtf::Layer> layers;
        for (int i = 0; i < db->materialCount(); ++i) {
            if (w[size_t(i)] <= 0) continue;
            BlendedDatabaseBtf::Layer layer;
            layer.material = i;
            layer.weight = w[size_t(i)];
            layer.coords = synthesizeDatabaseMaterial(db, i, *target, sp, &ctx.cancelToken());
            layers.push_back(std::move(layer));
            ctx.progress(float(i + 1) / float(db->materialCount()));
        }
        auto btf = std::make_shared<const BlendedDatabaseBtf>(db, std::move(layers));
        Image weights(db->materialCount(), 1, {"weight"});
        for (int i = 0; i < db->materialCount(); ++i) weights.at(i, 0) = w[size_t(i)];
        ctx.setOutput("weights", std::make_shared<const Image>(std::move(weights)));
        ctx.setOutput("preview", std::make_shared<const Image>(btfFrontalImage(*btf)));
        ctx.setOutput("btf", btf);
    };
    return d;
}

}  // namespace

void registerDatabaseNodes(NodeRegistry& registry) {
    registry.add(sourceNode());
    registry.add(materialNode());
    registry.add(blendNode());
}

}  // namespace mg
