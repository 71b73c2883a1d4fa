// GCP / check-point lists as CSV with the header `id,role,x,y,z,sx,sy,sz`:
//   role     control | check
//   x y z    coordinates in the file's frame (metres; degrees for x = lon, y = lat in WGS84)
//   sx sy sz 1-sigma survey precision per axis in metres (e.g. RTK 0.025,0.025,0.05)
// The frame is named in a "# frame: F" comment line (see Frame::parse) or given by the caller.
// Duplicate ids, unknown roles, non-numeric values, NaN coordinates and negative sigmas are errors
// that name the line.
#pragma once

#include <filesystem>

#include "pitlab/core/gcp.hpp"

namespace pitlab {

GcpSet read_gcp_csv(const std::filesystem::path& path, const Frame& default_frame = {});
void write_gcp_csv(const std::filesystem::path& path, const GcpSet& gcps);

}  // namespace pitlab
