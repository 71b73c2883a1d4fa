// Rendering simulated images with the real POV-Ray program (povray 3.7).
//
// Camera convention. A pinhole camera (core/camera.hpp: OpenCV axes x right, y down, z forward;
// the centre of the top-left pixel at (0, 0)) at pose (world_from_cam, centre) in ENU becomes a
// POV-Ray perspective camera with explicit vectors, each mapped ENU -> POV as (e, n, u) -> <e, u, n>
// (scenes/povray.hpp):
//   location  = centre
//   right     = W x_cam                  (W pixels wide: one unit of image x per pixel)
//   up        = -H (fx / fy) y_cam       (image up)
//   direction = fx z_cam + ((W - 1) / 2 - cx) x_cam + ((H - 1) / 2 - cy) y_cam
// POV-Ray shoots pixel (i, j) through direction + ((i + 0.5) / W - 0.5) right + (0.5 - (j + 0.5) / H) up;
// for pixel i at OpenCV x = i that is the ray whose pinhole projection is x = i exactly, so no
// half-pixel shift remains. The explicit vectors fix the handedness: `right` points along image
// right in the world, so nothing is mirrored, and a straight-down view needs no `sky`.
// The images are ideal pinhole renders; lens distortion and the other sensor effects are applied
// afterwards (effects.hpp).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pitlab/core/camera.hpp"
#include "pitlab/core/pose.hpp"

namespace pitlab::sim {

// The camera block of a .pov file for this pinhole camera and pose.
std::string povray_camera(const Camera& camera, const Pose& pose);

struct RenderOptions {
  double antialias = 0.1;   // +A threshold (0 = supersample every pixel); negative disables it
  int antialias_depth = 3;  // +R: up to depth^2 samples per pixel
  int jobs = 0;             // concurrent povray processes; 0 = all cores
  std::filesystem::path cache_dir;  // content-hashed PNGs: <hash>.png
};

struct RenderJob {
  std::string name;          // for progress and errors
  Camera camera;             // size and intrinsics
  Pose pose;
  std::filesystem::path output_png;
  // POV-Ray declarations before the scene include: what changes from image to image (the image's
  // time for moving objects, PitlabTime; the sun's direction, PitlabSunDirection). Part of the
  // cache key.
  std::string prelude{};
};

struct RenderStats {
  int rendered = 0, cached = 0;
  double seconds = 0.0;
};

// Renders every job with `povray` (each process single-threaded, `jobs` of them at once), with a
// progress bar. A job whose hash (scene include contents, camera text, size and options, POV-Ray's
// version) is in the cache is copied from it instead. Throws pitlab::Error carrying the tail of
// POV-Ray's output when povray is missing or a render fails. Outputs are written atomically.
RenderStats render_images(const std::filesystem::path& scene_include, const std::vector<RenderJob>& jobs,
                          const RenderOptions& options);

// "POV-Ray 3.7.0.10..." or an empty string when povray cannot be run.
std::string povray_version();

}  // namespace pitlab::sim
