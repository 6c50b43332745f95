// Node bindings of the I/O family: reading image files, and the image output node whose value
// drivers write (nodes/io/output_writer.h).
#include "graph/error.h"
#include "graph/image.h"
#include "image_file.h"
#include "nodes/register_all.h"

namespace mg {

namespace {

NodeDef imageReadNode() {
    NodeDef def;
    def.type = "io.image_read";
    def.label = "Image Read";
    def.category = "Input/Output";
    def.description =
        "Reads an OpenEXR or PNG file. EXR values come as stored, with the file's channel "
        "names; PNG values are normalised to [0,1] with channels Y / Y,A / R,G,B / R,G,B,A.";
    def.outputs = {{"image", PortType::Image, false, "the file's pixels"}};
    def.params = {
        ParamSpec::fileParam("file").withLabel("File").describe(
            "The image file (.exr or .png); relative to the graph file's folder"),
        ParamSpec::enumParam("colorspace", {"linear", "srgb"}, "linear")
            .withLabel("Colour space")
            .describe("srgb decodes the sRGB transfer curve to linear values (alpha untouched)"),
        ParamSpec::stringParam("channel", "")
            .withLabel("Channel")
            .describe("Read only this channel (empty: all channels)"),
    };
    def.compute = [](ComputeContext& ctx) {
        const std::string path = ctx.getFile("file");
        if (path.empty()) throw Error("parameter 'file' is empty; choose an .exr or .png file");
        Image image = readImageFile(path);
        ctx.checkCancelled();
        const std::string& wanted = ctx.getString("channel");
        if (!wanted.empty()) {
            const int c = image.channelIndex(wanted);
            if (c < 0) {
                std::string available;
                for (const auto& n : image.channelNames())
                    available += (available.empty() ? "" : ", ") + n;
                throw Error("parameter 'channel': '" + path + "' has no channel '" + wanted +
                            "' (it has " + available + ")");
            }
            Image one(image.width(), image.height(), {wanted});
            std::copy(image.channel(c), image.channel(c) + image.pixelCount(), one.channel(0));
            image = std::move(one);
        }
        if (ctx.getString("colorspace") == "srgb") decodeSrgbInPlace(image);
        ctx.setOutput("image", std::make_shared<const Image>(std::move(image)));
    };
    return def;
}

NodeDef imageWriteNode() {
    NodeDef def;
    def.type = "io.image_write";
    def.label = "Image Write";
    def.category = "Input/Output";
    def.description =
        "Output node: passes its image through; `mesograph-cli eval` and the editor's export "
        "write it to the file its name pattern gives ({graph}, {node}, {name}), as EXR or PNG "
        "by the extension.";
    def.isOutput = true;
    def.inputs = {{"image", PortType::Image, false, "the image to write"}};
    def.outputs = {{"image", PortType::Image, false, "the input, unchanged"}};
    def.params = {
        ParamSpec::stringParam("filename", "{graph}_{node}.exr")
            .withLabel("File name")
            .describe("Pattern of the file name inside the output folder; .exr or .png. "
                      "{graph} = graph name, {node} = node id, {name} = node name (or id)"),
        ParamSpec::enumParam("depth", {"auto", "8", "16", "half", "float"}, "auto")
            .withLabel("Bit depth")
            .describe("auto: half for EXR, 16-bit for PNG; 8/16 are PNG depths, half/float EXR"),
        ParamSpec::enumParam("colorspace", {"linear", "srgb"}, "linear")
            .withLabel("Colour space")
            .describe("linear: values as computed (data: heights, masks); srgb: encode with the "
                      "sRGB curve for viewing (PNG only)"),
    };
    // No file is written here: computes are side-effect free, the driver writes.
    def.compute = [](ComputeContext& ctx) { ctx.setOutput("image", ctx.require<Image>("image")); };
    return def;
}

}  // namespace

void registerIoNodes(NodeRegistry& registry) {
    registry.add(imageReadNode());
    registry.add(imageWriteNode());
}

}  // namespace mg
