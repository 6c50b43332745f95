#include "nodes/export/materialx.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "nodes/io/image_file.h"

namespace mg {

namespace {

std::string xmlEscape(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string number(float v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

void imageNode(std::ostringstream& x, const std::string& name, const std::string& type,
               const std::string& file, const char* colorspace) {
    x << "    <image name=\"" << name << "\" type=\"" << type << "\">\n"
      << "      <input name=\"file\" type=\"filename\" value=\"" << xmlEscape(file) << "\"";
    if (colorspace) x << " colorspace=\"" << colorspace << "\"";
    x << " />\n"
      << "      <input name=\"uaddressmode\" type=\"string\" value=\"periodic\" />\n"
      << "      <input name=\"vaddressmode\" type=\"string\" value=\"periodic\" />\n"
      << "    </image>\n";
}

}  // namespace

std::string materialxName(const std::string& text) {
    std::string out;
    for (char c : text) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
    if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "m_" + out;
    return out;
}

std::string materialxDocument(const std::string& rawName, const std::string& albedoFile,
                              const std::string& roughnessFile, const std::string& normalFile,
                              const std::string& heightFile, float heightScale,
                              const MaterialxExportOptions& options) {
    const std::string name = materialxName(rawName);
    const std::string graph = "NG_" + name;
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<!-- Written by MesoGraph: maps baked from a BTF (docs/export.md). -->\n"
      << "<materialx version=\"1.38\" colorspace=\"lin_rec709\">\n"
      << "  <nodegraph name=\"" << graph << "\">\n";
    if (!albedoFile.empty()) imageNode(x, "albedo_image", "color3", albedoFile, "srgb_texture");
    if (!roughnessFile.empty()) imageNode(x, "roughness_image", "float", roughnessFile, nullptr);
    if (!normalFile.empty()) {
        imageNode(x, "normal_image", "vector3", normalFile, nullptr);
        x << "    <normalmap name=\"normal_map\" type=\"vector3\">\n"
          << "      <input name=\"in\" type=\"vector3\" nodename=\"normal_image\" />\n"
          << "      <input name=\"space\" type=\"string\" value=\"tangent\" />\n"
          << "    </normalmap>\n";
    }
    if (!heightFile.empty()) imageNode(x, "height_image", "float", heightFile, nullptr);
    if (!albedoFile.empty())
        x << "    <output name=\"base_color_out\" type=\"color3\" nodename=\"albedo_image\" />\n";
    if (!roughnessFile.empty())
        x << "    <output name=\"roughness_out\" type=\"float\" nodename=\"roughness_image\" />\n";
    if (!normalFile.empty())
        x << "    <output name=\"normal_out\" type=\"vector3\" nodename=\"normal_map\" />\n";
    if (!heightFile.empty())
        x << "    <output name=\"height_out\" type=\"float\" nodename=\"height_image\" />\n";
    x << "  </nodegraph>\n";

    x << "  <standard_surface name=\"SR_" << name << "\" type=\"surfaceshader\">\n"
      << "    <input name=\"base\" type=\"float\" value=\"1\" />\n";
    if (!albedoFile.empty())
        x << "    <input name=\"base_color\" type=\"color3\" nodegraph=\"" << graph
          << "\" output=\"base_color_out\" />\n";
    else
        x << "    <input name=\"base_color\" type=\"color3\" value=\""
          << number(options.baseColor.r) << ", " << number(options.baseColor.g) << ", "
          << number(options.baseColor.b) << "\" />\n";
    x << "    <input name=\"specular\" type=\"float\" value=\"1\" />\n";
    if (!roughnessFile.empty())
        x << "    <input name=\"specular_roughness\" type=\"float\" nodegraph=\"" << graph
          << "\" output=\"roughness_out\" />\n";
    else
        x << "    <input name=\"specular_roughness\" type=\"float\" value=\""
          << number(options.roughness) << "\" />\n";
    if (!normalFile.empty())
        x << "    <input name=\"normal\" type=\"vector3\" nodegraph=\"" << graph
          << "\" output=\"normal_out\" />\n";
    x << "  </standard_surface>\n";
    if (!heightFile.empty())
        x << "  <displacement name=\"DISP_" << name << "\" type=\"displacementshader\">\n"
          << "    <input name=\"displacement\" type=\"float\" nodegraph=\"" << graph
          << "\" output=\"height_out\" />\n"
          << "    <input name=\"scale\" type=\"float\" value=\"" << number(heightScale) << "\" />\n"
          << "  </displacement>\n";
    x << "  <surfacematerial name=\"M_" << name << "\" type=\"material\">\n"
      << "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"SR_" << name
      << "\" />\n";
    if (!heightFile.empty())
        x << "    <input name=\"displacementshader\" type=\"displacementshader\" nodename=\"DISP_"
          << name << "\" />\n";
    x << "  </surfacematerial>\n"
      << "</materialx>\n";
    return x.str();
}

MaterialxExport writeMaterialx(const BakedMaps& maps, const std::filesystem::path& dir,
                               const MaterialxExportOptions& options) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw Error("MaterialX export: cannot create the folder " + dir.string());
    const std::string name = materialxName(options.name);
    MaterialxExport result;
    std::string albedoFile, roughnessFile, normalFile, heightFile;
    float heightScale = 0.0f;
    ImageWriteOptions u8;
    u8.depth = ImageWriteOptions::Depth::U8;

    if (!maps.albedo.empty()) {
        albedoFile = name + "_albedo.png";
        ImageWriteOptions srgb = u8;
        srgb.srgb = true;
        writeImageFile(maps.albedo, (dir / albedoFile).string(), srgb);
        result.files.push_back(dir / albedoFile);
    }
    if (!maps.roughness.empty()) {
        roughnessFile = name + "_roughness.png";
        writeImageFile(maps.roughness, (dir / roughnessFile).string(), u8);
        result.files.push_back(dir / roughnessFile);
    }
    if (!maps.normal.empty()) {
        normalFile = name + "_normal.png";
        Image encoded(maps.normal.width(), maps.normal.height(), {"R", "G", "B"});
        for (int y = 0; y < encoded.height(); ++y)
            for (int x = 0; x < encoded.width(); ++x) {
                encoded.at(x, y, 0) = 0.5f * maps.normal.at(x, y, 0) + 0.5f;
                encoded.at(x, y, 1) = -0.5f * maps.normal.at(x, y, 1) + 0.5f;
                encoded.at(x, y, 2) = 0.5f * maps.normal.at(x, y, 2) + 0.5f;
            }
        writeImageFile(encoded, (dir / normalFile).string(), u8);
        result.files.push_back(dir / normalFile);
    }
    if (!maps.height.empty()) {
        heightFile = name + "_height.png";
        const float* h = maps.height.channel(0);
        const auto [lo, hi] = std::minmax_element(h, h + maps.height.pixelCount());
        const float range = *hi - *lo;
        Image unit = Image::single(maps.height.width(), maps.height.height(), "Y");
        for (size_t i = 0; i < unit.pixelCount(); ++i)
            unit.pixels()[i] = range > 0.0f ? (h[i] - *lo) / range : 0.5f;
        ImageWriteOptions u16;
        u16.depth = ImageWriteOptions::Depth::U16;
        writeImageFile(unit, (dir / heightFile).string(), u16);
        result.files.push_back(dir / heightFile);
        heightScale = range / float(std::max(1, maps.height.width()));
    }
    result.document = dir / (name + ".mtlx");
    writeFileAtomic(result.document, materialxDocument(name, albedoFile, roughnessFile, normalFile,
                                                       heightFile, heightScale, options));
    result.files.push_back(result.document);
    return result;
}

}  // namespace mg
