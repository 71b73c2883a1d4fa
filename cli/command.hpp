// The registry of pitlab subcommands. Each subcommand lives in its own cmd_*.cpp file and exposes
// one function that adds itself to the application and returns the function that runs it once the
// command line has been parsed. cli/ only parses arguments and calls library functions.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "pitlab/core/frame.hpp"

#include "pitlab/estimators/dense.hpp"

namespace pitlab {
struct PointCloud;
namespace estimators {
struct Reconstruction;
struct ImageInput;
}
}  // namespace pitlab

namespace pitlab::cli {

// Runs a parsed subcommand; returns the process exit code. Throws pitlab::Error on failure.
using Runner = std::function<int()>;

struct Command {
  const char* name;
  Runner (*add)(CLI::App& app);
};

// A --frame style option value as a Frame; a bad value is a pitlab::Error naming the option.
Frame frame_option(const std::string& text, const char* option);

// An n x n matrix of numbers given as a JSON array of rows (a record's covariance), or InputError
// naming `path` and `field`.
Eigen::MatrixXd square_matrix(const nlohmann::json& rows, int n, const std::filesystem::path& path, const char* field);

// Defined in the cmd_*.cpp files; listed once in main.cpp.
Runner add_info(CLI::App& app);
Runner add_convert(CLI::App& app);
Runner add_scene(CLI::App& app);
Runner add_fly(CLI::App& app);
Runner add_scan(CLI::App& app);
Runner add_helmert(CLI::App& app);
Runner add_accuracy(CLI::App& app);
Runner add_reconstruct(CLI::App& app);
Runner add_pose_accuracy(CLI::App& app);
Runner add_dense_score(CLI::App& app);
Runner add_georef(CLI::App& app);
Runner add_icp(CLI::App& app);
Runner add_dem(CLI::App& app);
Runner add_volume(CLI::App& app);
Runner add_profile(CLI::App& app);
Runner add_gate(CLI::App& app);
Runner add_filter(CLI::App& app);
Runner add_densify(CLI::App& app);
Runner add_m3c2(CLI::App& app);
Runner add_orient(CLI::App& app);
Runner add_study(CLI::App& app);
Runner add_compare(CLI::App& app);
Runner add_sweep(CLI::App& app);
Runner add_import(CLI::App& app);
Runner add_ortho(CLI::App& app);

// The oriented images of a reconstruction folder (pitlab reconstruct, georef or import: its
// reconstruction.json for the image paths and frame, colmap/ for camera, poses and sparse points)
// (cmd_densify.cpp). Throws InputError naming reconstruction.json or the model's file.
struct OrientedImages {
  Camera camera;
  std::vector<estimators::DenseImage> images;
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> sparse;
  Frame frame;  // Unknown for a model in an arbitrary frame
};
OrientedImages oriented_images(const std::filesystem::path& recon);

// The survey's images (cmd_reconstruct.cpp): those IMAGES_CSV lists (name, optional GNSS position,
// core/image_list.hpp; each file required in `dir` when require_files), or every .jpg/.png/.tif
// in `dir` by name; `frame` gets the positions' frame (Unknown without a list).
std::vector<estimators::ImageInput> survey_images(const std::filesystem::path& dir, const std::string& images_csv, bool require_files, Frame& frame);

// Moves a cloud into frame `to` (positions through GeographicLib, normals by differencing;
// normals dropped for WGS84 degrees) (cmd_convert.cpp). A point the target frame cannot hold (a UTM
// zone's range) is an InputError naming `source` and the point's 1-based index.
void convert_cloud(PointCloud& cloud, const Frame& to, const std::string& source);

// Measures the targets of `gcps_path` (a GCP CSV) in the registered images of `rec`'s main model,
// predicted through the similarity of its camera centres onto the GNSS positions when the model
// is in an arbitrary frame (cmd_reconstruct.cpp), searched within 3 x `position_sigma_m` (the
// GNSS positions' 3D sigma) of the prediction at least; returns targets.csv's content and
// the number of observations.
std::pair<std::string, std::size_t> measure_targets_csv(const std::string& gcps_path, double diameter_m, double position_sigma_m,
                                                        const estimators::Reconstruction& rec);

}  // namespace pitlab::cli
