// Output of a sparse reconstruction (reconstruction.hpp), each file written atomically:
//   reconstruction.json  pitlab's own record: camera (input and refined), per-image pose, component,
//                        reprojection RMSE and counts, components, unregistered images, stage times
//   sparse.ply           points with colour (mean over their observations), track_length and
//                        reprojection_error_px fields, in the model's frame
//   colmap/cameras.txt, images.txt, points3D.txt   COLMAP's text model (docs colmap.github.io,
//                        "Output format"), so that the model opens in COLMAP's GUI and the tools
//                        that read it. COLMAP puts the centre of the top-left pixel at (0.5, 0.5),
//                        pitlab (OpenCV) at (0, 0): principal point and 2D points are shifted by
//                        +0.5 px on export. Camera model OPENCV (fx fy cx cy k1 k2 p1 p2), or
//                        FULL_OPENCV when k3 is not zero. Poses are camera-from-world, as COLMAP's.
// Only the first (largest) component is exported as a model; the others are listed in the JSON.
#pragma once

#include <filesystem>
#include <vector>

#include "pitlab/core/point_cloud.hpp"
#include "pitlab/estimators/reconstruction.hpp"

namespace pitlab::estimators {

// The points of a component as a cloud (frame: the positions' when georeferenced, else unknown),
// with colours read from the images at their observations.
PointCloud sparse_cloud(const Reconstruction& rec, const Component& component);

// `points` (sparse_cloud of the component) saves reading the images again when already made.
void write_colmap_text(const std::filesystem::path& dir, const Reconstruction& rec, const Component& component,
                       const PointCloud* points = nullptr);

// A COLMAP text model (core/colmap_io.hpp; e.g. the colmap/ folder pitlab writes, or COLMAP's own)
// as a bundle problem: poses in the images' order, points, observations; `names` gets the image
// names. One camera only (a survey flies one). Throws InputError otherwise.
BundleProblem bundle_problem_of(const std::filesystem::path& colmap_dir, std::vector<std::string>& names);

// Another tool's sparse reconstruction, a COLMAP text model (COLMAP itself, or any tool that
// exports the format), as a pitlab Reconstruction of one component in the model's arbitrary frame
// (not georeferenced), so that the same stages (georef, densify, the study's report) judge it.
// `images` are the survey's images (name, path, optional GNSS position in `positions_frame`);
// each of the model's images must be one of them (by name); those it lacks are unregistered.
// The reprojection RMSE is recomputed from the model's observations with pitlab's camera model.
// Throws InputError: no model folder, a binary model (naming the conversion command), more than
// one camera, an image of the model that is not among `images` or whose file is missing, a model
// with fewer than 2 registered images.
Reconstruction reconstruction_from_colmap(const std::filesystem::path& model_dir, const std::vector<ImageInput>& images,
                                          const Frame& positions_frame);

// Writes reconstruction.json, sparse.ply and colmap/ into `dir`; returns the files written.
std::vector<std::filesystem::path> write_reconstruction(const std::filesystem::path& dir, const Reconstruction& rec);

}  // namespace pitlab::estimators
