#pragma once
// Preview meshes: control cages (the input of Catmull–Clark subdivision) and the render meshes
// evaluated from their limit surfaces. Plain arrays, no GL: everything here is testable alone.
//
// Conventions: y is up; uv (0,0) is texel (0,0) of a texture (u along image x, v along image y);
// textures tile, so uvs may leave [0,1] (the sphere's u spans [0,2] to keep texels square).
#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace mg {

enum class MeshKind { Plane, Sphere, RoundedCube, Cylinder, UserObj };

// Stable names for settings and the command line: "plane", "sphere", "rounded_cube", "cylinder",
// "obj". meshKindFromName throws mg::Error on an unknown name.
const char* meshKindName(MeshKind kind);
MeshKind meshKindFromName(const std::string& name);

// How a cage face's uvs are finally computed. Linear cage uvs follow the subdivision's
// parametrisation, which support loops (the rounded cube's and cylinder's bevels) stretch a
// lot; projecting the limit surface instead keeps the texel density even.
struct UvChart {
    enum class Kind { CageUv, Planar, Cylindrical };
    Kind kind = Kind::CageUv;
    // Planar: uv = (uAxis·p, vAxis·p) + offset.
    // Cylindrical (around +y): u = uPerTurn · φ / 2π with φ = atan2(−z, x), unwrapped next to
    // the cage uv; v = vAxis·p + offset.y.
    glm::vec3 uAxis{0.0f}, vAxis{0.0f};
    glm::vec2 offset{0.0f};
    float uPerTurn = 1.0f;
};

// A polygonal control cage. Faces are given as vertex counts plus a flat index list; uvs are
// face-varying (their own index list, parallel to faceVertexIndices) so seams are possible.
struct Cage {
    std::vector<glm::vec3> positions;
    std::vector<int> faceVertexCounts;   // 3 or more per face
    std::vector<int> faceVertexIndices;  // into positions
    std::vector<glm::vec2> uvs;
    std::vector<int> faceUvIndices;   // into uvs, same length as faceVertexIndices
    std::vector<UvChart> faceCharts;  // empty (all CageUv) or one per face
    std::string name;                 // for error messages ("sphere", a file path)

    int faceCount() const { return int(faceVertexCounts.size()); }
};

// Throws mg::Error naming the cage when indices are out of range, a face has < 3 corners or
// the uv index list does not match the vertex index list.
void validateCage(const Cage& cage);

// The built-in cages. Sizes are chosen so the limit surfaces fit in [-1,1]³.
Cage makePlaneCage(int cells = 4);                      // [-1,1]² in xz, facing +y, uv [0,1]²
Cage makeSphereCage(int rings = 8, int segments = 16);  // limit ≈ unit sphere, lat-long uvs
Cage makeRoundedCubeCage(float bevel = 0.2f);  // flat faces, rounded edges, one uv chart per face
Cage makeCylinderCage(int segments = 16, float bevel = 0.2f);  // radius 1, height 2, capped

// A user cage from a Wavefront OBJ file: v, vt and f records (f with v, v/vt, v/vt/vn or v//vn
// corners, negative indices relative to the end); other records are ignored. Faces without vt
// get a planar projection onto the two largest bounding-box axes. Throws mg::Error
// "FILE:LINE: message" on a malformed record or an index out of range.
Cage loadObjCage(const std::string& path);
Cage parseObjCage(const std::string& text, const std::string& nameForErrors);

// A triangle mesh sampled from a limit surface, with an orthonormal tangent frame per vertex:
// tangent follows +u of the texture, bitangent +v (so a tangent-space normal map applies
// directly), normal = the limit-surface normal.
struct SurfaceMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec3> tangents;
    std::vector<glm::vec3> bitangents;
    std::vector<glm::vec2> uvs;
    std::vector<uint32_t> indices;  // triangles, counter-clockwise seen from outside

    size_t vertexCount() const { return positions.size(); }
    size_t triangleCount() const { return indices.size() / 3; }
    void boundingBox(glm::vec3& lo, glm::vec3& hi) const;
    // Centre of the bounding box and the largest distance of a vertex from it.
    void boundingSphere(glm::vec3& centre, float& radius) const;
};

}  // namespace mg
