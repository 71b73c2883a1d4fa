// Point pairs for a Helmert estimate from CSV: a header naming id, src_x, src_y, src_z, dst_x,
// dst_y, dst_z and optionally src_sx, src_sy, src_sz, dst_sx, dst_sy, dst_sz (1-sigma, metres;
// defaults 0 and 1), columns in any order, one pair per row, ids unique. Throws InputError naming
// file:line:column for a missing column, a short row, an empty or repeated id, a value that is not
// a number or is not finite.
#pragma once

#include <filesystem>
#include <vector>

#include "pitlab/estimators/helmert.hpp"

namespace pitlab::estimators {

std::vector<PointPair> read_point_pairs(const std::filesystem::path& path);

}  // namespace pitlab::estimators
