#include "nodes/btf/import_ubo2014.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>

#include "graph/error.h"
#include "graph/hash.h"
#include "graph/parallel.h"
#include "nodes/btf/angular_sampling.h"

namespace mg {

namespace {

// YUV → RGB as in btflib's undecorrelate.m (BT.601 analogue YUV).
constexpr float kYuvToRgb[3][3] = {
    {1.0f, 0.0f, 1.13983f}, {1.0f, -0.39465f, -0.5806f}, {1.0f, 2.03211f, 0.0f}};

inline glm::vec3 yuvToRgb(float y, float u, float v) {
    return {kYuvToRgb[0][0] * y + kYuvToRgb[0][1] * u + kYuvToRgb[0][2] * v,
            kYuvToRgb[1][0] * y + kYuvToRgb[1][1] * u + kYuvToRgb[1][2] * v,
            kYuvToRgb[2][0] * y + kYuvToRgb[2][1] * u + kYuvToRgb[2][2] * v};
}

template <int Model>
inline glm::vec3 toRgb(const glm::vec3& c) {
    constexpr float eps = kDfmfLogEpsilon;
    if constexpr (Model == 0) {
        return c;
    } else if constexpr (Model == 1) {
        return yuvToRgb(c.x, c.y, c.z);
    } else if constexpr (Model == 9) {
        return yuvToRgb(std::exp(c.x) - eps, c.y, c.z);
    } else if constexpr (Model == 10) {
        auto signedLog = [](float t) { return std::copysign(eps * std::exp(std::abs(t)), t); };
        return yuvToRgb(std::exp(c.x) - eps, signedLog(c.y), signedLog(c.z));
    } else if constexpr (Model == 11) {
        float y = std::exp(c.x) - eps;
        return yuvToRgb(y, c.y * (y + eps), c.z * (y + eps));
    } else {
        static_assert(Model == 12);
        return {std::exp(c.x) - eps, std::exp(c.y) - eps, std::exp(c.z) - eps};
    }
}

[[noreturn]] void unsupportedModel(int model) {
    throw Error("unsupported colour model " + std::to_string(model) +
                " (supported: 0 RGB, 1 YUV, 9 log-Y UV, 10 log-YUV, 11 log-Y U/Y V/Y, "
                "12 log-RGB)");
}

// Calls f(std::integral_constant<int, Model>) for the supported models.
template <typename F>
void withModel(int model, F&& f) {
    switch (model) {
        case 0:
            f(std::integral_constant<int, 0>{});
            break;
        case 1:
            f(std::integral_constant<int, 1>{});
            break;
        case 9:
            f(std::integral_constant<int, 9>{});
            break;
        case 10:
            f(std::integral_constant<int, 10>{});
            break;
        case 11:
            f(std::integral_constant<int, 11>{});
            break;
        case 12:
            f(std::integral_constant<int, 12>{});
            break;
        default:
            unsupportedModel(model);
    }
}

// Sequential little-endian reader that checks every read against the file length and names
// the field in its errors.
class FileReader {
public:
    explicit FileReader(const std::filesystem::path& path) : path_(path) {
        file_ = std::fopen(path.c_str(), "rb");
        if (!file_) fail("cannot open file");
        std::error_code ec;
        size_ = std::filesystem::file_size(path, ec);
        if (ec) fail("cannot read file size");
    }
    ~FileReader() {
        if (file_) std::fclose(file_);
    }
    FileReader(const FileReader&) = delete;
    FileReader& operator=(const FileReader&) = delete;

    uint64_t offset() const { return offset_; }
    uint64_t size() const { return size_; }
    uint64_t remaining() const { return size_ - offset_; }

    [[noreturn]] void fail(const std::string& message) const {
        throw Error("UBO2014 file '" + path_.string() + "': " + message);
    }
    void need(uint64_t bytes, const std::string& field) const {
        if (bytes > remaining()) {
            std::ostringstream m;
            m << "truncated: " << field << " needs " << bytes << " bytes at offset " << offset_
              << " but the file has only " << remaining() << " left (file length " << size_ << ")";
            fail(m.str());
        }
    }
    void bytes(void* out, uint64_t n, const std::string& field) {
        need(n, field);
        if (n && std::fread(out, 1, n, file_) != n) fail("read error in " + field);
        offset_ += n;
    }
    void seek(uint64_t at) {
        if (at > size_ || std::fseek(file_, long(at), SEEK_SET) != 0) fail("seek error");
        offset_ = at;
    }
    void skip(uint64_t n, const std::string& field) {
        need(n, field);
        if (std::fseek(file_, long(offset_ + n), SEEK_SET) != 0) fail("seek error in " + field);
        offset_ += n;
    }
    template <typename T>
    T read(const std::string& field) {
        T v;
        bytes(&v, sizeof v, field);
        return v;
    }
    std::string string(uint64_t n, const std::string& field) {
        need(n, field);
        std::string s(n, '\0');
        bytes(s.data(), n, field);
        return s;
    }
    // a × b (× c), failing instead of overflowing.
    uint64_t product(uint64_t a, uint64_t b, const std::string& field) const {
        uint64_t r;
        if (__builtin_mul_overflow(a, b, &r)) fail(field + " is too large");
        return r;
    }

private:
    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
    uint64_t size_ = 0, offset_ = 0;
};

std::string fixedString(const char* p, size_t n) {
    size_t len = 0;
    while (len < n && p[len] != '\0') ++len;
    return std::string(p, len);
}

glm::vec3 directionFromRadians(float theta, float phi) {
    if (theta == 0.0f) return {0.0f, 0.0f, 1.0f};
    double t = theta, p = phi;
    return glm::vec3(float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)),
                     float(std::cos(t)));
}

// Signature, meta block, sampling, size, rotations and the DFMF colour block.
void readHeaderFields(FileReader& in, Ubo2014Header& h) {
    char sig[10] = {};
    in.bytes(sig, 9, "signature");
    if (std::memcmp(sig, "!DFMF08FC", 9) != 0) {
        std::string got = fixedString(sig, 9);
        for (char& c : got)
            if (c < 32 || c > 126) c = '?';
        if (sig[0] == '!')
            in.fail("signature '" + got +
                    "' is a UBO format this build does not read (only DFMF, '!DFMF08FC[R]')");
        in.fail("not a UBO2014 DFMF file (signature '" + got + "', expected '!DFMF08FC')");
    }
    h.signature = "!DFMF08FC";
    // An optional 'R' (rotations stored) precedes the meta block, whose first field is its
    // size. A size whose low byte is 0x52 ('R') would be ambiguous, so the 'R' reading is
    // taken only when it yields a plausible size (real files all carry the 'R').
    const uint64_t afterSignature = in.offset();
    uint8_t peek[9] = {};
    in.bytes(peek, std::min<uint64_t>(9, in.remaining()), "meta block size");
    uint32_t sizeR;
    std::memcpy(&sizeR, peek + 1, 4);
    h.rotationsStored = peek[0] == 'R' && sizeR >= 264 && sizeR < (1u << 24);
    if (h.rotationsStored) h.signature += 'R';
    in.seek(afterSignature + (h.rotationsStored ? 1 : 0));
    const uint64_t metaStart = in.offset();
    const uint32_t metaSize = in.read<uint32_t>("meta block size");
    h.metaSize = metaSize;
    h.metaVersion = in.read<uint32_t>("meta version");
    if (h.metaVersion > 4)
        in.fail("unsupported meta block version " + std::to_string(h.metaVersion) +
                " (supported: 1-4)");
    char text[80];
    in.bytes(text, 80, "measurement setup description");
    h.measurementSetup = fixedString(text, 80);
    in.bytes(text, 80, "image sensor description");
    h.imageSensor = fixedString(text, 80);
    in.bytes(text, 80, "light source description");
    h.lightSource = fixedString(text, 80);
    h.pixelsPerMm = in.read<float>("pixels per mm");
    float scale[3];
    in.bytes(scale, sizeof scale, "rgb scale");
    h.rgbScale = {scale[0], scale[1], scale[2]};
    if (h.metaVersion > 1) h.cosineInData = in.read<uint32_t>("cosine flag") != 0;
    if (h.metaVersion > 2) {
        uint32_t xmlBytes = in.read<uint32_t>("xml length");
        h.xml = in.string(xmlBytes, "xml (" + std::to_string(xmlBytes) + " bytes)");
    }
    h.channelNames = {"R", "G", "B"};
    if (h.metaVersion > 3) {
        uint32_t n = in.read<uint32_t>("channel count");
        in.need(in.product(n, 4, "channel count"), "channel names");
        h.channelNames.clear();
        for (uint32_t c = 0; c < n; ++c) {
            uint32_t len = in.read<uint32_t>("channel name length");
            h.channelNames.push_back(in.string(len, "channel name " + std::to_string(c)));
        }
    }
    if (in.offset() - metaStart != metaSize)
        in.fail("meta block size field says " + std::to_string(metaSize) + " bytes but its " +
                "fields (version " + std::to_string(h.metaVersion) + ") take " +
                std::to_string(in.offset() - metaStart));
    if (h.channelNames.size() != 3)
        in.fail("has " + std::to_string(h.channelNames.size()) +
                " colour channels; only 3-channel (RGB or decorrelated) files are supported");

    // Angular sampling: every view lists its lights; all views must list the same lights.
    uint32_t viewCount = in.read<uint32_t>("view count");
    if (viewCount == 0) in.fail("view count is 0");
    in.need(in.product(viewCount, 12, "view count"), "view directions");
    std::vector<float> firstLights;
    for (uint32_t v = 0; v < viewCount; ++v) {
        std::string field = "view " + std::to_string(v);
        float tp[2];
        in.bytes(tp, sizeof tp, field + " direction");
        h.views.directions.push_back(directionFromRadians(tp[0], tp[1]));
        uint32_t lightCount = in.read<uint32_t>(field + " light count");
        if (v == 0) {
            if (lightCount == 0) in.fail("view 0 has no lights");
            in.need(in.product(lightCount, 8, field + " light count"), field + " light directions");
            firstLights.resize(size_t(lightCount) * 2);
            in.bytes(firstLights.data(), firstLights.size() * 4, field + " light directions");
            for (uint32_t l = 0; l < lightCount; ++l)
                h.lights.directions.push_back(
                    directionFromRadians(firstLights[2 * l], firstLights[2 * l + 1]));
            continue;
        }
        if (lightCount != h.lights.directions.size())
            in.fail(field + " has " + std::to_string(lightCount) + " lights but view 0 has " +
                    std::to_string(h.lights.directions.size()) +
                    "; per-view light sets are not supported (the Bonn readers refuse them too)");
        std::vector<float> lights(size_t(lightCount) * 2);
        in.bytes(lights.data(), lights.size() * 4, field + " light directions");
        for (size_t i = 0; i < lights.size(); ++i)
            if (std::abs(lights[i] - firstLights[i]) > 1e-3f)
                in.fail(field + " light " + std::to_string(i / 2) +
                        " differs from view 0's; per-view light sets are not supported");
    }
    try {
        validateSampling(h.lights, "light directions");
        validateSampling(h.views, "view directions");
    } catch (const Error& e) {
        in.fail(e.what());
    }
    uint32_t w = in.read<uint32_t>("width"), ht = in.read<uint32_t>("height");
    if (w == 0 || ht == 0 || w > (1u << 20) || ht > (1u << 20))
        in.fail("implausible size " + std::to_string(w) + " x " + std::to_string(ht));
    h.width = int(w);
    h.height = int(ht);
    if (h.rotationsStored) {
        h.rotationCount = in.read<uint32_t>("rotation count");
        in.skip(in.product(h.rotationCount, 36, "rotation count"),
                std::to_string(h.rotationCount) + " rotations");
    }
    h.maxComponents = in.read<uint32_t>("component count");
    h.colorModel = in.read<int32_t>("colour model");
    if (!isSupportedDfmfColorModel(h.colorModel)) {
        try {
            unsupportedModel(h.colorModel);
        } catch (const Error& e) {
            in.fail(e.what());
        }
    }
    in.bytes(h.colorMean.data(), 12, "colour mean");
    in.bytes(h.colorTransform.data(), 36, "colour transform");
}

struct ChannelBlock {
    int scalarBytes;
    uint32_t components, rows, cols;
    uint64_t payloadBytes;  // S, U and SxV
};

ChannelBlock readChannelBlock(FileReader& in, const Ubo2014Header& h, int c) {
    std::string field = "channel " + std::to_string(c);
    ChannelBlock b;
    b.scalarBytes = in.read<uint8_t>(field + " scalar size");
    if (b.scalarBytes != 2 && b.scalarBytes != 4 && b.scalarBytes != 8)
        in.fail(field + " scalar size is " + std::to_string(b.scalarBytes) +
                " (expected 2 half, 4 float or 8 double)");
    b.components = in.read<uint32_t>(field + " component count");
    b.rows = in.read<uint32_t>(field + " row count");
    b.cols = in.read<uint32_t>(field + " column count");
    uint64_t expectRows = uint64_t(h.views.directions.size()) * h.lights.directions.size();
    uint64_t expectCols = uint64_t(h.width) * h.height;
    if (b.rows != expectRows)
        in.fail(field + " has " + std::to_string(b.rows) +
                " rows but views × lights = " + std::to_string(expectRows));
    if (b.cols != expectCols)
        in.fail(field + " has " + std::to_string(b.cols) +
                " columns but width × height = " + std::to_string(expectCols));
    uint64_t scalars =
        in.product(uint64_t(b.rows) + b.cols + 1, b.components, field + " component count");
    b.payloadBytes = in.product(scalars, uint64_t(b.scalarBytes), field + " component count");
    in.need(b.payloadBytes,
            field + " factors (" + std::to_string(b.components) + " components, S + U + SxV)");
    return b;
}

void convertScalars(const uint8_t* src, int scalarBytes, size_t count, float* dst) {
    switch (scalarBytes) {
        case 2:
            for (size_t i = 0; i < count; ++i) {
                uint16_t bits;
                std::memcpy(&bits, src + 2 * i, 2);
                Imath::half v;
                v.setBits(bits);
                dst[i] = float(v);
            }
            break;
        case 4:
            std::memcpy(dst, src, count * 4);
            break;
        default:
            for (size_t i = 0; i < count; ++i) {
                double v;
                std::memcpy(&v, src + 8 * i, 8);
                dst[i] = float(v);
            }
    }
}

}  // namespace

bool isSupportedDfmfColorModel(int model) {
    return model == 0 || model == 1 || model == 9 || model == 10 || model == 11 || model == 12;
}

glm::vec3 dfmfToRgb(int model, const glm::vec3& channels) {
    glm::vec3 out;
    withModel(model, [&](auto m) { out = toRgb<decltype(m)::value>(channels); });
    return out;
}

// --- Ubo2014Btf ----------------------------------------------------------------------------

Ubo2014Btf::Ubo2014Btf(DfmfModel model) : model_(std::move(model)) {
    if (model_.width <= 0 || model_.height <= 0) throw Error("UBO2014 BTF size must be positive");
    if (!isSupportedDfmfColorModel(model_.colorModel)) unsupportedModel(model_.colorModel);
    validateSampling(model_.lights, "UBO2014 light sampling");
    validateSampling(model_.views, "UBO2014 view sampling");
    const size_t nl = model_.lights.directions.size(), nv = model_.views.directions.size();
    rowCount_ = int(nl * nv);
    const size_t texels = size_t(model_.width) * model_.height;
    for (int c = 0; c < 3; ++c) {
        const DfmfChannel& ch = model_.channels[c];
        if (ch.components < 0 || ch.uByComponent.size() != size_t(ch.components) * rowCount_ ||
            ch.sxv.size() != size_t(ch.components) * texels)
            throw Error("UBO2014 channel " + std::to_string(c) +
                        " factor sizes do not match its component count");
    }
    if (model_.lightCosinePower < -1 || model_.lightCosinePower > 1)
        throw Error("UBO2014 light cosine power must be -1, 0 or 1");
    lightScale_.assign(nl, 1.0f);
    for (size_t l = 0; l < nl; ++l) {
        const float c = std::max(model_.lights.directions[l].z, kDfmfMinCosine);
        if (model_.lightCosinePower == -1) lightScale_[l] = 1.0f / c;
        if (model_.lightCosinePower == 1) lightScale_[l] = model_.lights.directions[l].z;
    }
}

glm::vec3 Ubo2014Btf::value(int x, int y, int light, int view) const {
    const size_t texel = size_t(y) * model_.width + x;
    const size_t row = size_t(view) * model_.lights.directions.size() + light;
    glm::vec3 c(0.0f);
    for (int ch = 0; ch < 3; ++ch) {
        const DfmfChannel& f = model_.channels[ch];
        const float* s = f.sxv.data() + texel * f.components;
        float sum = 0.0f;
        for (int k = 0; k < f.components; ++k)
            sum += f.uByComponent[size_t(k) * rowCount_ + row] * s[k];
        c[ch] = sum;
    }
    return dfmfToRgb(model_.colorModel, c) * lightScale_[light];
}

void Ubo2014Btf::abrdfRow(int y, int x0, int count, float* out) const {
    if (y < 0 || y >= model_.height || x0 < 0 || count < 0 || x0 + count > model_.width)
        throw Error("UBO2014 abrdfRow outside the image");
    // Texels are reconstructed in batches: for each block of rows (directions) the block of U
    // (C × kRowBlock floats) stays in L1/L2 while every texel of the batch accumulates its
    // sum as contiguous axpy's, which vectorise.
    constexpr int kBatch = 8, kRowBlock = 256;
    const int rows = rowCount_;
    const int nl = int(model_.lights.directions.size());
    const int batches = (count + kBatch - 1) / kBatch;
    // Batches are independent (each writes its own texels), so the result does not depend on
    // the thread count; a call from inside a parallel loop runs serially.
    parallelFor(0, batches, 1, [&](int64_t first, int64_t last) {
        thread_local std::vector<float> acc;
        acc.resize(size_t(3) * kBatch * rows);
        for (int64_t batch = first; batch < last; ++batch) {
            const int b0 = int(batch) * kBatch;
            const int nb = std::min(kBatch, count - b0);
            for (int ch = 0; ch < 3; ++ch) {
                const DfmfChannel& f = model_.channels[ch];
                const int C = f.components;
                for (int r0 = 0; r0 < rows; r0 += kRowBlock) {
                    const int nr = std::min(kRowBlock, rows - r0);
                    for (int t = 0; t < nb; ++t) {
                        float* a = acc.data() + (size_t(ch) * kBatch + t) * rows + r0;
                        std::fill(a, a + nr, 0.0f);
                        const float* s =
                            f.sxv.data() + (size_t(y) * model_.width + x0 + b0 + t) * C;
                        for (int k = 0; k < C; ++k) {
                            const float sk = s[k];
                            const float* u = f.uByComponent.data() + size_t(k) * rows + r0;
                            for (int r = 0; r < nr; ++r) a[r] += u[r] * sk;
                        }
                    }
                }
            }
            withModel(model_.colorModel, [&](auto m) {
                constexpr int M = decltype(m)::value;
                for (int t = 0; t < nb; ++t) {
                    const float* a0 = acc.data() + (size_t(0) * kBatch + t) * rows;
                    const float* a1 = acc.data() + (size_t(1) * kBatch + t) * rows;
                    const float* a2 = acc.data() + (size_t(2) * kBatch + t) * rows;
                    float* o = out + size_t(b0 + t) * rows * 3;
                    for (int r = 0, l = 0; r < rows; ++r) {
                        glm::vec3 rgb = toRgb<M>(glm::vec3(a0[r], a1[r], a2[r])) * lightScale_[l];
                        o[3 * r] = rgb.x;
                        o[3 * r + 1] = rgb.y;
                        o[3 * r + 2] = rgb.z;
                        if (++l == nl) l = 0;
                    }
                }
            });
        }
    });
}

size_t Ubo2014Btf::memoryBytes() const {
    size_t bytes = sizeof(*this) + lightScale_.size() * sizeof(float);
    for (const auto& ch : model_.channels)
        bytes += (ch.uByComponent.size() + ch.sxv.size()) * sizeof(float);
    return bytes +
           (model_.lights.directions.size() + model_.views.directions.size()) * sizeof(glm::vec3);
}

uint64_t Ubo2014Btf::contentHash() const {
    Hasher h;
    h.add(uint64_t(0x55424f32303134ull));  // "UBO2014": differs from a BtfData hash
    h.add(model_.width).add(model_.height).add(model_.colorModel).add(model_.lightCosinePower);
    for (const auto* s : {&model_.lights, &model_.views}) {
        h.add(uint64_t(s->directions.size()));
        h.bytes(s->directions.data(), s->directions.size() * sizeof(glm::vec3));
    }
    for (const auto& ch : model_.channels) {
        h.add(ch.components);
        h.bytes(ch.uByComponent.data(), ch.uByComponent.size() * sizeof(float));
        h.bytes(ch.sxv.data(), ch.sxv.size() * sizeof(float));
    }
    return h.value();
}

// --- reading --------------------------------------------------------------------------------

Ubo2014Header readUbo2014Header(const std::filesystem::path& path) {
    FileReader in(path);
    Ubo2014Header h;
    h.fileBytes = in.size();
    readHeaderFields(in, h);
    for (int c = 0; c < 3; ++c) {
        ChannelBlock b = readChannelBlock(in, h, c);
        h.channels.push_back({b.scalarBytes, b.components});
        in.skip(b.payloadBytes, "channel " + std::to_string(c) + " factors");
    }
    return h;
}

std::shared_ptr<const Ubo2014Btf> loadUbo2014(const std::filesystem::path& path,
                                              const Ubo2014Options& options) {
    FileReader in(path);
    Ubo2014Header h;
    h.fileBytes = in.size();
    readHeaderFields(in, h);
    DfmfModel model;
    model.width = h.width;
    model.height = h.height;
    model.lights = h.lights;
    model.views = h.views;
    model.colorModel = h.colorModel;
    switch (options.cosine) {
        case DfmfCosine::IncludeCosine:
            model.lightCosinePower = h.cosineInData ? 0 : 1;
            break;
        case DfmfCosine::DivideWhenFlagged:
            model.lightCosinePower = h.cosineInData ? -1 : 0;
            break;
        case DfmfCosine::AsStored:
            model.lightCosinePower = 0;
            break;
    }
    std::vector<uint8_t> raw;
    for (int c = 0; c < 3; ++c) {
        if (options.cancel) options.cancel->checkCancelled();
        const std::string field = "channel " + std::to_string(c);
        ChannelBlock b = readChannelBlock(in, h, c);  // validated against the length first
        DfmfChannel& ch = model.channels[c];
        ch.components = int(b.components);
        const size_t C = b.components, rows = b.rows, cols = b.cols;
        in.skip(C * b.scalarBytes, field + " singular values");  // already folded into SxV
        raw.resize(rows * C * b.scalarBytes);
        in.bytes(raw.data(), raw.size(), field + " U");
        std::vector<float> u(rows * C);
        convertScalars(raw.data(), b.scalarBytes, u.size(), u.data());
        ch.uByComponent.resize(rows * C);
        for (size_t r = 0; r < rows; ++r)
            for (size_t k = 0; k < C; ++k) ch.uByComponent[k * rows + r] = u[r * C + k];
        raw.resize(cols * C * b.scalarBytes);
        in.bytes(raw.data(), raw.size(), field + " SxV");
        ch.sxv.resize(cols * C);
        const uint8_t* src = raw.data();
        float* dst = ch.sxv.data();
        const int sb = b.scalarBytes;
        parallelFor(0, int64_t(cols), 4096, [&](int64_t a, int64_t e) {
            convertScalars(src + a * C * sb, sb, size_t(e - a) * C, dst + a * C);
        });
        for (float v : ch.sxv)
            if (!std::isfinite(v)) in.fail(field + " SxV holds a non-finite value");
        for (float v : ch.uByComponent)
            if (!std::isfinite(v)) in.fail(field + " U holds a non-finite value");
        raw.clear();
        if (options.progress) options.progress(float(c + 1) / 3.0f);
    }
    return std::make_shared<const Ubo2014Btf>(std::move(model));
}

std::string describeUbo2014(const Ubo2014Header& h) {
    std::ostringstream s;
    s << "ubo2014 (Bonn DFMF '" << h.signature << "', meta version " << h.metaVersion
      << ", colour model " << h.colorModel << ", cosine "
      << (h.cosineInData ? "in data" : "not in data") << ", channels";
    for (size_t c = 0; c < h.channels.size(); ++c) {
        const char* type = h.channels[c].scalarBytes == 2   ? "half"
                           : h.channels[c].scalarBytes == 4 ? "float"
                                                            : "double";
        s << (c ? ", " : " ") << (c < h.channelNames.size() ? h.channelNames[c] : "?") << ":"
          << h.channels[c].components << " " << type;
    }
    s << ", " << h.rotationCount << " rotations)";
    return s.str();
}

}  // namespace mg
