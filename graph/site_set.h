#pragma once
// SiteSet: polyline Voronoi sites on the unit torus [0,1)² (paper §5.1). A point site is a
// polyline of one vertex. Vertices of one site are stored unwrapped (consecutive vertices are
// close), so a site crossing the tile border keeps its shape; consumers wrap when they raster.
#include <glm/vec2.hpp>
#include <vector>

#include "data.h"

namespace mg {

struct Site {
    int id = 0;                       // stable id, stored in the crack node's cell-id map
    std::vector<glm::vec2> vertices;  // at least one; unit-torus texture coordinates
    float depth = 1.0f;               // crack depth factor (morphing fades spawned sites in)
    // Centre of gravity of the polyline (length-weighted mean of its segments' midpoints),
    // wrapped into [0,1)².
    glm::vec2 centroid() const;
    bool operator==(const Site&) const = default;
};

class SiteSet final : public Data {
public:
    SiteSet() = default;
    explicit SiteSet(std::vector<Site> sites) : sites_(std::move(sites)) {}

    PortType portType() const override { return PortType::SiteSet; }
    size_t memoryBytes() const override;
    uint64_t contentHash() const override;

    const std::vector<Site>& sites() const { return sites_; }
    std::vector<Site>& sites() { return sites_; }
    size_t size() const { return sites_.size(); }
    bool operator==(const SiteSet& o) const { return sites_ == o.sites_; }

private:
    std::vector<Site> sites_;
};

using SiteSetPtr = std::shared_ptr<const SiteSet>;

}  // namespace mg
