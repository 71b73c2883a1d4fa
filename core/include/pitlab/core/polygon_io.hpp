// Polygon masks from files:
//   .csv      one vertex per line with a header "x,y"; an optional "ring" column (0 = outer,
//             1.. = holes); frame from a "# frame: F" comment.
//   .geojson / .json  a GeoJSON (RFC 7946) Polygon geometry, or a Feature / FeatureCollection whose
//             first geometry is a Polygon. RFC 7946 coordinates are WGS84 longitude/latitude; pitlab
//             also accepts a top-level "pitlab_frame" member naming another frame (ENU, UTM).
// The polygon is validated (Polygon::problem); a self-intersecting ring is an error naming the file.
#pragma once

#include <filesystem>

#include "pitlab/core/polygon.hpp"

namespace pitlab {

Polygon read_polygon(const std::filesystem::path& path, const Frame& default_frame = {});
void write_polygon_geojson(const std::filesystem::path& path, const Polygon& polygon);
void write_polygon_csv(const std::filesystem::path& path, const Polygon& polygon);

}  // namespace pitlab
