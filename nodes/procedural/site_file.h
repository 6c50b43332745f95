#pragma once
// SiteSet files: JSON (docs/formats.md) —
//   {"format": "mesograph-sites", "version": 1,
//    "sites": [{"id": 7, "vertices": [[u, v], ...], "depth": 1.0, "centroid": [u, v]}, ...]}
// Texture coordinates are in the unit torus [0,1)²; ids are those of the crack node's cell-id map.
#include <string>

#include "graph/site_set.h"

namespace mg {

std::string siteSetToJson(const SiteSet& sites);
// `source` names the input in error messages, which also give the JSON path.
SiteSet siteSetFromJson(const std::string& json, const std::string& source);

void writeSiteSetJson(const SiteSet& sites, const std::string& path);  // atomic
SiteSet readSiteSetJson(const std::string& path);

}  // namespace mg
