// POV-Ray export of a scene: `scene.inc` (meshes with textures, targets, sun, sky; no camera) and
// `preview.pov` (scene.inc seen by an orthographic camera straight down over the extent).
// The files are self-contained: they include none of POV-Ray's standard include files.
//
// Axes. POV-Ray is left-handed with y up. pitlab writes an ENU point (e, n, u) as the POV vector
// <e, u, n>. Swapping two axes is a reflection, and it is exactly the one that turns the
// right-handed ENU frame into POV-Ray's left-handed one, so the world is not mirrored: east stays
// east and north stays north when viewed from above. Cameras must be set with explicit `right`,
// `up` and `direction` vectors; for a view straight down, right = <+width, 0, 0> (east),
// up = <0, 0, +height> (north), direction = <0, -1, 0>.
//
// Pixels. POV-Ray samples pixel (i, j) at its centre, i.e. at (i + 0.5, j + 0.5) image units from
// the top-left corner, whereas pitlab's (OpenCV's) pixel coordinates put the centre of pixel (0, 0)
// at (0, 0). ortho_pixel() returns OpenCV convention coordinates.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "pitlab/scenes/scene.hpp"

namespace pitlab::scenes {

inline Eigen::Vector3d pov_from_enu(const Eigen::Vector3d& enu) { return {enu.x(), enu.z(), enu.y()}; }

// A straight-down orthographic view: the image covers width_m x height_m metres centred on `centre`
// (ENU east, north), image right = east, image up = north.
struct OrthoView {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double width_m = 1.0, height_m = 1.0;
  int width_px = 100, height_px = 100;
};

// The view that covers a scene's extent at `cell_m` metres per pixel.
OrthoView ortho_view_of(const BuiltScene& scene, double cell_m);

// Pixel (OpenCV convention) at which the orthographic view images an ENU point.
Eigen::Vector2d ortho_pixel(const OrthoView& view, const Eigen::Vector3d& enu);

// The text of scene.inc and of an orthographic camera file that includes it.
std::string povray_scene(const BuiltScene& scene);
std::string povray_scene(const BuiltScene& scene, const Mesh& ground);  // another epoch's ground
std::string povray_ortho_camera(const OrthoView& view, const std::string& include_file);
// The map view of a whole scene (0.05 m/px, coarser when that would exceed 4000 px) on "scene.inc".
std::string povray_preview(const BuiltScene& scene);

struct PovFiles {
  std::filesystem::path include, preview;
};
// Writes scene.inc and preview.pov (a map view at 0.05 m/px, or coarser for big scenes) into dir.
PovFiles write_povray(const BuiltScene& scene, const std::filesystem::path& dir);

}  // namespace pitlab::scenes
