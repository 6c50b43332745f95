#include "nodes/btf/btf_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Imath/half.h>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <vector>

#include "graph/atomic_file.h"
#include "graph/mapped_file.h"
#include "graph/error.h"
#include "graph/hash.h"
#include "nodes/btf/btf_data.h"

static_assert(std::endian::native == std::endian::little,
              ".mgbtf is little-endian and read by memory-mapping");

namespace mg {

namespace {

constexpr uint32_t kLayoutTexelViewLight = 0;  // see btf_data.h
constexpr uint32_t kScalarHalf = 1;
constexpr uint32_t kMaxDimension = 1 << 16;
constexpr uint32_t kMaxDirections = 1 << 16;
constexpr size_t kPayloadAlignment = 64;

struct Header {
    uint32_t version, width, height, lightCount, viewCount, layout, channels, scalarType;
    uint64_t payloadOffset, payloadBytes;
};

template <typename T>
void put(std::string& out, T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

size_t directionBytes(uint32_t lights, uint32_t views) {
    return (size_t(lights) + views) * 3 * sizeof(float);
}

size_t payloadOffsetFor(uint32_t lights, uint32_t views) {
    size_t end = kMgbtfFixedHeaderBytes + directionBytes(lights, views);
    return (end + kPayloadAlignment - 1) / kPayloadAlignment * kPayloadAlignment;
}

class MappedBtf final : public Btf {
public:
    MappedBtf(std::unique_ptr<MappedFile> map, const Header& h, AngularSampling lights,
              AngularSampling views)
        : map_(std::move(map)), header_(h), lights_(std::move(lights)), views_(std::move(views)),
          values_(reinterpret_cast<const half*>(map_->data() + h.payloadOffset)),
          texelStride_(abrdfValueCount(h.lightCount, h.viewCount)) {}

    int width() const override { return int(header_.width); }
    int height() const override { return int(header_.height); }
    const AngularSampling& lights() const override { return lights_; }
    const AngularSampling& views() const override { return views_; }
    glm::vec3 value(int x, int y, int light, int view) const override {
        const half* p = values_ + (size_t(y) * header_.width + x) * texelStride_ +
                        (size_t(view) * header_.lightCount + light) * 3;
        return {float(p[0]), float(p[1]), float(p[2])};
    }
    // The mapped pages belong to the page cache, not to the value cache's budget.
    size_t memoryBytes() const override {
        return sizeof(*this) + (lights_.directions.size() + views_.directions.size()) * 12;
    }
    uint64_t contentHash() const override {
        std::call_once(hashOnce_, [&] {
            Hasher h;
            h.bytes(map_->data(), map_->size());
            hash_ = h.value();
        });
        return hash_;
    }

private:
    std::unique_ptr<MappedFile> map_;
    Header header_;
    AngularSampling lights_, views_;
    const half* values_;
    size_t texelStride_;
    mutable std::once_flag hashOnce_;
    mutable uint64_t hash_ = 0;
};

}  // namespace

void writeMgbtf(const std::filesystem::path& path, const Btf& btf) {
    const auto& L = btf.lights().directions;
    const auto& V = btf.views().directions;
    Header h{kMgbtfVersion, uint32_t(btf.width()), uint32_t(btf.height()), uint32_t(L.size()),
             uint32_t(V.size()), kLayoutTexelViewLight, 3, kScalarHalf, 0, 0};
    h.payloadOffset = payloadOffsetFor(h.lightCount, h.viewCount);
    const size_t texelValues = abrdfValueCount(L.size(), V.size());
    h.payloadBytes = uint64_t(h.width) * h.height * texelValues * sizeof(half);

    std::string head(kMgbtfMagic, sizeof kMgbtfMagic);
    for (uint32_t v : {h.version, h.width, h.height, h.lightCount, h.viewCount, h.layout,
                       h.channels, h.scalarType})
        put(head, v);
    put(head, h.payloadOffset);
    put(head, h.payloadBytes);
    for (const auto* dirs : {&L, &V})
        for (const glm::vec3& d : *dirs) put(head, d.x), put(head, d.y), put(head, d.z);
    head.resize(h.payloadOffset, '\0');

    const auto* data = dynamic_cast<const BtfData*>(&btf);
    writeViaTempFile(path, [&](const std::filesystem::path& temp) {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error("cannot write BTF file '" + path.string() + "'");
        out.write(head.data(), std::streamsize(head.size()));
        if (data) {
            out.write(reinterpret_cast<const char*>(data->values().data()),
                      std::streamsize(data->values().size() * sizeof(half)));
        } else {
            std::vector<half> texel(texelValues);
            for (int y = 0; y < btf.height(); ++y)
                for (int x = 0; x < btf.width(); ++x) {
                    size_t k = 0;
                    for (size_t v = 0; v < V.size(); ++v)
                        for (size_t l = 0; l < L.size(); ++l) {
                            glm::vec3 c = btf.value(x, y, int(l), int(v));
                            texel[k++] = half(c.x), texel[k++] = half(c.y), texel[k++] = half(c.z);
                        }
                    out.write(reinterpret_cast<const char*>(texel.data()),
                              std::streamsize(texel.size() * sizeof(half)));
                }
        }
        out.flush();
        if (!out) throw Error("writing BTF file '" + path.string() + "' failed (disk full?)");
    });
}

std::shared_ptr<const Btf> openMgbtf(const std::filesystem::path& path) {
    auto map = std::make_unique<MappedFile>(path, "BTF file");
    const std::string file = "BTF file '" + path.string() + "'";
    const unsigned char* bytes = map->data();
    const size_t size = map->size();
    auto fail = [&](const std::string& msg) -> void { throw Error(file + ": " + msg); };

    if (size < sizeof kMgbtfMagic || std::memcmp(bytes, kMgbtfMagic, sizeof kMgbtfMagic) != 0)
        fail("not an .mgbtf file (wrong magic)");
    if (size < kMgbtfFixedHeaderBytes)
        fail("truncated header (" + std::to_string(size) + " bytes, need " +
             std::to_string(kMgbtfFixedHeaderBytes) + ")");
    Header h{};
    size_t at = sizeof kMgbtfMagic;
    auto u32 = [&] { uint32_t v; std::memcpy(&v, bytes + at, 4); at += 4; return v; };
    auto u64 = [&] { uint64_t v; std::memcpy(&v, bytes + at, 8); at += 8; return v; };
    h.version = u32();
    h.width = u32(), h.height = u32(), h.lightCount = u32(), h.viewCount = u32();
    h.layout = u32(), h.channels = u32(), h.scalarType = u32();
    h.payloadOffset = u64(), h.payloadBytes = u64();

    if (h.version != kMgbtfVersion)
        fail("unsupported version " + std::to_string(h.version) + " (this build reads " +
             std::to_string(kMgbtfVersion) + ")");
    auto checkRange = [&](const char* field, uint32_t v, uint32_t max) {
        if (v == 0 || v > max)
            fail(std::string("field '") + field + "' = " + std::to_string(v) + " outside [1, " +
                 std::to_string(max) + "]");
    };
    checkRange("width", h.width, kMaxDimension);
    checkRange("height", h.height, kMaxDimension);
    checkRange("lightCount", h.lightCount, kMaxDirections);
    checkRange("viewCount", h.viewCount, kMaxDirections);
    if (h.layout != kLayoutTexelViewLight) fail("unsupported layout " + std::to_string(h.layout));
    if (h.channels != 3) fail("field 'channels' = " + std::to_string(h.channels) + ", expected 3");
    if (h.scalarType != kScalarHalf)
        fail("unsupported scalar type " + std::to_string(h.scalarType) + " (1 = half)");
    const size_t dirEnd = kMgbtfFixedHeaderBytes + directionBytes(h.lightCount, h.viewCount);
    if (size < dirEnd)
        fail("truncated direction lists (file has " + std::to_string(size) + " bytes, lists end at " +
             std::to_string(dirEnd) + ")");
    if (h.payloadOffset < dirEnd || h.payloadOffset % sizeof(half) != 0)
        fail("field 'payloadOffset' = " + std::to_string(h.payloadOffset) +
             " overlaps the header or is misaligned");
    // All factors are < 2^16 (dimensions, directions) or 6, so this product fits in 64 bits.
    const uint64_t expected = uint64_t(h.width) * h.height * h.lightCount * h.viewCount * 3 * 2;
    if (h.payloadBytes != expected)
        fail("field 'payloadBytes' = " + std::to_string(h.payloadBytes) + " but width × height × "
             "lights × views × 3 halves = " + std::to_string(expected));
    if (h.payloadOffset > size || size - h.payloadOffset < h.payloadBytes)
        fail("truncated payload (file has " + std::to_string(size) + " bytes, payload needs " +
             std::to_string(h.payloadOffset) + " + " + std::to_string(h.payloadBytes) + ")");

    auto readDirections = [&](uint32_t count, const char* what) {
        AngularSampling s;
        for (uint32_t i = 0; i < count; ++i) {
            float xyz[3];
            std::memcpy(xyz, bytes + at, sizeof xyz);
            at += sizeof xyz;
            s.directions.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        try {
            validateSampling(s, what);
        } catch (const Error& e) {
            fail(e.what());
        }
        return s;
    };
    AngularSampling lights = readDirections(h.lightCount, "light directions");
    AngularSampling views = readDirections(h.viewCount, "view directions");
    return std::make_shared<MappedBtf>(std::move(map), h, std::move(lights), std::move(views));
}

}  // namespace mg
