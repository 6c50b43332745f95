#include "viewport/subdivision.h"

#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <memory>

#include "graph/error.h"

namespace mg {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

namespace {

// Primvar types in the shape OpenSubdiv's templates expect (Clear + AddWithWeight).
struct Point3 {
    glm::vec3 p{0.0f};
    void Clear(void* = nullptr) { p = glm::vec3(0.0f); }
    void AddWithWeight(const Point3& src, float w) { p += w * src.p; }
};
struct Point2 {
    glm::vec2 p{0.0f};
    void Clear(void* = nullptr) { p = glm::vec2(0.0f); }
    void AddWithWeight(const Point2& src, float w) { p += w * src.p; }
};

std::unique_ptr<Far::TopologyRefiner> createRefiner(const Cage& cage) {
    validateCage(cage);
    Far::TopologyDescriptor desc;
    desc.numVertices = int(cage.positions.size());
    desc.numFaces = cage.faceCount();
    desc.numVertsPerFace = cage.faceVertexCounts.data();
    desc.vertIndicesPerFace = cage.faceVertexIndices.data();
    Far::TopologyDescriptor::FVarChannel uvChannel;
    uvChannel.numValues = int(cage.uvs.size());
    uvChannel.valueIndices = cage.faceUvIndices.data();
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uvChannel;

    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
    // Linear uvs reproduce the cage's uv layout exactly (the plane maps [0,1]² affinely).
    sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_ALL);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    std::unique_ptr<Far::TopologyRefiner> refiner(
        Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
    if (!refiner) throw Error("mesh '" + cage.name + "': OpenSubdiv rejected the cage topology");
    return refiner;
}

int autoSamplesPerFace(int ptexFaces) {
    const double targetVertices = 60000.0;
    const int n = int(std::sqrt(targetVertices / std::max(1, ptexFaces))) - 1;
    return std::clamp(n, 2, 32);
}

// Replaces the cage uv (and its derivatives along the ptex directions) by the chart's
// projection of the limit point.
void applyChart(const UvChart& chart, const glm::vec3& p, const glm::vec3& dPdu,
                const glm::vec3& dPdv, glm::vec2& uv, glm::vec2& dUVdu, glm::vec2& dUVdv) {
    switch (chart.kind) {
        case UvChart::Kind::CageUv:
            return;
        case UvChart::Kind::Planar:
            uv = glm::vec2(glm::dot(chart.uAxis, p), glm::dot(chart.vAxis, p)) + chart.offset;
            dUVdu = {glm::dot(chart.uAxis, dPdu), glm::dot(chart.vAxis, dPdu)};
            dUVdv = {glm::dot(chart.uAxis, dPdv), glm::dot(chart.vAxis, dPdv)};
            return;
        case UvChart::Kind::Cylindrical: {
            constexpr float kTwoPi = 6.283185307179586f;
            const float r2 = std::max(p.x * p.x + p.z * p.z, 1e-12f);
            const float k = chart.uPerTurn / kTwoPi;
            float u = k * std::atan2(-p.z, p.x);
            u += chart.uPerTurn * std::round((uv.x - u) / chart.uPerTurn);  // next to the cage uv
            // dφ = (z dx − x dz) / r² for φ = atan2(−z, x).
            auto du = [&](const glm::vec3& d) { return k * (p.z * d.x - p.x * d.z) / r2; };
            uv = {u, glm::dot(chart.vAxis, p) + chart.offset.y};
            dUVdu = {du(dPdu), glm::dot(chart.vAxis, dPdu)};
            dUVdv = {du(dPdv), glm::dot(chart.vAxis, dPdv)};
            return;
        }
    }
}

glm::vec3 anyPerpendicular(const glm::vec3& n) {
    const glm::vec3 axis = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(axis, n));
}

}  // namespace

SurfaceMesh evaluateLimitSurface(const Cage& cage, const SubdivisionOptions& options) {
    std::unique_ptr<Far::TopologyRefiner> refiner = createRefiner(cage);

    Far::PatchTableFactory::Options patchOptions(std::clamp(options.isolationLevel, 1, 10));
    patchOptions.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
    patchOptions.generateFVarTables = true;
    patchOptions.generateFVarLegacyLinearPatches = true;  // linear uvs (see createRefiner)
    refiner->RefineAdaptive(patchOptions.GetRefineAdaptiveOptions());
    std::unique_ptr<const Far::PatchTable> patches(
        Far::PatchTableFactory::Create(*refiner, patchOptions));
    if (!patches) throw Error("mesh '" + cage.name + "': OpenSubdiv built no patch table");

    // Control points of the limit patches: every refined level, then the local (end-cap) points.
    const int refinedVertices = refiner->GetNumVerticesTotal();
    std::vector<Point3> points(size_t(refinedVertices + patches->GetNumLocalPoints()));
    for (size_t i = 0; i < cage.positions.size(); ++i) points[i].p = cage.positions[i];
    const int refinedUvs = refiner->GetNumFVarValuesTotal(0);
    std::vector<Point2> uvs(size_t(refinedUvs + patches->GetNumLocalPointsFaceVarying(0)));
    for (size_t i = 0; i < cage.uvs.size(); ++i) uvs[i].p = cage.uvs[i];

    Far::PrimvarRefiner primvarRefiner(*refiner);
    Point3* srcP = points.data();
    Point2* srcUv = uvs.data();
    for (int level = 1; level < refiner->GetNumLevels(); ++level) {
        Point3* dstP = srcP + refiner->GetLevel(level - 1).GetNumVertices();
        Point2* dstUv = srcUv + refiner->GetLevel(level - 1).GetNumFVarValues(0);
        primvarRefiner.Interpolate(level, srcP, dstP);
        primvarRefiner.InterpolateFaceVarying(level, srcUv, dstUv, 0);
        srcP = dstP;
        srcUv = dstUv;
    }
    if (patches->GetNumLocalPoints() > 0)
        patches->ComputeLocalPointValues(points.data(), points.data() + refinedVertices);
    if (patches->GetNumLocalPointsFaceVarying(0) > 0)
        patches->ComputeLocalPointValuesFaceVarying(uvs.data(), uvs.data() + refinedUvs, 0);

    const Far::PatchMap patchMap(*patches);
    const Far::PtexIndices ptexIndices(*refiner);
    const int ptexFaces = ptexIndices.GetNumFaces();
    const int n =
        options.samplesPerFace > 0 ? options.samplesPerFace : autoSamplesPerFace(ptexFaces);
    const int gridVertices = (n + 1) * (n + 1);
    std::vector<int> ptexToFace(size_t(ptexFaces), 0);
    for (int face = 0; face < cage.faceCount(); ++face) {
        const int first = ptexIndices.GetFaceId(face);
        const int count =
            cage.faceVertexCounts[size_t(face)] == 4 ? 1 : cage.faceVertexCounts[size_t(face)];
        for (int k = 0; k < count; ++k) ptexToFace[size_t(first + k)] = face;
    }

    SurfaceMesh mesh;
    const size_t vertexCount = size_t(ptexFaces) * size_t(gridVertices);
    mesh.positions.resize(vertexCount);
    mesh.normals.resize(vertexCount);
    mesh.tangents.resize(vertexCount);
    mesh.bitangents.resize(vertexCount);
    mesh.uvs.resize(vertexCount);
    mesh.indices.reserve(size_t(ptexFaces) * size_t(n) * size_t(n) * 6);

    float wP[20], wDu[20], wDv[20];  // 20: the largest patch (Gregory basis)
    for (int face = 0; face < ptexFaces; ++face) {
        const uint32_t base = uint32_t(size_t(face) * size_t(gridVertices));
        for (int j = 0; j <= n; ++j) {
            for (int i = 0; i <= n; ++i) {
                const float u = float(i) / float(n), v = float(j) / float(n);
                const Far::PatchTable::PatchHandle* handle = patchMap.FindPatch(face, u, v);
                if (!handle) throw Error("mesh '" + cage.name + "': no limit patch for a face");

                patches->EvaluateBasis(*handle, u, v, wP, wDu, wDv);
                const Far::ConstIndexArray cvs = patches->GetPatchVertices(*handle);
                glm::vec3 p(0.0f), dPdu(0.0f), dPdv(0.0f);
                for (int k = 0; k < cvs.size(); ++k) {
                    const glm::vec3& c = points[size_t(cvs[k])].p;
                    p += wP[k] * c;
                    dPdu += wDu[k] * c;
                    dPdv += wDv[k] * c;
                }
                patches->EvaluateBasisFaceVarying(*handle, u, v, wP, wDu, wDv, nullptr, nullptr,
                                                  nullptr, 0);
                const Far::ConstIndexArray fvs = patches->GetPatchFVarValues(*handle, 0);
                glm::vec2 uv(0.0f), dUVdu(0.0f), dUVdv(0.0f);
                for (int k = 0; k < fvs.size(); ++k) {
                    const glm::vec2& c = uvs[size_t(fvs[k])].p;
                    uv += wP[k] * c;
                    dUVdu += wDu[k] * c;
                    dUVdv += wDv[k] * c;
                }
                if (!cage.faceCharts.empty())
                    applyChart(cage.faceCharts[size_t(ptexToFace[size_t(face)])], p, dPdu, dPdv, uv,
                               dUVdu, dUVdv);

                // Tangent frame: N from the limit derivatives; T = dP/ds (texture +u) through
                // the inverse uv Jacobian, projected into the tangent plane; B = ±N×T, the
                // sign taken from dP/dt (texture +v), so (T, B) follow (u, v) exactly.
                glm::vec3 normal = glm::cross(dPdu, dPdv);
                const float normalLength = glm::length(normal);
                normal = normalLength > 1e-20f ? normal / normalLength : glm::vec3(0, 1, 0);
                const float det = dUVdu.x * dUVdv.y - dUVdv.x * dUVdu.y;
                glm::vec3 dPds = dPdu, dPdt = dPdv;
                if (std::abs(det) > 1e-12f) {
                    dPds = (dPdu * dUVdv.y - dPdv * dUVdu.y) / det;
                    dPdt = (dPdv * dUVdu.x - dPdu * dUVdv.x) / det;
                }
                glm::vec3 tangent = dPds - normal * glm::dot(normal, dPds);
                const float tangentLength = glm::length(tangent);
                tangent =
                    tangentLength > 1e-20f ? tangent / tangentLength : anyPerpendicular(normal);
                glm::vec3 bitangent = glm::cross(normal, tangent);
                if (glm::dot(bitangent, dPdt) < 0.0f) bitangent = -bitangent;

                const size_t index = base + size_t(j * (n + 1) + i);
                mesh.positions[index] = p;
                mesh.normals[index] = normal;
                mesh.tangents[index] = tangent;
                mesh.bitangents[index] = bitangent;
                mesh.uvs[index] = uv;
            }
        }
        // Ptex u runs along the face's first edge and v along its last, so (u, v) is
        // counter-clockwise seen from outside: keep that winding.
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                const uint32_t a = base + uint32_t(j * (n + 1) + i);
                const uint32_t b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
                mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
            }
        }
    }
    return mesh;
}

std::vector<glm::vec3> limitPositionsOfCageVertices(const Cage& cage) {
    std::unique_ptr<Far::TopologyRefiner> refiner = createRefiner(cage);
    // One uniform level; its vertex-vertices come first (orderVerticesFromFacesFirst = false)
    // and share their limit position with the cage vertex they came from.
    Far::TopologyRefiner::UniformOptions uniform(1);
    uniform.fullTopologyInLastLevel = true;  // PrimvarRefiner::Limit needs it
    refiner->RefineUniform(uniform);
    std::vector<Point3> points(size_t(refiner->GetNumVerticesTotal()));
    for (size_t i = 0; i < cage.positions.size(); ++i) points[i].p = cage.positions[i];
    const int level0 = refiner->GetLevel(0).GetNumVertices();
    Far::PrimvarRefiner primvarRefiner(*refiner);
    Point3* base = points.data();
    Point3* refined = points.data() + level0;
    primvarRefiner.Interpolate(1, base, refined);
    std::vector<Point3> limit(size_t(refiner->GetLevel(1).GetNumVertices()));
    Point3* limitPoints = limit.data();
    primvarRefiner.Limit(refined, limitPoints);
    std::vector<glm::vec3> result(cage.positions.size());
    for (size_t i = 0; i < result.size(); ++i) result[i] = limit[i].p;
    return result;
}

SurfaceMesh makePreviewMesh(MeshKind kind, const std::string& objPath,
                            const SubdivisionOptions& options) {
    switch (kind) {
        case MeshKind::Plane:
            return evaluateLimitSurface(makePlaneCage(), options);
        case MeshKind::Sphere:
            return evaluateLimitSurface(makeSphereCage(), options);
        case MeshKind::RoundedCube:
            return evaluateLimitSurface(makeRoundedCubeCage(), options);
        case MeshKind::Cylinder:
            return evaluateLimitSurface(makeCylinderCage(), options);
        case MeshKind::UserObj:
            return evaluateLimitSurface(loadObjCage(objPath), options);
    }
    throw Error("unknown mesh kind");
}

}  // namespace mg
