#include "nodes/btf/angular_sampling.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <numbers>

#include "graph/atomic_file.h"
#include "graph/error.h"

namespace mg {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;

AngularSampling ringSampling(const std::vector<std::pair<double, int>>& rings) {
    AngularSampling s;
    for (auto [theta, count] : rings)
        for (int i = 0; i < count; ++i) s.directions.push_back(directionFromDegrees(theta, 360.0 * i / count));
    return s;
}
}  // namespace

glm::vec3 directionFromDegrees(double thetaDeg, double phiDeg) {
    double t = thetaDeg * kDegToRad, p = phiDeg * kDegToRad;
    glm::vec3 d(float(std::sin(t) * std::cos(p)), float(std::sin(t) * std::sin(p)), float(std::cos(t)));
    // θ = 0 must give exactly (0, 0, 1): the frontal direction is compared by value.
    if (thetaDeg == 0.0) d = glm::vec3(0.0f, 0.0f, 1.0f);
    return d;
}

glm::dvec2 directionToDegrees(const glm::vec3& dir) {
    double rxy = std::hypot(double(dir.x), double(dir.y));
    double theta = std::atan2(rxy, double(dir.z)) / kDegToRad;
    double phi = rxy > 0.0 ? std::atan2(double(dir.y), double(dir.x)) / kDegToRad : 0.0;
    if (phi < 0.0) phi += 360.0;
    if (phi >= 360.0) phi -= 360.0;
    return {theta, phi};
}

AngularSampling bonn81Sampling() {
    return ringSampling({{0, 1}, {15, 6}, {30, 12}, {45, 18}, {60, 20}, {75, 24}});
}

AngularSampling smallSampling() { return ringSampling({{0, 1}, {30, 6}, {60, 6}}); }

void validateSampling(const AngularSampling& sampling, const std::string& what) {
    if (sampling.directions.empty()) throw Error(what + ": no directions");
    for (size_t i = 0; i < sampling.directions.size(); ++i) {
        const glm::vec3& d = sampling.directions[i];
        if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) ||
            std::abs(glm::length(d) - 1.0f) > 1e-3f)
            throw Error(what + ": direction " + std::to_string(i) + " is not a unit vector");
        if (d.z < -1e-6f)
            throw Error(what + ": direction " + std::to_string(i) + " lies below the horizon");
        for (size_t j = 0; j < i; ++j)
            if (glm::length(d - sampling.directions[j]) < 1e-5f)
                throw Error(what + ": directions " + std::to_string(j) + " and " +
                            std::to_string(i) + " coincide");
    }
}

AngularSampling samplingFromJsonFile(const std::filesystem::path& path) {
    const std::string what = "sampling file '" + path.string() + "'";
    std::string bytes = readFile(path);
    QJsonParseError err;
    QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(bytes), &err);
    if (err.error != QJsonParseError::NoError)
        throw Error(what + ": " + err.errorString().toStdString() + " at offset " +
                    std::to_string(err.offset));
    QJsonArray list;
    if (doc.isArray()) list = doc.array();
    else if (doc.isObject() && doc.object().value("directions").isArray())
        list = doc.object().value("directions").toArray();
    else throw Error(what + ": expected [[theta, phi], ...] or {\"directions\": [...]}");
    AngularSampling s;
    for (qsizetype i = 0; i < list.size(); ++i) {
        QJsonArray pair = list[i].toArray();
        if (pair.size() != 2 || !pair[0].isDouble() || !pair[1].isDouble())
            throw Error(what + ": entry " + std::to_string(i) +
                        " is not a [theta, phi] pair of numbers (degrees)");
        double theta = pair[0].toDouble(), phi = pair[1].toDouble();
        if (theta < 0.0 || theta > 90.0)
            throw Error(what + ": entry " + std::to_string(i) + ": theta " +
                        std::to_string(theta) + " outside [0, 90] degrees");
        s.directions.push_back(directionFromDegrees(theta, phi));
    }
    validateSampling(s, what);
    return s;
}

AngularSampling samplingByName(const std::string& nameOrFile) {
    if (nameOrFile == "bonn81") return bonn81Sampling();
    if (nameOrFile == "small") return smallSampling();
    return samplingFromJsonFile(nameOrFile);
}

glm::dvec2 projectToDisk(const glm::vec3& dir) {
    double rxy = std::hypot(double(dir.x), double(dir.y));
    double theta = std::atan2(rxy, double(dir.z));
    double r = std::min(theta, std::numbers::pi / 2) / (std::numbers::pi / 2);
    if (rxy <= 0.0) return {0.0, 0.0};
    return {r * dir.x / rxy, r * dir.y / rxy};
}

namespace {

struct Triangle {
    std::array<int, 3> v;
    glm::dvec2 centre;
    double radius2;
};

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

Triangle makeTriangle(const std::vector<glm::dvec2>& pts, int a, int b, int c) {
    if (cross2(pts[b] - pts[a], pts[c] - pts[a]) < 0.0) std::swap(b, c);  // counter-clockwise
    glm::dvec2 A = pts[a], B = pts[b], C = pts[c];
    double d = 2.0 * (A.x * (B.y - C.y) + B.x * (C.y - A.y) + C.x * (A.y - B.y));
    glm::dvec2 centre(0.0);
    double r2 = std::numeric_limits<double>::infinity();
    if (std::abs(d) > 1e-300) {
        double a2 = glm::dot(A, A), b2 = glm::dot(B, B), c2 = glm::dot(C, C);
        centre = {(a2 * (B.y - C.y) + b2 * (C.y - A.y) + c2 * (A.y - B.y)) / d,
                  (a2 * (C.x - B.x) + b2 * (A.x - C.x) + c2 * (B.x - A.x)) / d};
        r2 = glm::dot(A - centre, A - centre);
    }
    return {{a, b, c}, centre, r2};
}

}  // namespace

HemisphereTriangulation::HemisphereTriangulation(const AngularSampling& sampling) {
    validateSampling(sampling, "angular sampling");
    for (const auto& d : sampling.directions) points_.push_back(projectToDisk(d));
    const int n = int(points_.size());
    if (n < 3) return;  // 1 or 2 directions: locate() falls back to nearest points / segment

    // Bowyer–Watson with a super-triangle far outside the unit disk.
    std::vector<glm::dvec2> pts = points_;
    pts.push_back({-1e3, -1e3});
    pts.push_back({1e3, -1e3});
    pts.push_back({0.0, 1e3});
    std::vector<Triangle> tris{makeTriangle(pts, n, n + 1, n + 2)};
    for (int i = 0; i < n; ++i) {
        const glm::dvec2 p = pts[i];
        std::map<std::pair<int, int>, int> edgeCount;
        std::vector<Triangle> kept;
        kept.reserve(tris.size());
        for (const Triangle& t : tris) {
            glm::dvec2 d = p - t.centre;
            // Strictly inside (with a relative margin): cocircular points, common in ring
            // samplings, count as outside so every triangle stays non-degenerate.
            if (glm::dot(d, d) < t.radius2 * (1.0 - 1e-10)) {
                for (int e = 0; e < 3; ++e) {
                    int a = t.v[e], b = t.v[(e + 1) % 3];
                    ++edgeCount[{std::min(a, b), std::max(a, b)}];
                }
            } else {
                kept.push_back(t);
            }
        }
        tris = std::move(kept);
        for (const auto& [edge, count] : edgeCount)
            if (count == 1 && std::abs(cross2(pts[edge.first] - p, pts[edge.second] - p)) > 1e-14)
                tris.push_back(makeTriangle(pts, edge.first, edge.second, i));
    }
    for (const Triangle& t : tris)
        if (t.v[0] < n && t.v[1] < n && t.v[2] < n) triangles_.push_back(t.v);
}

DirectionWeights HemisphereTriangulation::weights(const glm::vec3& dir) const {
    return locate(projectToDisk(dir));
}

DirectionWeights HemisphereTriangulation::locate(const glm::dvec2& p) const {
    DirectionWeights w;
    // Exactly at a sampled direction: weight 1 there, whatever rounding says.
    for (size_t i = 0; i < points_.size(); ++i) {
        glm::dvec2 d = points_[i] - p;
        if (glm::dot(d, d) < 1e-18) {
            w.index = {int(i), int(i), int(i)};
            return w;
        }
    }
    for (const auto& t : triangles_) {
        glm::dvec2 a = points_[t[0]], b = points_[t[1]], c = points_[t[2]];
        double area = cross2(b - a, c - a);
        double wa = cross2(b - p, c - p) / area;
        double wb = cross2(c - p, a - p) / area;
        double wc = 1.0 - wa - wb;
        const double eps = -1e-9;
        if (wa >= eps && wb >= eps && wc >= eps) {
            wa = std::max(wa, 0.0), wb = std::max(wb, 0.0), wc = std::max(wc, 0.0);
            double s = wa + wb + wc;
            w.index = t;
            w.weight = {float(wa / s), float(wb / s), float(wc / s)};
            return w;
        }
    }
    // Outside the hull: the nearest point on any triangle edge (or the nearest sample).
    double best = std::numeric_limits<double>::infinity();
    auto consider = [&](int i, int j) {
        glm::dvec2 a = points_[i], b = points_[j], ab = b - a;
        double len2 = glm::dot(ab, ab);
        double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
        glm::dvec2 q = a + t * ab;
        double d2 = glm::dot(p - q, p - q);
        if (d2 < best) {
            best = d2;
            w.index = {i, j, j};
            w.weight = {float(1.0 - t), float(t), 0.0f};
        }
    };
    if (triangles_.empty()) {
        for (size_t i = 0; i < points_.size(); ++i)
            for (size_t j = i; j < points_.size(); ++j) consider(int(i), int(j));
    } else {
        for (const auto& t : triangles_)
            for (int e = 0; e < 3; ++e) consider(t[e], t[(e + 1) % 3]);
    }
    return w;
}

}  // namespace mg
