#include "site_file.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <set>

#include "graph/atomic_file.h"
#include "graph/error.h"

namespace mg {

std::string siteSetToJson(const SiteSet& sites) {
    QJsonArray list;
    for (const Site& s : sites.sites()) {
        QJsonArray vertices;
        for (const auto& v : s.vertices) vertices.append(QJsonArray{double(v.x), double(v.y)});
        const glm::vec2 c = s.centroid();
        list.append(QJsonObject{{"id", s.id},
                                {"vertices", vertices},
                                {"depth", double(s.depth)},
                                {"centroid", QJsonArray{double(c.x), double(c.y)}}});
    }
    QJsonObject root{{"format", "mesograph-sites"}, {"version", 1}, {"sites", list}};
    return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

SiteSet siteSetFromJson(const std::string& json, const std::string& source) {
    QJsonParseError err;
    QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &err);
    if (err.error != QJsonParseError::NoError)
        throw Error(source + ": malformed JSON at byte " + std::to_string(err.offset) + ": " +
                    err.errorString().toStdString());
    auto fail = [&](const std::string& path, const std::string& what) {
        return Error(source + ": " + path + ": " + what);
    };
    if (!doc.isObject()) throw fail("(top level)", "expected an object");
    const QJsonObject root = doc.object();
    if (root.contains("format") && root["format"].toString() != "mesograph-sites")
        throw fail("format", "not a MesoGraph site file");
    if (root.contains("version") && root["version"].toDouble() > 1)
        throw fail("version", "newer than this MesoGraph understands (1)");
    if (!root["sites"].isArray()) throw fail("sites", "expected an array");
    const QJsonArray list = root["sites"].toArray();
    std::vector<Site> sites;
    std::set<int> ids;
    for (int i = 0; i < list.size(); ++i) {
        const std::string path = "sites[" + std::to_string(i) + "]";
        if (!list[i].isObject()) throw fail(path, "expected an object");
        const QJsonObject o = list[i].toObject();
        Site s;
        const double id = o["id"].toDouble(std::nan(""));
        if (!o["id"].isDouble() || id != std::floor(id) || std::abs(id) > 2.0e9)
            throw fail(path + ".id", "expected an integer");
        s.id = int(id);
        if (!ids.insert(s.id).second) throw fail(path + ".id", "duplicate id " + std::to_string(s.id));
        if (!o["vertices"].isArray() || o["vertices"].toArray().isEmpty())
            throw fail(path + ".vertices", "expected a non-empty array of [u, v]");
        const QJsonArray vs = o["vertices"].toArray();
        for (int k = 0; k < vs.size(); ++k) {
            const QJsonArray p = vs[k].toArray();
            if (!vs[k].isArray() || p.size() != 2 || !p[0].isDouble() || !p[1].isDouble() ||
                !std::isfinite(p[0].toDouble()) || !std::isfinite(p[1].toDouble()))
                throw fail(path + ".vertices[" + std::to_string(k) + "]", "expected [u, v] numbers");
            s.vertices.emplace_back(float(p[0].toDouble()), float(p[1].toDouble()));
        }
        if (o.contains("depth")) {
            if (!o["depth"].isDouble() || !std::isfinite(o["depth"].toDouble()))
                throw fail(path + ".depth", "expected a number");
            s.depth = float(o["depth"].toDouble());
        }
        sites.push_back(std::move(s));
    }
    return SiteSet(std::move(sites));
}

void writeSiteSetJson(const SiteSet& sites, const std::string& path) {
    writeFileAtomic(path, siteSetToJson(sites));
}

SiteSet readSiteSetJson(const std::string& path) { return siteSetFromJson(readFile(path), path); }

}  // namespace mg
