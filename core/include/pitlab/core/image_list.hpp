// The image list of a flight: one row per image with its file name and, where logged, the
// approximate camera position (GNSS) used for pair selection and as bundle-adjustment priors.
//
// CSV with a header naming the columns (any order, extra columns ignored):
//   name                      the image file name (relative to the image folder), required
//   x_m, y_m, z_m             position in the frame of a "# frame: ..." comment (e.g. ENU, UTM), or
//   lat_deg, lon_deg, h_m     WGS84 position (ellipsoidal height), converted to a local ENU frame
//                             anchored at the first image (GeographicLib, core/frame.hpp).
// pitlab's own images.csv (sim/survey.hpp) has both; x/y/z are preferred when a frame is declared.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

namespace pitlab {

struct ImageRecord {
  std::string name;
  std::optional<Eigen::Vector3d> position;  // metres in ImageList::frame
};

struct ImageList {
  Frame frame;  // of the positions; Unknown when there are none
  std::vector<ImageRecord> images;
};

// Throws InputError naming the file and line: no `name` column, a malformed or non-finite number,
// a duplicate name, x/y/z without a frame comment and no lat/lon/h to fall back on.
ImageList read_image_list(const std::filesystem::path& path);

}  // namespace pitlab
