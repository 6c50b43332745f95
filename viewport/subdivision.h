#pragma once
// Catmull–Clark limit surfaces through OpenSubdiv Far: the cage is refined adaptively around
// its extraordinary features, a PatchTable of limit patches (B-spline where regular, Gregory
// at the end caps) is built with face-varying uvs, and every ptex face is sampled on a regular
// (n+1)×(n+1) grid of limit points with their derivatives. The tangent frame comes from the
// limit derivatives mapped through the uv Jacobian, so it follows the texture: the BTF's
// local frame.
#include "viewport/mesh.h"

namespace mg {

struct SubdivisionOptions {
    int samplesPerFace = 0;  // grid cells per ptex face edge; 0: chosen for ~60k vertices
    int isolationLevel = 4;  // adaptive refinement depth around extraordinary features
};

// Throws mg::Error (naming the cage) when the cage is invalid or OpenSubdiv rejects it.
SurfaceMesh evaluateLimitSurface(const Cage& cage, const SubdivisionOptions& options = {});

// The limit-surface position of every cage vertex (used to fit cages to target shapes).
std::vector<glm::vec3> limitPositionsOfCageVertices(const Cage& cage);

// A built-in cage (or the OBJ at `objPath` for MeshKind::UserObj) evaluated as above.
SurfaceMesh makePreviewMesh(MeshKind kind, const std::string& objPath = {},
                            const SubdivisionOptions& options = {});

}  // namespace mg
