// OpenDroneMap's georeferencing of its outputs: odm_georeferencing/coords.txt.
#pragma once

#include <Eigen/Core>
#include <filesystem>

#include "pitlab/core/frame.hpp"

namespace pitlab {

// The frame of OpenDroneMap's outputs from odm_georeferencing/coords.txt: line 1 "WGS84 UTM
// <zone><N|S>", line 2 the easting and northing offset of the model coordinates.
struct OdmFrame {
  Frame frame;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
};
// Throws InputError naming file:line for a missing file, a first line that is not "WGS84 UTM
// <zone><N|S>" with a zone of 1-60, or a second line without two finite numbers.
OdmFrame read_odm_coords(const std::filesystem::path& path);

}  // namespace pitlab
