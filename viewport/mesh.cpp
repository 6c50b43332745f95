#include "viewport/mesh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "viewport/subdivision.h"

namespace mg {

const char* meshKindName(MeshKind kind) {
    switch (kind) {
        case MeshKind::Plane:
            return "plane";
        case MeshKind::Sphere:
            return "sphere";
        case MeshKind::RoundedCube:
            return "rounded_cube";
        case MeshKind::Cylinder:
            return "cylinder";
        case MeshKind::UserObj:
            return "obj";
    }
    return "?";
}

MeshKind meshKindFromName(const std::string& name) {
    for (MeshKind k : {MeshKind::Plane, MeshKind::Sphere, MeshKind::RoundedCube, MeshKind::Cylinder,
                       MeshKind::UserObj})
        if (name == meshKindName(k)) return k;
    throw Error("unknown mesh '" + name + "' (plane, sphere, rounded_cube, cylinder, obj)");
}

void validateCage(const Cage& cage) {
    const std::string who = "mesh '" + cage.name + "': ";
    if (cage.faceVertexCounts.empty()) throw Error(who + "the cage has no faces");
    size_t total = 0;
    for (int count : cage.faceVertexCounts) {
        if (count < 3) throw Error(who + "a face has fewer than 3 corners");
        total += size_t(count);
    }
    if (cage.faceVertexIndices.size() != total)
        throw Error(who + "face vertex indices do not match the face sizes");
    if (cage.faceUvIndices.size() != total)
        throw Error(who + "face uv indices do not match the face vertex indices");
    if (!cage.faceCharts.empty() && cage.faceCharts.size() != cage.faceVertexCounts.size())
        throw Error(who + "uv charts do not match the faces");
    for (int i : cage.faceVertexIndices)
        if (i < 0 || size_t(i) >= cage.positions.size())
            throw Error(who + "vertex index " + std::to_string(i) + " out of range");
    for (int i : cage.faceUvIndices)
        if (i < 0 || size_t(i) >= cage.uvs.size())
            throw Error(who + "uv index " + std::to_string(i) + " out of range");
    for (const glm::vec3& p : cage.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error(who + "a vertex position is not finite");
}

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Adds a quad (corners counter-clockwise seen from outside) with its own uv corners.
void addQuad(Cage& cage, int a, int b, int c, int d, int ua, int ub, int uc, int ud) {
    cage.faceVertexCounts.push_back(4);
    cage.faceVertexIndices.insert(cage.faceVertexIndices.end(), {a, b, c, d});
    cage.faceUvIndices.insert(cage.faceUvIndices.end(), {ua, ub, uc, ud});
}

int addPoint(Cage& cage, glm::vec3 p) {
    cage.positions.push_back(p);
    return int(cage.positions.size()) - 1;
}

int addUv(Cage& cage, glm::vec2 uv) {
    cage.uvs.push_back(uv);
    return int(cage.uvs.size()) - 1;
}

// Moves the cage vertices radially until their limit positions lie on the unit sphere.
void fitCageToUnitSphere(Cage& cage) {
    for (int iteration = 0; iteration < 6; ++iteration) {
        const std::vector<glm::vec3> limit = limitPositionsOfCageVertices(cage);
        for (size_t i = 0; i < cage.positions.size(); ++i) {
            const float r = glm::length(limit[i]);
            if (r > 1e-6f) cage.positions[i] /= r;
        }
    }
}

}  // namespace

Cage makePlaneCage(int cells) {
    cells = std::max(1, cells);
    Cage cage;
    cage.name = "plane";
    // A regular grid: Catmull–Clark reproduces affine functions on it (with the boundary's
    // linear extrapolation), so the limit surface is the flat square with uv = affine(x, z).
    for (int j = 0; j <= cells; ++j) {
        for (int i = 0; i <= cells; ++i) {
            const float s = float(i) / float(cells), t = float(j) / float(cells);
            addPoint(cage, {2.0f * s - 1.0f, 0.0f, 2.0f * t - 1.0f});
            addUv(cage, {s, t});
        }
    }
    for (int j = 0; j < cells; ++j) {
        for (int i = 0; i < cells; ++i) {
            const int a = j * (cells + 1) + i, b = a + 1, c = a + cells + 1, d = c + 1;
            // (x, z) → (x, z+1) → (x+1, z+1) → (x+1, z) faces +y.
            addQuad(cage, a, c, d, b, a, c, d, b);
        }
    }
    return cage;
}

Cage makeSphereCage(int rings, int segments) {
    rings = std::max(3, rings);
    segments = std::max(3, segments);
    Cage cage;
    cage.name = "sphere";
    // Latitude-longitude cage: poles (v = 0 at the north pole, +y), rings between, triangle
    // fans at the poles. u spans [0,2] around so texels are square at the equator.
    const int north = addPoint(cage, {0, 1, 0});
    for (int r = 1; r < rings; ++r) {
        const float theta = kPi * float(r) / float(rings);
        for (int s = 0; s < segments; ++s) {
            const float phi = 2.0f * kPi * float(s) / float(segments);
            addPoint(cage, {std::sin(theta) * std::cos(phi), std::cos(theta),
                            -std::sin(theta) * std::sin(phi)});
        }
    }
    const int south = addPoint(cage, {0, -1, 0});
    auto ringVertex = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
    auto uvIndex = [&](int r, int s) { return r * (segments + 1) + s; };  // r in [0, rings]
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s <= segments; ++s)
            addUv(cage, {2.0f * float(s) / float(segments), float(r) / float(rings)});
    // Pole uvs sit at the middle of each fan triangle's u range.
    const int poleUvBase = int(cage.uvs.size());
    for (int s = 0; s < segments; ++s) {
        addUv(cage, {2.0f * (float(s) + 0.5f) / float(segments), 0.0f});
        addUv(cage, {2.0f * (float(s) + 0.5f) / float(segments), 1.0f});
    }
    for (int s = 0; s < segments; ++s) {
        // North fan: pole, (1, s), (1, s+1) — counter-clockwise seen from outside.
        cage.faceVertexCounts.push_back(3);
        cage.faceVertexIndices.insert(cage.faceVertexIndices.end(),
                                      {north, ringVertex(1, s), ringVertex(1, s + 1)});
        cage.faceUvIndices.insert(cage.faceUvIndices.end(),
                                  {poleUvBase + 2 * s, uvIndex(1, s), uvIndex(1, s + 1)});
        for (int r = 1; r + 1 < rings; ++r)
            addQuad(cage, ringVertex(r, s), ringVertex(r + 1, s), ringVertex(r + 1, s + 1),
                    ringVertex(r, s + 1), uvIndex(r, s), uvIndex(r + 1, s), uvIndex(r + 1, s + 1),
                    uvIndex(r, s + 1));
        cage.faceVertexCounts.push_back(3);
        cage.faceVertexIndices.insert(
            cage.faceVertexIndices.end(),
            {ringVertex(rings - 1, s), south, ringVertex(rings - 1, s + 1)});
        cage.faceUvIndices.insert(
            cage.faceUvIndices.end(),
            {uvIndex(rings - 1, s), poleUvBase + 2 * s + 1, uvIndex(rings - 1, s + 1)});
    }
    fitCageToUnitSphere(cage);
    return cage;
}

Cage makeRoundedCubeCage(float bevel) {
    bevel = std::clamp(bevel, 0.02f, 0.9f);
    Cage cage;
    cage.name = "rounded_cube";
    // Each face is a 3×3 grid whose outer rows sit `bevel` from the edge: the support loops
    // keep the faces flat and round the edges with a radius of about `bevel`.
    const float k[4] = {-1.0f, -1.0f + bevel, 1.0f - bevel, 1.0f};
    const float kuv[4] = {0.0f, bevel / 2.0f, 1.0f - bevel / 2.0f, 1.0f};
    // Vertices are shared between faces through a map from the lattice coordinate.
    std::vector<int> lattice(64, -1);
    auto vertexAt = [&](int ix, int iy, int iz) {
        int& slot = lattice[size_t((ix * 4 + iy) * 4 + iz)];
        if (slot < 0) slot = addPoint(cage, {k[ix], k[iy], k[iz]});
        return slot;
    };
    // Per face: the outward axis and two lattice axes for u and v. The u direction is
    // mirrored where needed so that, seen from outside, u runs right and v down (the uv
    // layout is never mirrored and the winding is counter-clockwise).
    for (int axis = 0; axis < 3; ++axis) {
        for (int sign : {+1, -1}) {
            const int uAxis = axis == 0 ? 2 : 0, vAxis = axis == 1 ? 2 : 1;
            glm::vec3 outward(0.0f), uDir(0.0f), vDir(0.0f);
            outward[axis] = float(sign);
            vDir[vAxis] = axis == 1 ? float(sign) : -1.0f;  // down the side faces
            uDir[uAxis] = 1.0f;
            // Seen from outside, right × down points into the surface.
            const bool mirrored = glm::dot(glm::cross(uDir, vDir), outward) > 0.0f;
            const int uSign = mirrored ? -1 : +1;
            const int vSign = vDir[vAxis] > 0.0f ? +1 : -1;
            const int uvBase = int(cage.uvs.size());
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) addUv(cage, {kuv[i], kuv[j]});
            auto corner = [&](int i, int j) {
                int idx[3];
                idx[axis] = sign > 0 ? 3 : 0;
                idx[uAxis] = uSign > 0 ? i : 3 - i;
                idx[vAxis] = vSign > 0 ? j : 3 - j;
                return vertexAt(idx[0], idx[1], idx[2]);
            };
            // uv = projection of the limit surface on the face plane, [-1,1]² → [0,1]².
            UvChart chart;
            chart.kind = UvChart::Kind::Planar;
            chart.uAxis = 0.5f * float(uSign) * uDir;
            chart.vAxis = 0.5f * vDir;
            chart.offset = {0.5f, 0.5f};
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) {
                    addQuad(cage, corner(i, j), corner(i, j + 1), corner(i + 1, j + 1),
                            corner(i + 1, j), uvBase + j * 4 + i, uvBase + (j + 1) * 4 + i,
                            uvBase + (j + 1) * 4 + i + 1, uvBase + j * 4 + i + 1);
                    cage.faceCharts.push_back(chart);
                }
        }
    }
    return cage;
}

Cage makeCylinderCage(int segments, float bevel) {
    segments = std::max(3, segments);
    bevel = std::clamp(bevel, 0.02f, 0.9f);
    Cage cage;
    cage.name = "cylinder";
    // Side rings at y = 1, 1-bevel, -1+bevel, -1 plus inset cap rings at radius 1-bevel, and
    // one n-gon per cap: the support loops give a flat cap and a tight rounded rim.
    const float ringY[4] = {1.0f, 1.0f - bevel, -1.0f + bevel, -1.0f};
    auto ringPoint = [&](float radius, float y, int s) {
        const float phi = 2.0f * kPi * float(s) / float(segments);
        return glm::vec3(radius * std::cos(phi), y, -radius * std::sin(phi));
    };
    int side[4], capTop, capBottom;
    for (int r = 0; r < 4; ++r) {
        side[r] = int(cage.positions.size());
        for (int s = 0; s < segments; ++s) addPoint(cage, ringPoint(1.0f, ringY[r], s));
    }
    capTop = int(cage.positions.size());
    for (int s = 0; s < segments; ++s) addPoint(cage, ringPoint(1.0f - bevel, 1.0f, s));
    capBottom = int(cage.positions.size());
    for (int s = 0; s < segments; ++s) addPoint(cage, ringPoint(1.0f - bevel, -1.0f, s));
    auto at = [&](int ringStart, int s) { return ringStart + (s % segments); };

    // Side uvs: u in [0,3] around (circumference 2π ≈ 3 × height 2), v down the side.
    const float sideV[4] = {0.0f, bevel / 2.0f, 1.0f - bevel / 2.0f, 1.0f};
    const int sideUv = int(cage.uvs.size());
    for (int r = 0; r < 4; ++r)
        for (int s = 0; s <= segments; ++s)
            addUv(cage, {3.0f * float(s) / float(segments), sideV[r]});
    auto suv = [&](int r, int s) { return sideUv + r * (segments + 1) + s; };
    UvChart sideChart;  // u around (3 per turn), v = (1 - y) / 2 down the side
    sideChart.kind = UvChart::Kind::Cylindrical;
    sideChart.uPerTurn = 3.0f;
    sideChart.vAxis = {0.0f, -0.5f, 0.0f};
    sideChart.offset = {0.0f, 0.5f};
    UvChart topChart;  // planar (x, z) → [0,1]², like the plane
    topChart.kind = UvChart::Kind::Planar;
    topChart.uAxis = {0.5f, 0.0f, 0.0f};
    topChart.vAxis = {0.0f, 0.0f, 0.5f};
    topChart.offset = {0.5f, 0.5f};
    UvChart bottomChart = topChart;  // seen from below: v mirrored
    bottomChart.vAxis = {0.0f, 0.0f, -0.5f};
    for (int r = 0; r < 3; ++r)
        for (int s = 0; s < segments; ++s) {
            addQuad(cage, at(side[r], s), at(side[r + 1], s), at(side[r + 1], s + 1),
                    at(side[r], s + 1), suv(r, s), suv(r + 1, s), suv(r + 1, s + 1), suv(r, s + 1));
            cage.faceCharts.push_back(sideChart);
        }

    // Caps: planar uvs (x, z) → [0,1]², one chart each.
    auto capUv = [&](const glm::vec3& p, bool top) {
        return addUv(cage, {(p.x + 1.0f) / 2.0f, (top ? p.z + 1.0f : 1.0f - p.z) / 2.0f});
    };
    for (int s = 0; s < segments; ++s) {
        // Top rim: side ring 0 → cap ring, counter-clockwise seen from above.
        const int a = at(side[0], s), b = at(side[0], s + 1), c = at(capTop, s + 1),
                  d = at(capTop, s);
        addQuad(cage, a, b, c, d, capUv(cage.positions[size_t(a)], true),
                capUv(cage.positions[size_t(b)], true), capUv(cage.positions[size_t(c)], true),
                capUv(cage.positions[size_t(d)], true));
        cage.faceCharts.push_back(topChart);
        const int e = at(side[3], s), f = at(capBottom, s), g = at(capBottom, s + 1),
                  h = at(side[3], s + 1);
        addQuad(cage, e, f, g, h, capUv(cage.positions[size_t(e)], false),
                capUv(cage.positions[size_t(f)], false), capUv(cage.positions[size_t(g)], false),
                capUv(cage.positions[size_t(h)], false));
        cage.faceCharts.push_back(bottomChart);
    }
    cage.faceVertexCounts.push_back(segments);
    for (int s = 0; s < segments; ++s) {
        const int v = at(capTop, s);
        cage.faceVertexIndices.push_back(v);
        cage.faceUvIndices.push_back(capUv(cage.positions[size_t(v)], true));
    }
    cage.faceCharts.push_back(topChart);
    cage.faceVertexCounts.push_back(segments);
    for (int s = segments - 1; s >= 0; --s) {
        const int v = at(capBottom, s);
        cage.faceVertexIndices.push_back(v);
        cage.faceUvIndices.push_back(capUv(cage.positions[size_t(v)], false));
    }
    cage.faceCharts.push_back(bottomChart);
    return cage;
}

// ---- OBJ ----------------------------------------------------------------------------------

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    return s;
}

std::vector<std::string_view> splitWords(std::string_view s) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
        size_t j = i;
        while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
        if (j > i) words.push_back(s.substr(i, j - i));
        i = j;
    }
    return words;
}

}  // namespace

Cage parseObjCage(const std::string& text, const std::string& nameForErrors) {
    Cage cage;
    cage.name = nameForErrors;
    std::vector<glm::vec2> texcoords;
    std::vector<int> faceTexcoordIndices;  // -1: corner without vt
    int lineNumber = 0;
    auto fail = [&](const std::string& message) {
        throw Error(nameForErrors + ":" + std::to_string(lineNumber) + ": " + message);
    };
    auto parseFloat = [&](std::string_view word, const char* what) {
        float value = 0.0f;
        const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
        if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(value))
            fail(std::string("bad ") + what + " '" + std::string(word) + "'");
        return value;
    };
    // OBJ indices are 1-based; negative ones count back from the last element read so far.
    auto resolveIndex = [&](std::string_view word, size_t count, const char* what) {
        int value = 0;
        const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
        if (ec != std::errc() || end != word.data() + word.size() || value == 0)
            fail(std::string("bad ") + what + " index '" + std::string(word) + "'");
        const long long resolved = value > 0 ? value - 1 : (long long)count + value;
        if (resolved < 0 || resolved >= (long long)count)
            fail(std::string(what) + " index " + std::to_string(value) + " out of range (" +
                 std::to_string(count) + " defined)");
        return int(resolved);
    };

    size_t start = 0;
    while (start <= text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        ++lineNumber;
        std::string_view line = trim(std::string_view(text).substr(start, end - start));
        start = end + 1;
        if (const size_t hash = line.find('#'); hash != std::string_view::npos)
            line = trim(line.substr(0, hash));
        if (line.empty()) continue;
        const std::vector<std::string_view> words = splitWords(line);
        const std::string_view tag = words[0];
        if (tag == "v") {
            if (words.size() < 4) fail("a vertex needs x y z");
            cage.positions.push_back({parseFloat(words[1], "coordinate"),
                                      parseFloat(words[2], "coordinate"),
                                      parseFloat(words[3], "coordinate")});
        } else if (tag == "vt") {
            if (words.size() < 3) fail("a texture coordinate needs u v");
            // OBJ's v runs up the image; ours runs down (v = 0 is the top row).
            texcoords.push_back({parseFloat(words[1], "texture coordinate"),
                                 1.0f - parseFloat(words[2], "texture coordinate")});
        } else if (tag == "f") {
            if (words.size() < 4) fail("a face needs at least 3 corners");
            for (size_t k = 1; k < words.size(); ++k) {
                const std::string_view corner = words[k];
                const size_t slash = corner.find('/');
                cage.faceVertexIndices.push_back(
                    resolveIndex(corner.substr(0, slash), cage.positions.size(), "vertex"));
                int texcoord = -1;
                if (slash != std::string_view::npos) {
                    const std::string_view rest = corner.substr(slash + 1);
                    const std::string_view vt = rest.substr(0, rest.find('/'));
                    if (!vt.empty()) texcoord = resolveIndex(vt, texcoords.size(), "texture");
                }
                faceTexcoordIndices.push_back(texcoord);
            }
            cage.faceVertexCounts.push_back(int(words.size()) - 1);
        }
        // vn, o, g, s, usemtl, mtllib, l, p: not needed for a subdivision cage.
        if (end == text.size()) break;
    }
    lineNumber = 0;
    if (cage.faceVertexCounts.empty()) throw Error(nameForErrors + ": no faces in the OBJ file");

    // Corners without vt get a planar projection on the two largest bounding-box axes.
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : cage.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const glm::vec3 extent = hi - lo;
    int dropAxis = 0;
    if (extent.y <= extent.x && extent.y <= extent.z)
        dropAxis = 1;
    else if (extent.z <= extent.x && extent.z <= extent.y)
        dropAxis = 2;
    const int a0 = dropAxis == 0 ? 1 : 0, a1 = dropAxis == 2 ? 1 : 2;
    const float scale = 1.0f / std::max({extent[a0], extent[a1], 1e-12f});
    cage.uvs = texcoords;
    for (size_t k = 0; k < faceTexcoordIndices.size(); ++k) {
        if (faceTexcoordIndices[k] >= 0) {
            cage.faceUvIndices.push_back(faceTexcoordIndices[k]);
            continue;
        }
        const glm::vec3& p = cage.positions[size_t(cage.faceVertexIndices[k])];
        cage.faceUvIndices.push_back(
            addUv(cage, {(p[a0] - lo[a0]) * scale, (p[a1] - lo[a1]) * scale}));
    }
    validateCage(cage);
    return cage;
}

Cage loadObjCage(const std::string& path) {
    return parseObjCage(readFile(path), path);
}

void SurfaceMesh::boundingBox(glm::vec3& lo, glm::vec3& hi) const {
    lo = glm::vec3(1e30f);
    hi = glm::vec3(-1e30f);
    for (const glm::vec3& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    if (positions.empty()) lo = hi = glm::vec3(0.0f);
}

void SurfaceMesh::boundingSphere(glm::vec3& centre, float& radius) const {
    glm::vec3 lo, hi;
    boundingBox(lo, hi);
    centre = 0.5f * (lo + hi);
    float r2 = 0.0f;
    for (const glm::vec3& p : positions) {
        const glm::vec3 d = p - centre;
        r2 = std::max(r2, glm::dot(d, d));
    }
    radius = std::sqrt(r2);
}

}  // namespace mg
