// Synthetic survey blocks for the estimators' tests: a distortion-free pinhole camera with a
// centred principal point, and nadir poses on parallel lines (image top north, lines along x),
// the geometry whose truth the tests know exactly.
#pragma once

#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab::test {

inline Camera pinhole(int width_px, int height_px, double focal_px) {
  Camera c;
  c.width_px = width_px, c.height_px = height_px, c.fx_px = c.fy_px = focal_px;
  c.cx_px = (width_px - 1) / 2.0, c.cy_px = (height_px - 1) / 2.0;
  return c;
}

// `lines` x `per_line` nadir cameras at `height_m`, `dx_m` apart along a line, `dy_m` between lines.
inline std::vector<Pose> nadir_lines(int lines, int per_line, double dx_m, double dy_m, double height_m) {
  std::vector<Pose> poses;
  for (int line = 0; line < lines; ++line)
    for (int k = 0; k < per_line; ++k) {
      Pose p;
      p.world_from_cam << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      p.centre = {k * dx_m, line * dy_m, height_m};
      poses.push_back(p);
    }
  return poses;
}

}  // namespace pitlab::test
