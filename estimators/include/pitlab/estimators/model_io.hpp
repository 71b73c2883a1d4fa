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

#include "pitlab/core/metashape_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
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

// A Bundler camera solution (core/bundler_io.hpp: bundle.out and its list.txt, as Metashape, Pix4D,
// RealityCapture, OpenMVG and COLMAP export it) as a pitlab Reconstruction, like
// reconstruction_from_colmap: one component in the model's frame (which is whatever the exporting
// tool wrote: Metashape's local or projected coordinates, COLMAP's arbitrary ones), cameras that
// were not reconstructed left unregistered. The images' size (read from the first registered image)
// places Bundler's centred image positions. Throws InputError as read_bundler does, and where the
// cameras' f, k1, k2 differ (pitlab models one camera), an image of the list is not among
// `images` or its file is missing, fewer than 2 cameras are reconstructed.
Reconstruction reconstruction_from_bundler(const std::filesystem::path& bundle_out, const std::filesystem::path& list_txt,
                                           const std::vector<ImageInput>& images, const Frame& positions_frame);

// OpenSfM's camera solution (core/opensfm_io.hpp: reconstruction.json, the first reconstruction
// of its list, and optionally tracks.csv for the observations; OpenDroneMap's `opensfm/` folder) as
// a pitlab Reconstruction, like reconstruction_from_colmap, in the model's own frame (OpenSfM's
// topocentric frame at its reference_lla, which `model_out` reports; pitlab georeferences it again
// with the GCPs). Without tracks.csv the model has no observations (its reprojection RMSE is 0
// and not measured): Helmert georeferencing and dense matching need none, a bundle adjustment
// does. Throws InputError as read_opensfm does, and where the shots use more than one camera, a
// shot is not among `images` or its file is missing, fewer than 2 shots.
Reconstruction reconstruction_from_opensfm(const std::filesystem::path& reconstruction_json, const std::filesystem::path& tracks_csv,
                                           const std::vector<ImageInput>& images, const Frame& positions_frame,
                                           OpenSfmModel* model_out = nullptr);

// Agisoft Metashape's camera export (core/metashape_io.hpp) as a pitlab Reconstruction: the aligned
// cameras' poses in the chunk's coordinates (arbitrary frame and scale; the chunk's transform is
// in `model_out`), the camera from the one sensor they use. A camera's label names its image, with
// or without the extension. The export holds no tie points: the model has no points and no
// observations (Helmert georeferencing works, dense matching needs points). `marks` gets the
// markers' projections (marker label, image name, pitlab pixel), Metashape's own measurements of
// the targets. Throws InputError as read_metashape_xml does, and where the aligned cameras use more
// than one sensor, a camera's label is not among `images`, fewer than 2 are aligned.
struct MetashapeMark {
  std::string marker, image;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};
// The cameras of a Metashape import (`m` its model, `rec` from reconstruction_from_metashape) moved
// by the chunk's transform into `to`, as Metashape georeferences them: X_world = s R X_chunk + t
// gives geocentric coordinates (ECEF, WGS84) for a chunk in a geographic or projected CRS, and the
// grid's own coordinates for a chunk in a local one (reference LOCAL_CS: Agisoft Metashape Python
// Reference, Chunk.transform and CoordinateSystem.project). The poses are then written rigidly in
// `to`: ENU(lat,lon,h) or ECEF for a geocentric chunk, LOCAL(name) for a local one (a map projection
// is not rigid: georeference into it from the GCPs instead). The model becomes georeferenced in
// `to`; the images' GNSS positions are converted into `to` (both georeferenced) or must already be
// in it. Throws InputError naming `xml` where the chunk has no transform or reference, the
// transform is not a similarity, or `to` is not one of those frames.
void apply_metashape_chunk_transform(Reconstruction& rec, const MetashapeModel& m, const Frame& to, const std::filesystem::path& xml);

Reconstruction reconstruction_from_metashape(const std::filesystem::path& xml, const std::vector<ImageInput>& images, const Frame& positions_frame,
                                             MetashapeModel* model_out = nullptr, std::vector<MetashapeMark>* marks = nullptr);

// Writes reconstruction.json, sparse.ply and colmap/ into `dir`; returns the files written.
std::vector<std::filesystem::path> write_reconstruction(const std::filesystem::path& dir, const Reconstruction& rec);

}  // namespace pitlab::estimators
