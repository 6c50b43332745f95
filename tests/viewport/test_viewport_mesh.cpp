// Preview meshes: the OpenSubdiv limit surfaces, their tangent frames, uvs, and the OBJ cage
// reader. No GL.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>

#include "graph/atomic_file.h"
#include "graph/error.h"
#include "viewport/camera.h"
#include "viewport/mesh.h"
#include "viewport/subdivision.h"

using namespace mg;

namespace {

// Every frame orthonormal: unit vectors, pairwise |dot| < 1e-4.
void checkOrthonormal(const SurfaceMesh& mesh, const char* what) {
    QVERIFY2(mesh.vertexCount() > 0, what);
    float worstLength = 0.0f, worstDot = 0.0f;
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
        const glm::vec3 &t = mesh.tangents[i], &b = mesh.bitangents[i], &n = mesh.normals[i];
        for (const glm::vec3* v : {&t, &b, &n})
            worstLength = std::max(worstLength, std::abs(glm::length(*v) - 1.0f));
        worstDot = std::max({worstDot, std::abs(glm::dot(t, b)), std::abs(glm::dot(t, n)),
                             std::abs(glm::dot(b, n))});
    }
    QVERIFY2(worstLength < 1e-4f,
             qPrintable(QString("%1: |length-1| = %2").arg(what).arg(worstLength)));
    QVERIFY2(worstDot < 1e-4f, qPrintable(QString("%1: |dot| = %2").arg(what).arg(worstDot)));
}

// Normals continuous across patch (ptex face) boundaries: samples of different faces at the
// same position have the same normal; and within a face, neighbouring samples differ by a
// small angle only.
void checkContinuity(const SurfaceMesh& mesh, const char* what, float maxNeighbourDegrees) {
    std::map<std::tuple<long, long, long>, std::vector<size_t>> byPosition;
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
        const glm::vec3& p = mesh.positions[i];
        byPosition[{std::lround(p.x * 2e4), std::lround(p.y * 2e4), std::lround(p.z * 2e4)}]
            .push_back(i);
    }
    size_t sharedGroups = 0;
    float worstSharedDot = 1.0f;
    for (const auto& [key, group] : byPosition) {
        if (group.size() < 2) continue;
        ++sharedGroups;
        for (size_t k = 1; k < group.size(); ++k)
            worstSharedDot =
                std::min(worstSharedDot, glm::dot(mesh.normals[group[0]], mesh.normals[group[k]]));
    }
    QVERIFY2(sharedGroups > 10, what);
    QVERIFY2(worstSharedDot > 0.9995f,
             qPrintable(QString("%1: normals at a shared boundary point differ, dot %2")
                            .arg(what)
                            .arg(worstSharedDot)));
    float worstNeighbour = 1.0f;
    for (size_t t = 0; t < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e)
            worstNeighbour =
                std::min(worstNeighbour, glm::dot(mesh.normals[mesh.indices[t + e]],
                                                  mesh.normals[mesh.indices[t + (e + 1) % 3]]));
    QVERIFY2(worstNeighbour > std::cos(maxNeighbourDegrees * 3.14159265f / 180.0f),
             qPrintable(
                 QString("%1: neighbouring normals differ, dot %2").arg(what).arg(worstNeighbour)));
}

// Triangles wind counter-clockwise seen from outside: the geometric normal agrees with the
// vertex normals.
void checkWinding(const SurfaceMesh& mesh, const char* what) {
    size_t agree = 0, total = 0;
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        const glm::vec3& a = mesh.positions[mesh.indices[t]];
        const glm::vec3& b = mesh.positions[mesh.indices[t + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[t + 2]];
        const glm::vec3 g = glm::cross(b - a, c - a);
        if (glm::length(g) < 1e-12f) continue;
        ++total;
        if (glm::dot(g, mesh.normals[mesh.indices[t]]) > 0.0f) ++agree;
    }
    QVERIFY2(total > 0 && agree == total, qPrintable(QString("%1: %2 of %3 triangles wound inwards")
                                                         .arg(what)
                                                         .arg(total - agree)
                                                         .arg(total)));
}

// The uv frame is not mirrored: T × B points along N.
void checkUvHandedness(const SurfaceMesh& mesh, const char* what) {
    size_t mirrored = 0;
    for (size_t i = 0; i < mesh.vertexCount(); ++i)
        if (glm::dot(glm::cross(mesh.tangents[i], mesh.bitangents[i]), mesh.normals[i]) > 0.0f)
            ++mirrored;
    // Our uv has v running down the texture: seen from outside T = right, B = down, so T × B
    // points INTO the surface everywhere.
    QVERIFY2(
        mirrored == 0,
        qPrintable(QString("%1: %2 vertices with a mirrored uv frame").arg(what).arg(mirrored)));
}

}  // namespace

class TestViewportMesh : public QObject {
    Q_OBJECT
private slots:
    void builtInMeshesHaveOrthonormalContinuousFrames_data() {
        QTest::addColumn<int>("kind");
        QTest::addColumn<float>("maxNeighbourDegrees");
        QTest::newRow("plane") << int(MeshKind::Plane) << 0.5f;
        QTest::newRow("sphere") << int(MeshKind::Sphere) << 6.0f;
        QTest::newRow("rounded_cube") << int(MeshKind::RoundedCube) << 25.0f;
        QTest::newRow("cylinder") << int(MeshKind::Cylinder) << 25.0f;
    }
    void builtInMeshesHaveOrthonormalContinuousFrames() {
        QFETCH(int, kind);
        QFETCH(float, maxNeighbourDegrees);
        const SurfaceMesh mesh = makePreviewMesh(MeshKind(kind));
        const char* name = meshKindName(MeshKind(kind));
        QCOMPARE(mesh.normals.size(), mesh.vertexCount());
        QCOMPARE(mesh.uvs.size(), mesh.vertexCount());
        QVERIFY(mesh.indices.size() % 3 == 0);
        for (uint32_t i : mesh.indices) QVERIFY(i < mesh.vertexCount());
        checkOrthonormal(mesh, name);
        checkContinuity(mesh, name, maxNeighbourDegrees);
        checkWinding(mesh, name);
        checkUvHandedness(mesh, name);
    }

    void tangentsFollowTheUvDirection() {
        // T is dP/du of the texture mapping and B points along +v: compare with the per-triangle
        // finite-difference tangents (the textbook construction from the uv Jacobian).
        for (MeshKind kind :
             {MeshKind::Plane, MeshKind::Sphere, MeshKind::RoundedCube, MeshKind::Cylinder}) {
            const SurfaceMesh mesh = makePreviewMesh(kind);
            size_t bad = 0, total = 0;
            for (size_t t = 0; t < mesh.indices.size(); t += 3) {
                const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1],
                               c = mesh.indices[t + 2];
                const glm::vec3 e1 = mesh.positions[b] - mesh.positions[a];
                const glm::vec3 e2 = mesh.positions[c] - mesh.positions[a];
                const glm::vec2 d1 = mesh.uvs[b] - mesh.uvs[a], d2 = mesh.uvs[c] - mesh.uvs[a];
                const float det = d1.x * d2.y - d2.x * d1.y;
                if (std::abs(det) < 1e-10f) continue;
                // The sphere's polar fans (first and last of 8 rings) have a singular
                // lat-long uv frame; the rest must agree.
                const float v = mesh.uvs[a].y;
                if (kind == MeshKind::Sphere && (v < 0.125f || v > 0.875f)) continue;
                const glm::vec3 dPds = (e1 * d2.y - e2 * d1.y) / det;
                const glm::vec3 dPdt = (e2 * d1.x - e1 * d2.x) / det;
                ++total;
                // T along dP/du; B on the side of dP/dv (equal only where the uv map is
                // orthogonal: the frame is orthonormalised, dP/dv need not be ⟂ dP/du).
                if (glm::dot(glm::normalize(dPds), mesh.tangents[a]) < 0.95f ||
                    glm::dot(glm::normalize(dPdt), mesh.bitangents[a]) < 0.3f)
                    ++bad;
            }
            QVERIFY(total > 100);
            QVERIFY2(
                bad * 200 < total,  // the cylinder's cap centres: valence-16 points
                qPrintable(QString("%1: %2 of %3").arg(meshKindName(kind)).arg(bad).arg(total)));
        }
    }

    void planeIsFlatWithUnitUvsAndAxisFrame() {
        const SurfaceMesh mesh = makePreviewMesh(MeshKind::Plane);
        glm::vec2 lo(1e9f), hi(-1e9f);
        for (size_t i = 0; i < mesh.vertexCount(); ++i) {
            lo = glm::min(lo, mesh.uvs[i]);
            hi = glm::max(hi, mesh.uvs[i]);
            const glm::vec3& p = mesh.positions[i];
            QVERIFY(std::abs(p.y) < 1e-6f);
            // uv is the affine image of the position: u = (x+1)/2, v = (z+1)/2.
            QVERIFY(std::abs(mesh.uvs[i].x - (p.x + 1.0f) / 2.0f) < 1e-5f);
            QVERIFY(std::abs(mesh.uvs[i].y - (p.z + 1.0f) / 2.0f) < 1e-5f);
            QVERIFY(glm::dot(mesh.normals[i], glm::vec3(0, 1, 0)) > 1.0f - 1e-6f);
            QVERIFY(glm::dot(mesh.tangents[i], glm::vec3(1, 0, 0)) > 1.0f - 1e-6f);
            QVERIFY(glm::dot(mesh.bitangents[i], glm::vec3(0, 0, 1)) > 1.0f - 1e-6f);
        }
        QVERIFY(std::abs(lo.x) < 1e-6f && std::abs(lo.y) < 1e-6f);
        QVERIFY(std::abs(hi.x - 1.0f) < 1e-6f && std::abs(hi.y - 1.0f) < 1e-6f);
    }

    void sphereLimitSurfaceIsNearlyASphere() {
        const SurfaceMesh mesh = makePreviewMesh(MeshKind::Sphere);
        float worst = 0.0f, worstNormal = 1.0f;
        for (size_t i = 0; i < mesh.vertexCount(); ++i) {
            const glm::vec3& p = mesh.positions[i];
            worst = std::max(worst, std::abs(glm::length(p) - 1.0f));
            worstNormal = std::min(worstNormal, glm::dot(mesh.normals[i], glm::normalize(p)));
        }
        QVERIFY2(worst < 0.01f, qPrintable(QString("radius error %1").arg(worst)));
        QVERIFY2(worstNormal > 0.999f, qPrintable(QString("normal vs radial %1").arg(worstNormal)));
        // The fitted cage interpolates the sphere at its own vertices.
        const std::vector<glm::vec3> limit = limitPositionsOfCageVertices(makeSphereCage());
        for (const glm::vec3& p : limit) QVERIFY(std::abs(glm::length(p) - 1.0f) < 1e-4f);
    }

    void roundedCubeHasFlatFacesAndRoundEdges() {
        const SurfaceMesh mesh = makePreviewMesh(MeshKind::RoundedCube);
        glm::vec3 lo, hi;
        mesh.boundingBox(lo, hi);
        QVERIFY(hi.x > 0.95f && hi.x <= 1.0001f && lo.y < -0.95f);
        // The face centre is flat: the normal at (0, 1, 0) region is +y.
        size_t centreSamples = 0;
        for (size_t i = 0; i < mesh.vertexCount(); ++i) {
            const glm::vec3& p = mesh.positions[i];
            if (p.y > 0.9f && std::abs(p.x) < 0.3f && std::abs(p.z) < 0.3f) {
                ++centreSamples;
                QVERIFY(mesh.normals[i].y > 0.9999f);
                QVERIFY(std::abs(p.y - hi.y) < 1e-4f);
            }
        }
        QVERIFY(centreSamples > 4);
        // No corner reaches the cube's corner: the edges are rounded.
        for (const glm::vec3& p : mesh.positions) QVERIFY(glm::length(p) < std::sqrt(3.0f) - 0.05f);
    }

    void cylinderHasUnitRadiusAndFlatCaps() {
        const SurfaceMesh mesh = makePreviewMesh(MeshKind::Cylinder);
        glm::vec3 lo, hi;
        mesh.boundingBox(lo, hi);
        QVERIFY(std::abs(hi.y - 1.0f) < 0.01f && std::abs(lo.y + 1.0f) < 0.01f);
        float maxRadius = 0.0f;
        for (size_t i = 0; i < mesh.vertexCount(); ++i) {
            const glm::vec3& p = mesh.positions[i];
            maxRadius = std::max(maxRadius, std::hypot(p.x, p.z));
            if (std::abs(p.y) < 0.3f) QVERIFY(std::abs(mesh.normals[i].y) < 0.05f);
        }
        QVERIFY2(maxRadius > 0.9f && maxRadius < 1.01f, qPrintable(QString::number(maxRadius)));
    }

    void objCageQuadsAndTriangles() {
        // A unit cube of quads plus a pyramid of triangles on top, with vt and mixed corners.
        const std::string obj = R"(# test cage
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 4/4 3/3 2/2
f 5/1 6/2 7/3 8/4
f 1/1 2/2 6/3 5/4
f 2/1 3/2 7/3 6/4
f 3/1 4/2 8/3 7/4
f 4/1 1/2 5/3 8/4
)";
        const Cage cage = parseObjCage(obj, "cube.obj");
        QCOMPARE(cage.positions.size(), size_t(8));
        QCOMPARE(cage.faceCount(), 6);
        QCOMPARE(cage.uvs[0].y, 1.0f);  // OBJ v runs up; ours runs down
        const SurfaceMesh mesh = evaluateLimitSurface(cage, {6, 4});
        QCOMPARE(mesh.vertexCount(), size_t(6 * 7 * 7));
        checkOrthonormal(mesh, "cube.obj");
        checkContinuity(mesh, "cube.obj", 30.0f);

        const std::string tris =
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
            "f 1 3 2\nf 1 2 4\nf 2 3 4\nf -4 -1 -2\n";
        const Cage tetra = parseObjCage(tris, "tetra.obj");
        QCOMPARE(tetra.faceCount(), 4);
        QCOMPARE(tetra.faceVertexIndices[9], 0);   // -4 → first vertex
        QCOMPARE(tetra.faceVertexIndices[10], 3);  // -1 → last
        const SurfaceMesh tetraMesh = evaluateLimitSurface(tetra, {4, 4});
        QCOMPARE(tetraMesh.vertexCount(), size_t(4 * 3 * 25));  // 3 ptex faces per triangle
        checkOrthonormal(tetraMesh, "tetra.obj");
        // Planar-projected uvs (no vt) cover [0,1] on the two largest axes.
        float maxU = 0.0f;
        for (const glm::vec2& uv : tetra.uvs) maxU = std::max(maxU, uv.x);
        QCOMPARE(maxU, 1.0f);
    }

    void objErrorsNameFileAndLine_data() {
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("expected");
        QTest::newRow("bad coordinate") << "v 0 0 0\nv 1 x 0\n"
                                        << "bad.obj:2: bad coordinate 'x'";
        QTest::newRow("short vertex") << "# c\n\nv 1 2\n"
                                      << "bad.obj:3: a vertex needs x y z";
        QTest::newRow("index range") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"
                                     << "bad.obj:4: vertex index 7 out of range (3 defined)";
        QTest::newRow("texture range") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n"
                                       << "bad.obj:5: texture index 2 out of range (1 defined)";
        QTest::newRow("two corners") << "v 0 0 0\nv 1 0 0\nf 1 2\n"
                                     << "bad.obj:3: a face needs at least 3 corners";
        QTest::newRow("zero index") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"
                                    << "bad.obj:4: bad vertex index '0'";
        QTest::newRow("no faces") << "v 0 0 0\n"
                                  << "bad.obj: no faces in the OBJ file";
    }
    void objErrorsNameFileAndLine() {
        QFETCH(QString, text);
        QFETCH(QString, expected);
        try {
            parseObjCage(text.toStdString(), "bad.obj");
            QFAIL("no error");
        } catch (const Error& e) {
            QCOMPARE(QString(e.what()), expected);
        }
    }

    void objFileReadErrorsNameTheFile() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("cage.obj").toStdString();
        writeFileAtomic(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n"));
        try {
            loadObjCage(path);
            QFAIL("no error");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).startsWith(QString::fromStdString(path) + ":5: "), e.what());
        }
        try {
            loadObjCage(dir.filePath("missing.obj").toStdString());
            QFAIL("no error");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("missing.obj"));
        }
    }

    void cameraFramesAndLooksAtTarget() {
        OrbitCamera camera;
        camera.frame({-1, -1, -1}, {1, 1, 1}, 16.0f / 9.0f);
        QVERIFY(glm::length(camera.target) < 1e-6f);
        // The bounding sphere (radius √3) fits the vertical field of view.
        const float half = camera.fovYDegrees / 2.0f * 3.14159265f / 180.0f;
        QVERIFY(camera.distance * std::sin(half) >= std::sqrt(3.0f));
        // The target projects to the image centre; up and forward are perpendicular.
        for (float pitch : {0.0f, 45.0f, 90.0f, -90.0f}) {
            camera.pitchDegrees = pitch;
            const glm::vec4 clip = camera.projection(1.0f) * camera.view() * glm::vec4(0, 0, 0, 1);
            QVERIFY(std::abs(clip.x / clip.w) < 1e-5f && std::abs(clip.y / clip.w) < 1e-5f);
            QVERIFY(std::abs(glm::dot(camera.up(), camera.forward())) < 1e-6f);
        }
        const glm::vec3 before = camera.position();
        camera.zoom(1.0f);
        QVERIFY(glm::length(camera.position() - camera.target) <
                glm::length(before - camera.target));
    }
};

QTEST_GUILESS_MAIN(TestViewportMesh)
#include "test_viewport_mesh.moc"
