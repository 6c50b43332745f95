#include "nodes/database/btf_database.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "graph/atomic_file.h"
#include "graph/mapped_file.h"
#include "graph/error.h"
#include "graph/hash.h"

namespace mg {

namespace {

uint64_t alignUp(uint64_t v) { return (v + kMgdbAlignment - 1) / kMgdbAlignment * kMgdbAlignment; }

template <typename T>
void put(std::string& out, size_t offset, T value) {
    std::memcpy(out.data() + offset, &value, sizeof(T));
}
template <typename T>
T get(const unsigned char* data, size_t offset) {
    T v;
    std::memcpy(&v, data + offset, sizeof(T));
    return v;
}

}  // namespace

BtfDatabase::BtfDatabase(Tables tables) : t_(std::move(tables)) {
    const size_t m = t_.materials.size();
    abrdfSize_ = int(t_.lights.directions.size() * t_.views.directions.size() * 3);
    if (t_.clusters < 1 || t_.clusters > 65535) throw Error("BTF database: bad cluster count");
    if (t_.clusterTable.size() != size_t(t_.clusters) * abrdfSize_ * (t_.components + 1))
        throw Error("BTF database: cluster table size mismatch");
    if (t_.clusterIds.size() != m || t_.coefficients.size() != m)
        throw Error("BTF database: per-material table count mismatch");
    t_.heights.resize(m);
    for (size_t i = 0; i < m; ++i) {
        const size_t n = size_t(t_.materials[i].width) * t_.materials[i].height;
        if (t_.clusterIds[i].size() != n || t_.coefficients[i].size() != n * t_.components)
            throw Error("BTF database: tables of material '" + t_.materials[i].name +
                        "' do not match its size");
        if (t_.materials[i].traits.size() != t_.traitNames.size())
            throw Error("BTF database: material '" + t_.materials[i].name +
                        "' has the wrong number of trait scores");
    }
    bindOwned();
    computeHash();
}

void BtfDatabase::bindOwned() {
    clusterTable_ = t_.clusterTable.data();
    ids_.clear();
    coefs_.clear();
    for (size_t i = 0; i < t_.materials.size(); ++i) {
        ids_.push_back(t_.clusterIds[i].data());
        coefs_.push_back(t_.coefficients[i].data());
    }
}

void BtfDatabase::computeHash() {
    Hasher h;
    h.add("mgdb").add(uint64_t(t_.clusters)).add(uint64_t(t_.components));
    for (const auto* s : {&t_.lights, &t_.views})
        for (const auto& d : s->directions) h.add(d.x).add(d.y).add(d.z);
    for (const auto& n : t_.traitNames) h.add(n);
    h.bytes(clusterTable_, size_t(t_.clusters) * abrdfSize_ * (t_.components + 1) * sizeof(half));
    for (size_t i = 0; i < t_.materials.size(); ++i) {
        const auto& mi = t_.materials[i];
        const size_t n = size_t(mi.width) * mi.height;
        h.add(mi.name).add(uint64_t(mi.width)).add(uint64_t(mi.height));
        for (float s : mi.traits) h.add(s);
        h.bytes(ids_[i], n * sizeof(uint16_t));
        h.bytes(coefs_[i], n * t_.components * sizeof(half));
        h.add(t_.heights[i].contentHash());
    }
    contentHash_ = h.value();
}

size_t BtfDatabase::memoryBytes() const {
    // A mapped database costs address space, not cache budget; count what is resident-owned.
    size_t bytes = sizeof(*this) + t_.clusterTable.size() * sizeof(half);
    for (size_t i = 0; i < t_.materials.size(); ++i) {
        bytes += t_.clusterIds[i].size() * sizeof(uint16_t) +
                 t_.coefficients[i].size() * sizeof(half) + t_.heights[i].memoryBytes();
    }
    return bytes;
}

int BtfDatabase::findMaterial(const std::string& name) const {
    for (size_t i = 0; i < t_.materials.size(); ++i)
        if (t_.materials[i].name == name) return int(i);
    return -1;
}

const Image* BtfDatabase::heightfield(int material) const {
    const Image& h = t_.heights.at(size_t(material));
    return h.empty() ? nullptr : &h;
}

uint64_t BtfDatabase::compressedBytes() const {
    uint64_t bytes = uint64_t(t_.clusters) * abrdfSize_ * (t_.components + 1) * sizeof(half);
    for (const auto& mi : t_.materials)
        bytes += uint64_t(mi.width) * mi.height * (sizeof(uint16_t) + t_.components * sizeof(half));
    return bytes;
}

uint64_t BtfDatabase::sourceBytes() const {
    uint64_t bytes = 0;
    for (const auto& mi : t_.materials) bytes += uint64_t(mi.width) * mi.height * abrdfSize_ * 2;
    return bytes;
}

glm::vec3 BtfDatabase::valueAtIndex(int material, size_t texel, int light, int view) const {
    const int c = t_.components;
    const size_t row = size_t(c + 1);
    const int k = ids_[material][texel];
    const half* coef = coefs_[material] + texel * c;
    const size_t d = (size_t(view) * t_.lights.directions.size() + size_t(light)) * 3;
    const half* table = clusterTable_ + (size_t(k) * abrdfSize_ + d) * row;
    float cf[64];
    const int cc = c < 64 ? c : 64;
    for (int j = 0; j < cc; ++j) cf[j] = float(coef[j]);
    glm::vec3 rgb;
    for (int ch = 0; ch < 3; ++ch) {
        const half* r = table + ch * row;
        float v = float(r[0]);
        for (int j = 0; j < cc; ++j) v += cf[j] * float(r[1 + j]);
        rgb[ch] = v;
    }
    return rgb;
}

glm::vec3 BtfDatabase::value(int material, int x, int y, int light, int view) const {
    const auto& mi = t_.materials[size_t(material)];
    const size_t texel = size_t(wrapIndex(y, mi.height)) * mi.width + wrapIndex(x, mi.width);
    return valueAtIndex(material, texel, light, view);
}

void BtfDatabase::reconstructAbrdf(int material, int x, int y, float* out) const {
    const auto& mi = t_.materials[size_t(material)];
    const size_t texel = size_t(wrapIndex(y, mi.height)) * mi.width + wrapIndex(x, mi.width);
    const int c = t_.components;
    const int k = ids_[material][texel];
    const half* coef = coefs_[material] + texel * c;
    float cf[64];
    const int cc = c < 64 ? c : 64;
    for (int j = 0; j < cc; ++j) cf[j] = float(coef[j]);
    const half* table = clusterTable_ + size_t(k) * abrdfSize_ * (c + 1);
    for (int d = 0; d < abrdfSize_; ++d) {
        const half* r = table + size_t(d) * (c + 1);
        float v = float(r[0]);
        for (int j = 0; j < cc; ++j) v += cf[j] * float(r[1 + j]);
        out[d] = v;
    }
}

BtfDatabase::Tables BtfDatabase::copyTables() const {
    Tables t;
    t.lights = t_.lights;
    t.views = t_.views;
    t.traitNames = t_.traitNames;
    t.materials = t_.materials;
    t.clusters = t_.clusters;
    t.components = t_.components;
    t.build = t_.build;
    t.heights = t_.heights;
    t.clusterTable.assign(clusterTable_,
                          clusterTable_ + size_t(t_.clusters) * abrdfSize_ * (t_.components + 1));
    for (size_t i = 0; i < t_.materials.size(); ++i) {
        const size_t n = size_t(t_.materials[i].width) * t_.materials[i].height;
        t.clusterIds.emplace_back(ids_[i], ids_[i] + n);
        t.coefficients.emplace_back(coefs_[i], coefs_[i] + n * t_.components);
    }
    return t;
}

// ---- writing ----------------------------------------------------------------------------------

void BtfDatabase::write(const std::filesystem::path& path) const {
    const uint64_t nL = t_.lights.directions.size(), nV = t_.views.directions.size();
    const uint64_t m = t_.materials.size();
    const uint64_t c = uint64_t(t_.components);

    QJsonObject meta;
    QJsonArray traits;
    for (const auto& n : t_.traitNames) traits.append(QString::fromStdString(n));
    meta["traits"] = traits;
    QJsonArray mats;
    for (const auto& mi : t_.materials) {
        QJsonObject o;
        o["name"] = QString::fromStdString(mi.name);
        QJsonArray s;
        for (float v : mi.traits) s.append(double(v));
        o["traits"] = s;
        o["relative_rmse"] = mi.relativeRmse;
        mats.append(o);
    }
    meta["materials"] = mats;
    QJsonObject b;
    b["eigen_images"] = t_.build.eigenImages;
    b["kmeans_iterations"] = t_.build.iterations;
    b["build_seconds"] = t_.build.buildSeconds;
    b["inputs_hash"] = QString::fromStdString(t_.build.inputsHash);
    b["source_bytes"] = double(t_.build.sourceBytes);
    meta["build"] = b;
    const std::string json = QJsonDocument(meta).toJson(QJsonDocument::Compact).toStdString();

    const uint64_t directionsOffset = kMgdbHeaderBytes;
    const uint64_t materialTableOffset = directionsOffset + (nL + nV) * 3 * sizeof(float);
    const uint64_t metadataOffset = materialTableOffset + m * kMgdbMaterialRecordBytes;
    const uint64_t clusterTableOffset = alignUp(metadataOffset + json.size());
    const uint64_t clusterTableBytes = t_.clusterTable.size() * sizeof(half);
    uint64_t end = clusterTableOffset + clusterTableBytes;
    struct Offsets { uint64_t ids, coefs, height; };
    std::vector<Offsets> offs(m);
    for (uint64_t i = 0; i < m; ++i) {
        const uint64_t n = uint64_t(t_.materials[i].width) * t_.materials[i].height;
        offs[i].ids = alignUp(end);
        offs[i].coefs = alignUp(offs[i].ids + n * sizeof(uint16_t));
        end = offs[i].coefs + n * c * sizeof(half);
        if (!t_.heights[i].empty()) {
            offs[i].height = alignUp(end);
            end = offs[i].height + n * sizeof(float);
        } else {
            offs[i].height = 0;
        }
    }
    std::string out(end, '\0');
    std::memcpy(out.data(), kMgdbMagic, 8);
    put<uint32_t>(out, 8, kMgdbVersion);
    put<uint32_t>(out, 12, 0);
    put<uint32_t>(out, 16, uint32_t(nL));
    put<uint32_t>(out, 20, uint32_t(nV));
    put<uint32_t>(out, 24, uint32_t(m));
    put<uint32_t>(out, 28, uint32_t(t_.traitNames.size()));
    put<uint32_t>(out, 32, uint32_t(t_.clusters));
    put<uint32_t>(out, 36, uint32_t(c));
    put<uint64_t>(out, 40, end);
    put<uint64_t>(out, 48, directionsOffset);
    put<uint64_t>(out, 56, materialTableOffset);
    put<uint64_t>(out, 64, metadataOffset);
    put<uint64_t>(out, 72, json.size());
    put<uint64_t>(out, 80, clusterTableOffset);
    put<uint64_t>(out, 88, clusterTableBytes);
    size_t p = directionsOffset;
    for (const auto* s : {&t_.lights, &t_.views})
        for (const auto& d : s->directions)
            for (int k = 0; k < 3; ++k, p += 4) put<float>(out, p, d[k]);
    for (uint64_t i = 0; i < m; ++i) {
        const size_t r = materialTableOffset + i * kMgdbMaterialRecordBytes;
        const auto& mi = t_.materials[i];
        const uint64_t n = uint64_t(mi.width) * mi.height;
        put<uint32_t>(out, r, uint32_t(mi.width));
        put<uint32_t>(out, r + 4, uint32_t(mi.height));
        put<uint64_t>(out, r + 8, offs[i].ids);
        put<uint64_t>(out, r + 16, offs[i].coefs);
        put<uint64_t>(out, r + 24, offs[i].height);
        put<uint32_t>(out, r + 32, t_.heights[i].empty() ? 0u : 1u);
        std::memcpy(out.data() + offs[i].ids, ids_[i], n * sizeof(uint16_t));
        std::memcpy(out.data() + offs[i].coefs, coefs_[i], n * c * sizeof(half));
        if (!t_.heights[i].empty())
            std::memcpy(out.data() + offs[i].height, t_.heights[i].channel(0), n * sizeof(float));
    }
    std::memcpy(out.data() + metadataOffset, json.data(), json.size());
    std::memcpy(out.data() + clusterTableOffset, clusterTable_, clusterTableBytes);
    writeFileAtomic(path, out);
}

// ---- reading ----------------------------------------------------------------------------------

std::shared_ptr<const BtfDatabase> BtfDatabase::open(const std::filesystem::path& path) {
    auto map = std::make_shared<const MappedFile>(path, "BTF database");
    const std::string file = "BTF database '" + path.string() + "'";
    const unsigned char* d = map->data();
    const uint64_t size = map->size();
    auto fail = [&](const std::string& what) -> Error { return Error(file + ": " + what); };
    if (size < kMgdbHeaderBytes) {
        if (size >= 8 && std::memcmp(d, kMgdbMagic, 8) != 0)
            throw fail("not a .mgdb file (wrong magic)");
        throw fail("truncated header (" + std::to_string(size) + " bytes, need " +
                   std::to_string(kMgdbHeaderBytes) + ")");
    }
    if (std::memcmp(d, kMgdbMagic, 8) != 0) throw fail("not a .mgdb file (wrong magic)");
    const uint32_t version = get<uint32_t>(d, 8);
    if (version != kMgdbVersion)
        throw fail("unsupported version " + std::to_string(version) + " (this build reads " +
                   std::to_string(kMgdbVersion) + ")");
    const uint64_t nL = get<uint32_t>(d, 16), nV = get<uint32_t>(d, 20);
    const uint64_t m = get<uint32_t>(d, 24), traitCount = get<uint32_t>(d, 28);
    const uint64_t k = get<uint32_t>(d, 32), c = get<uint32_t>(d, 36);
    const uint64_t fileBytes = get<uint64_t>(d, 40);
    if (fileBytes != size)
        throw fail("file is " + std::to_string(size) + " bytes but its header records " +
                   std::to_string(fileBytes) + " (truncated or damaged)");
    if (nL < 1 || nL > 4096 || nV < 1 || nV > 4096) throw fail("bad light/view counts");
    if (m < 1 || m > 65535) throw fail("bad material count " + std::to_string(m));
    if (traitCount > 1024) throw fail("bad trait count " + std::to_string(traitCount));
    if (k < 1 || k > 65535) throw fail("bad cluster count " + std::to_string(k));
    if (c > 64) throw fail("bad component count " + std::to_string(c) + " (at most 64)");
    const uint64_t abrdf = nL * nV * 3;
    auto checkRange = [&](const char* field, uint64_t offset, uint64_t bytes, uint64_t align) {
        if (offset % align != 0)
            throw fail(std::string(field) + " offset " + std::to_string(offset) + " misaligned");
        if (offset > size || bytes > size - offset)
            throw fail(std::string(field) + " [" + std::to_string(offset) + ", +" +
                       std::to_string(bytes) + ") lies outside the file (" +
                       std::to_string(size) + " bytes)");
    };
    const uint64_t dirOff = get<uint64_t>(d, 48), matOff = get<uint64_t>(d, 56);
    const uint64_t metaOff = get<uint64_t>(d, 64), metaBytes = get<uint64_t>(d, 72);
    const uint64_t tableOff = get<uint64_t>(d, 80), tableBytes = get<uint64_t>(d, 88);
    checkRange("directions", dirOff, (nL + nV) * 12, 4);
    checkRange("material table", matOff, m * kMgdbMaterialRecordBytes, 8);
    checkRange("metadata", metaOff, metaBytes, 1);
    if (tableBytes != k * abrdf * (c + 1) * 2)
        throw fail("cluster table is " + std::to_string(tableBytes) + " bytes, expected " +
                   std::to_string(k * abrdf * (c + 1) * 2));
    checkRange("cluster table", tableOff, tableBytes, 2);

    auto db = std::shared_ptr<BtfDatabase>(new BtfDatabase());
    Tables& t = db->t_;
    t.clusters = int(k);
    t.components = int(c);
    size_t p = dirOff;
    for (auto* s : {&t.lights, &t.views}) {
        const uint64_t n = (s == &t.lights) ? nL : nV;
        for (uint64_t i = 0; i < n; ++i, p += 12) {
            glm::vec3 v(get<float>(d, p), get<float>(d, p + 4), get<float>(d, p + 8));
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) ||
                std::abs(v.x * v.x + v.y * v.y + v.z * v.z - 1.0f) > 1e-3f)
                throw fail("direction " + std::to_string(i) + " is not a unit vector");
            s->directions.push_back(v);
        }
    }

    // Metadata JSON: names and trait scores.
    QJsonParseError err{};
    QJsonDocument doc = QJsonDocument::fromJson(
        QByteArray(reinterpret_cast<const char*>(d + metaOff), qsizetype(metaBytes)), &err);
    if (err.error != QJsonParseError::NoError || !doc.isObject())
        throw fail("metadata is not valid JSON (" + err.errorString().toStdString() + ")");
    const QJsonObject meta = doc.object();
    const QJsonArray traits = meta["traits"].toArray();
    const QJsonArray mats = meta["materials"].toArray();
    if (uint64_t(traits.size()) != traitCount)
        throw fail("metadata lists " + std::to_string(traits.size()) + " traits, header " +
                   std::to_string(traitCount));
    if (uint64_t(mats.size()) != m)
        throw fail("metadata lists " + std::to_string(mats.size()) + " materials, header " +
                   std::to_string(m));
    for (const auto& v : traits) t.traitNames.push_back(v.toString().toStdString());
    const QJsonObject b = meta["build"].toObject();
    t.build.eigenImages = b["eigen_images"].toInt();
    t.build.iterations = b["kmeans_iterations"].toInt();
    t.build.buildSeconds = b["build_seconds"].toDouble();
    t.build.inputsHash = b["inputs_hash"].toString().toStdString();
    t.build.sourceBytes = uint64_t(b["source_bytes"].toDouble());

    db->mapping_ = map;
    db->abrdfSize_ = int(abrdf);
    db->clusterTable_ = reinterpret_cast<const half*>(d + tableOff);
    for (uint64_t i = 0; i < m; ++i) {
        const size_t r = matOff + i * kMgdbMaterialRecordBytes;
        DatabaseMaterialInfo mi;
        const QJsonObject mo = mats[qsizetype(i)].toObject();
        mi.name = mo["name"].toString().toStdString();
        mi.width = int(get<uint32_t>(d, r));
        mi.height = int(get<uint32_t>(d, r + 4));
        const std::string what = "material " + std::to_string(i) + " ('" + mi.name + "')";
        if (mi.width < 1 || mi.width > 65535 || mi.height < 1 || mi.height > 65535)
            throw fail(what + " has a bad size");
        const QJsonArray scores = mo["traits"].toArray();
        if (uint64_t(scores.size()) != traitCount)
            throw fail(what + " has " + std::to_string(scores.size()) + " trait scores, expected " +
                       std::to_string(traitCount));
        for (const auto& s : scores) mi.traits.push_back(float(s.toDouble()));
        mi.relativeRmse = mo["relative_rmse"].toDouble();
        const uint64_t n = uint64_t(mi.width) * mi.height;
        const uint64_t idsOff = get<uint64_t>(d, r + 8), coefOff = get<uint64_t>(d, r + 16);
        const uint64_t heightOff = get<uint64_t>(d, r + 24);
        const uint32_t hasHeight = get<uint32_t>(d, r + 32);
        checkRange((what + " cluster ids").c_str(), idsOff, n * 2, 2);
        checkRange((what + " coefficients").c_str(), coefOff, n * c * 2, 2);
        const auto* ids = reinterpret_cast<const uint16_t*>(d + idsOff);
        for (uint64_t j = 0; j < n; ++j)
            if (ids[j] >= k)
                throw fail(what + " texel " + std::to_string(j) + " names cluster " +
                           std::to_string(ids[j]) + " of " + std::to_string(k));
        Image h;
        if (hasHeight) {
            checkRange((what + " heightfield").c_str(), heightOff, n * 4, 4);
            h = Image::single(mi.width, mi.height);
            std::memcpy(h.channel(0), d + heightOff, n * 4);
        }
        t.heights.push_back(std::move(h));
        t.clusterIds.emplace_back();
        t.coefficients.emplace_back();
        db->ids_.push_back(ids);
        db->coefs_.push_back(reinterpret_cast<const half*>(d + coefOff));
        t.materials.push_back(std::move(mi));
    }
    db->computeHash();
    return db;
}

DatabaseMaterialBtf::DatabaseMaterialBtf(BtfDatabasePtr db, int material)
    : db_(std::move(db)), material_(material) {
    if (!db_ || material < 0 || material >= db_->materialCount())
        throw Error("BTF database has no material " + std::to_string(material));
}

uint64_t DatabaseMaterialBtf::contentHash() const {
    return Hasher().add("db-material").add(db_->contentHash()).add(material_).value();
}

}  // namespace mg
