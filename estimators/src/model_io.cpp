#include "pitlab/estimators/model_io.hpp"

#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/bundler_io.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/metashape_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/ply.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/version.hpp"

namespace pitlab::estimators {
namespace fs = std::filesystem;
using json = nlohmann::json;
namespace {

template <class V>
const auto& at(const V& v, int i) {
  return v[static_cast<std::size_t>(i)];
}

json camera_json(const Camera& c) {
  return {{"model", c.model}, {"width_px", c.width_px}, {"height_px", c.height_px}, {"fx_px", c.fx_px}, {"fy_px", c.fy_px},
          {"cx_px", c.cx_px}, {"cy_px", c.cy_px},
          {"distortion", {{"k1", c.distortion.k1}, {"k2", c.distortion.k2}, {"k3", c.distortion.k3}, {"p1", c.distortion.p1}, {"p2", c.distortion.p2}}}};
}

// Per point of the model: its reprojection error (RMS over its observations, px).
std::vector<double> point_errors(const SfmResult& m) {
  std::vector<double> sum(m.points.size(), 0.0);
  std::vector<int> count(m.points.size(), 0);
  for (const auto& ob : m.observations) {
    const auto px = m.camera.project(at(m.poses, ob.image)->cam_from_world_point(at(m.points, ob.point)));
    sum[static_cast<std::size_t>(ob.point)] += (*px - ob.pixel).squaredNorm();
    ++count[static_cast<std::size_t>(ob.point)];
  }
  for (std::size_t p = 0; p < sum.size(); ++p) sum[p] = count[p] ? std::sqrt(sum[p] / count[p]) : 0.0;
  return sum;
}

}  // namespace

PointCloud sparse_cloud(const Reconstruction& rec, const Component& c) {
  const SfmResult& m = c.model;
  PointCloud cloud;
  cloud.frame = m.georeferenced ? rec.positions_frame : Frame::unknown();
  cloud.positions = m.points;
  // Colour: the mean of the pixels the point is observed at, image by image.
  std::vector<Eigen::Vector3d> sum(m.points.size(), Eigen::Vector3d::Zero());
  std::vector<int> count(m.points.size(), 0);
  std::vector<std::vector<const Observation2D*>> by_image(rec.images.size());
  for (const auto& ob : m.observations) by_image[static_cast<std::size_t>(ob.image)].push_back(&ob);
  for (std::size_t i = 0; i < by_image.size(); ++i) {
    if (by_image[i].empty() || rec.images[i].path.empty()) continue;
    const cv::Mat img = cv::imread(rec.images[i].path.string(), cv::IMREAD_COLOR);
    if (img.empty()) continue;  // read before; a colour is not worth failing the export for
    for (const Observation2D* ob : by_image[i]) {
      const int x = static_cast<int>(std::lround(ob->pixel.x())), y = static_cast<int>(std::lround(ob->pixel.y()));
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const cv::Vec3b bgr = img.at<cv::Vec3b>(y, x);
      sum[static_cast<std::size_t>(ob->point)] += Eigen::Vector3d(bgr[2], bgr[1], bgr[0]);
      ++count[static_cast<std::size_t>(ob->point)];
    }
  }
  for (std::size_t p = 0; p < sum.size(); ++p) {
    const Eigen::Vector3d rgb = count[p] ? Eigen::Vector3d(sum[p] / count[p]) : Eigen::Vector3d::Constant(128);
    cloud.colors.push_back({static_cast<std::uint8_t>(std::lround(rgb.x())), static_cast<std::uint8_t>(std::lround(rgb.y())),
                            static_cast<std::uint8_t>(std::lround(rgb.z()))});
  }
  const std::vector<int> lengths = m.track_lengths();
  const std::vector<double> errors = point_errors(m);
  cloud.add_field("track_length", ValueType::UInt16).values.assign(lengths.begin(), lengths.end());
  cloud.add_field("reprojection_error_px", ValueType::Float32).values = errors;
  return cloud;
}

void write_colmap_text(const fs::path& dir, const Reconstruction& rec, const Component& c, const PointCloud* points_cloud) {
  const SfmResult& m = c.model;
  const Camera& k = m.camera;
  const Distortion& d = k.distortion;
  std::string cameras = "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n";
  if (d.k3 == 0.0)
    cameras += fmt::format("1 OPENCV {} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", k.width_px, k.height_px, k.fx_px, k.fy_px,
                           k.cx_px + 0.5, k.cy_px + 0.5, d.k1, d.k2, d.p1, d.p2);
  else
    cameras += fmt::format("1 FULL_OPENCV {} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} 0 0 0\n", k.width_px, k.height_px,
                           k.fx_px, k.fy_px, k.cx_px + 0.5, k.cy_px + 0.5, d.k1, d.k2, d.p1, d.p2, d.k3);
  // 2D points per image: its observations, numbered in order; the 3D points' tracks refer to them.
  std::vector<std::vector<const Observation2D*>> by_image(rec.images.size());
  for (const auto& ob : m.observations) by_image[static_cast<std::size_t>(ob.image)].push_back(&ob);
  std::vector<std::vector<std::pair<int, int>>> track(m.points.size());  // (image id, 2D index)
  std::string images = fmt::format(
      "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: {}\n",
      c.images.size());
  for (int i : c.images) {
    const Pose& p = *at(m.poses, i);
    const Eigen::Matrix3d r = p.world_from_cam.transpose();
    const Eigen::Quaterniond q(r);
    const Eigen::Vector3d t = -r * p.centre;
    images += fmt::format("{} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g} {:.12g} 1 {}\n", i + 1, q.w(), q.x(), q.y(), q.z(), t.x(), t.y(),
                          t.z(), at(rec.images, i).name);
    std::string line;
    const auto& obs = by_image[static_cast<std::size_t>(i)];
    for (std::size_t k2 = 0; k2 < obs.size(); ++k2) {
      line += fmt::format("{}{:.3f} {:.3f} {}", k2 ? " " : "", obs[k2]->pixel.x() + 0.5, obs[k2]->pixel.y() + 0.5, obs[k2]->point + 1);
      track[static_cast<std::size_t>(obs[k2]->point)].emplace_back(i + 1, static_cast<int>(k2));
    }
    images += line + "\n";
  }
  const PointCloud cloud = points_cloud ? *points_cloud : sparse_cloud(rec, c);
  const std::vector<double>& errors = cloud.field("reprojection_error_px")->values;
  std::string points = fmt::format(
      "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: {}\n",
      m.points.size());
  for (std::size_t p = 0; p < m.points.size(); ++p) {
    const Eigen::Vector3d& x = m.points[p];
    const Rgb8 col = cloud.colors[p];
    points += fmt::format("{} {:.6f} {:.6f} {:.6f} {} {} {} {:.4f}", p + 1, x.x(), x.y(), x.z(), col.r, col.g, col.b, errors[p]);
    for (const auto& [img, idx] : track[p]) points += fmt::format(" {} {}", img, idx);
    points += "\n";
  }
  write_text_atomically(dir / "cameras.txt", cameras);
  write_text_atomically(dir / "images.txt", images);
  write_text_atomically(dir / "points3D.txt", points);
}

BundleProblem bundle_problem_of(const fs::path& dir, std::vector<std::string>& names) {
  const ColmapModel m = read_colmap_text(dir);
  if (m.cameras.size() != 1) throw InputError({(dir / "cameras.txt").string()}, fmt::format("expected one camera, found {}", m.cameras.size()));
  BundleProblem b;
  b.camera = m.cameras.begin()->second;
  std::map<long, int> index;
  for (const auto& p : m.points) index[p.id] = static_cast<int>(b.points.size()), b.points.push_back(p.position);
  names.clear();
  for (const auto& im : m.images) {
    const int i = static_cast<int>(b.poses.size());
    b.poses.push_back(im.pose);
    names.push_back(im.name);
    for (std::size_t k = 0; k < im.xy.size(); ++k)
      if (const auto it = index.find(im.point3d_ids[k]); im.point3d_ids[k] >= 0 && it != index.end())
        b.observations.push_back({i, it->second, im.xy[k]});
  }
  return b;
}

namespace {

// Another tool's model (poses in its images' order, their names) as a Reconstruction of one
// component over the survey's images; `source` is the file named by errors about the model's images.
Reconstruction reconstruction_of(const BundleProblem& b, const std::vector<std::string>& names, const std::vector<ImageInput>& images,
                                 const Frame& positions_frame, const fs::path& source) {
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < images.size(); ++i) index[images[i].name] = static_cast<int>(i);
  Reconstruction rec;
  rec.images = images;
  rec.positions_frame = positions_frame;
  rec.camera = b.camera;
  rec.image_size.assign(images.size(), Eigen::Vector2i(b.camera.width_px, b.camera.height_px));
  rec.features.assign(images.size(), 0);
  Component c;
  c.model.camera = b.camera;
  c.model.poses.assign(images.size(), std::nullopt);
  std::vector<int> image_of(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto it = index.find(names[k]);
    if (it == index.end()) throw InputError({source.string()}, fmt::format("image '{}' of the model is not among the survey's images", names[k]));
    if (!fs::exists(images[static_cast<std::size_t>(it->second)].path))
      throw InputError({images[static_cast<std::size_t>(it->second)].path.string()}, fmt::format("image '{}' of the model: file not found", names[k]));
    image_of[k] = it->second;
    c.model.poses[static_cast<std::size_t>(it->second)] = b.poses[k];
    c.model.order.push_back(it->second);
  }
  if (names.size() < 2) throw InputError({source.string()}, fmt::format("{} registered image(s); a model needs at least 2", names.size()));
  c.model.points = b.points;
  for (std::size_t k = 0; k < b.points.size(); ++k) c.model.point_track.push_back(static_cast<int>(k));
  double ss = 0.0;
  std::size_t n = 0;
  for (const auto& o : b.observations) {
    Observation2D ob = o;
    ob.image = image_of[static_cast<std::size_t>(o.image)];
    c.model.observations.push_back(ob);
    ++rec.features[static_cast<std::size_t>(ob.image)];
    const auto px = b.camera.project(b.poses[static_cast<std::size_t>(o.image)].cam_from_world_point(b.points[static_cast<std::size_t>(o.point)]));
    if (px) ss += (*px - o.pixel).squaredNorm(), ++n;
  }
  c.model.reprojection_rmse_px = n ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
  std::vector<int> registered = image_of;
  std::sort(registered.begin(), registered.end());
  c.images = registered;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (!c.model.poses[i]) rec.unregistered.push_back(static_cast<int>(i));
  rec.tracks = static_cast<int>(b.points.size());
  rec.components.push_back(std::move(c));
  return rec;
}

}  // namespace

Reconstruction reconstruction_from_colmap(const fs::path& dir, const std::vector<ImageInput>& images, const Frame& positions_frame) {
  if (!fs::is_directory(dir)) throw InputError({dir.string()}, "not a folder (expected a COLMAP text model: cameras.txt, images.txt, points3D.txt)");
  if (!fs::exists(dir / "cameras.txt") && fs::exists(dir / "cameras.bin"))
    throw InputError({dir.string()}, fmt::format("a binary COLMAP model; convert it to text first: colmap model_converter --input_path {} "
                                                 "--output_path OUT --output_type TXT",
                                                 dir.string()));
  for (const char* f : {"cameras.txt", "images.txt"})
    if (!fs::exists(dir / f)) throw InputError({(dir / f).string()}, "missing: not a COLMAP text model");
  std::vector<std::string> names;
  const BundleProblem b = bundle_problem_of(dir, names);
  return reconstruction_of(b, names, images, positions_frame, dir / "images.txt");
}

static BundleProblem bundle_problem_of_bundler(const BundlerModel& m, int width_px, int height_px, std::vector<std::string>& names,
                                        const fs::path& source) {
  BundleProblem b;
  const BundlerCamera* first = nullptr;
  std::vector<int> index(m.cameras.size(), -1);
  names.clear();
  for (std::size_t k = 0; k < m.cameras.size(); ++k) {
    const BundlerCamera& c = m.cameras[k];
    if (!c.registered()) continue;
    // One camera for the survey: Bundler files from SfM tools repeat its calibration per image.
    if (!first) first = &c, b.camera = camera_of(c, width_px, height_px);
    const double tol = 1e-6 * first->f;
    if (std::abs(c.f - first->f) > tol || std::abs(c.k1 - first->k1) > 1e-9 || std::abs(c.k2 - first->k2) > 1e-9)
      throw InputError({source.string()}, fmt::format("camera {} ({}) has f, k1, k2 = {}, {}, {} where camera {} has {}, {}, {}: pitlab models one "
                                                      "camera per survey",
                                                      k, m.names[k], c.f, c.k1, c.k2, first - m.cameras.data(), first->f, first->k1, first->k2));
    index[k] = static_cast<int>(b.poses.size());
    b.poses.push_back(pose_of(c));
    names.push_back(m.names[k]);
  }
  for (const auto& p : m.points) {
    const int j = static_cast<int>(b.points.size());
    b.points.push_back(p.position);
    for (const auto& v : p.views) b.observations.push_back({index[static_cast<std::size_t>(v.camera)], j, pixel_of(v.xy, width_px, height_px)});
  }
  return b;
}

Reconstruction reconstruction_from_bundler(const fs::path& bundle_out, const fs::path& list_txt, const std::vector<ImageInput>& images,
                                           const Frame& positions_frame) {
  const BundlerModel m = read_bundler(bundle_out, list_txt);
  // Bundler's image positions are from the centre: the images' size is needed to place them.
  const ImageInput* sized = nullptr;
  for (std::size_t k = 0; k < m.cameras.size() && !sized; ++k)
    if (m.cameras[k].registered())
      for (const auto& im : images)
        if (im.name == m.names[k]) sized = &im;
  if (!sized) throw InputError({list_txt.string()}, "no reconstructed camera of the model is among the survey's images");
  const cv::Mat im = cv::imread(sized->path.string(), cv::IMREAD_GRAYSCALE);
  if (im.empty()) throw InputError({sized->path.string()}, "not an image OpenCV can read (Bundler's positions need the images' size)");
  std::vector<std::string> names;
  const BundleProblem b = bundle_problem_of_bundler(m, im.cols, im.rows, names, bundle_out);
  return reconstruction_of(b, names, images, positions_frame, list_txt);
}

Reconstruction reconstruction_from_opensfm(const fs::path& reconstruction_json, const fs::path& tracks_csv, const std::vector<ImageInput>& images,
                                           const Frame& positions_frame, OpenSfmModel* model_out) {
  OpenSfmModel m = read_opensfm(reconstruction_json, tracks_csv);
  std::set<std::string> used;
  for (const auto& s : m.shots) used.insert(s.camera);
  if (used.size() != 1)
    throw InputError({reconstruction_json.string()}, fmt::format("the shots use {} cameras; pitlab models one camera per survey", used.size()));
  const OpenSfmCamera& cam = *std::find_if(m.cameras.begin(), m.cameras.end(), [&](const OpenSfmCamera& c) { return c.id == *used.begin(); });
  BundleProblem b;
  b.camera = camera_of(cam);
  std::vector<std::string> names;
  std::map<std::string, int> shot_index, point_index;
  for (const auto& s : m.shots) shot_index[s.name] = static_cast<int>(b.poses.size()), b.poses.push_back(pose_of(s)), names.push_back(s.name);
  for (const auto& p : m.points) point_index[p.id] = static_cast<int>(b.points.size()), b.points.push_back(p.position);
  for (const auto& o : m.observations) b.observations.push_back({shot_index.at(o.image), point_index.at(o.track), pixel_of(cam, o.normalised)});
  Reconstruction rec = reconstruction_of(b, names, images, positions_frame, reconstruction_json);
  if (model_out) *model_out = std::move(m);
  return rec;
}

Reconstruction reconstruction_from_metashape(const fs::path& xml, const std::vector<ImageInput>& images, const Frame& positions_frame,
                                             MetashapeModel* model_out, std::vector<MetashapeMark>* marks) {
  MetashapeModel m = read_metashape_xml(xml);
  // Metashape labels a camera by its image's file name, usually without the extension.
  std::map<std::string, std::string> image_of_label;
  for (const auto& im : images) image_of_label.emplace(im.name, im.name), image_of_label.emplace(fs::path(im.name).stem().string(), im.name);
  std::set<int> used;
  for (const auto& c : m.cameras)
    if (c.transform) used.insert(c.sensor_id);
  if (used.size() != 1)
    throw InputError({xml.string()}, fmt::format("the aligned cameras use {} sensors; pitlab models one camera per survey", used.size()));
  const MetashapeSensor& sensor = *std::find_if(m.sensors.begin(), m.sensors.end(), [&](const MetashapeSensor& s) { return s.id == *used.begin(); });
  BundleProblem b;
  b.camera = camera_of(sensor);
  std::vector<std::string> names;
  std::map<int, std::string> name_of_camera;
  for (const auto& c : m.cameras) {
    const auto it = image_of_label.find(c.label);
    if (it == image_of_label.end())
      throw InputError({xml.string(), 0, 0, fmt::format("camera {}", c.id)}, fmt::format("camera '{}' is not among the survey's images", c.label));
    name_of_camera[c.id] = it->second;
    if (!c.transform) continue;  // not aligned: unregistered
    b.poses.push_back(pose_of(c));
    names.push_back(it->second);
  }
  Reconstruction rec = reconstruction_of(b, names, images, positions_frame, xml);
  if (marks)
    for (const auto& mk : m.markers)
      for (const auto& [camera, xy] : mk.projections) {
        const auto it = name_of_camera.find(camera);
        if (it == name_of_camera.end())
          throw InputError({xml.string(), 0, 0, fmt::format("marker {}", mk.id)}, fmt::format("a projection names camera {}, which the chunk lacks", camera));
        marks->push_back({mk.label, it->second, pixel_of_metashape(xy)});
      }
  if (model_out) *model_out = std::move(m);
  return rec;
}

void apply_metashape_chunk_transform(Reconstruction& rec, const MetashapeModel& m, const Frame& to, const fs::path& xml) {
  const Location where{xml.string(), 0, 0, "chunk/transform"};
  if (!m.has_transform)
    throw InputError(where, "missing: the chunk is not georeferenced in Metashape (import without --to and georeference with the GCPs)");
  const double orth = (m.rotation * m.rotation.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (!(orth < 1e-6 && m.rotation.determinant() > 0 && std::isfinite(m.scale) && m.scale > 0 && m.translation.allFinite()))
    throw InputError(where, fmt::format("not a similarity (|R R^T - I| = {:.3g}, det R = {:.3g}, scale {})", orth, m.rotation.determinant(), m.scale));
  const std::string_view ref = trim(m.reference);
  const bool local = ref.starts_with("LOCAL_CS");
  if (ref.empty()) throw InputError({xml.string(), 0, 0, "chunk/reference"}, "missing: without its coordinate system the chunk's transform places nothing");
  // World (geocentric, or the local grid) -> `to`, rigid: rotation and the map of a point.
  std::optional<LocalEnu> enu;  // none: the world frame is `to` itself (ECEF, or the local grid)
  if (local) {
    if (to.kind() != FrameKind::Local)
      throw InputError({xml.string(), 0, 0, "chunk/reference"}, fmt::format("a local coordinate system (LOCAL_CS): --to must name it LOCAL(name), not {}", to.to_string()));
  } else if (to.kind() == FrameKind::LocalEnu) {
    enu.emplace(to.anchor());
  } else if (to.kind() != FrameKind::Ecef) {
    throw InputError({xml.string(), 0, 0, "chunk/reference"},
                     fmt::format("the chunk's transform gives geocentric coordinates; --to {} is not rigid with them (ENU(lat,lon,h) or ECEF; "
                                 "georeference into a map projection from the GCPs)", to.to_string()));
  }
  const Eigen::Matrix3d rotate = enu ? Eigen::Matrix3d(enu->ecef_from_enu_rotation().transpose()) : Eigen::Matrix3d::Identity();
  auto place = [&](const Eigen::Vector3d& x) { return enu ? enu->enu_from_ecef(x) : x; };
  for (Component& c : rec.components) {
    for (auto& pose : c.model.poses)
      if (pose) pose->centre = place(m.scale * (m.rotation * pose->centre) + m.translation), pose->world_from_cam = rotate * m.rotation * pose->world_from_cam;
    for (auto& p : c.model.points) p = place(m.scale * (m.rotation * p) + m.translation);
    c.model.georeferenced = true;
  }
  // The images' GNSS positions join the model's frame.
  if (!(rec.positions_frame == to)) {
    const bool any = std::any_of(rec.images.begin(), rec.images.end(), [](const ImageInput& im) { return im.position.has_value(); });
    if (any && !(rec.positions_frame.is_georeferenced() && to.is_georeferenced()))
      throw InputError(where, fmt::format("the images' positions are in {}, the poses would be in {}: no conversion between them",
                                          rec.positions_frame.to_string(), to.to_string()));
    if (any) {
      const FrameConverter convert(rec.positions_frame, to);
      for (auto& im : rec.images)
        if (im.position) im.position = convert(*im.position);
    }
    rec.positions_frame = to;
  }
}

std::vector<fs::path> write_reconstruction(const fs::path& dir, const Reconstruction& rec) {
  json j;
  j["schema"] = "pitlab.reconstruction";
  j["schema_version"] = 1;
  j["pitlab_version"] = std::string(kVersion) + " (" + kGitRevision + ")";
  const Component* main = rec.components.empty() ? nullptr : &rec.components.front();
  j["frame"] = main && main->model.georeferenced ? rec.positions_frame.to_string() : "unknown (arbitrary model frame and scale)";
  j["georeferenced"] = main && main->model.georeferenced;
  j["positions_frame"] = rec.positions_frame.to_string();
  if (rec.prior_sigma_m) j["prior_sigma_m"] = {rec.prior_sigma_m->x(), rec.prior_sigma_m->y(), rec.prior_sigma_m->z()};
  j["camera_input"] = camera_json(rec.camera);
  j["pose_convention"] = "world_from_cam rotation (rows) and centre_m: X_world = R X_cam + centre; camera axes x right, y down, z forward";
  j["pairs"] = {{"candidate", rec.candidate_pairs}, {"verified", rec.verified_pairs}};
  j["tracks"] = rec.tracks;
  j["times_s"] = {{"features", rec.times.features_s}, {"matching", rec.times.matching_s}, {"tracks", rec.times.tracks_s}, {"sfm", rec.times.sfm_s}};
  json comps = json::array();
  std::vector<int> component_of(rec.images.size(), -1);
  for (std::size_t k = 0; k < rec.components.size(); ++k) {
    const SfmResult& m = rec.components[k].model;
    json names = json::array();
    for (int i : rec.components[k].images) names.push_back(at(rec.images, i).name), component_of[static_cast<std::size_t>(i)] = static_cast<int>(k);
    comps.push_back({{"images", names}, {"registered", m.registered()}, {"points", m.points.size()}, {"observations", m.observations.size()},
                     {"reprojection_rmse_px", m.reprojection_rmse_px}, {"georeferenced", m.georeferenced},
                     {"bundle_adjustments", m.bundle_adjustments}, {"bundle_iterations", m.bundle_iterations}, {"camera", camera_json(m.camera)}});
  }
  j["components"] = comps;
  std::vector<std::vector<double>> rmse_of;
  std::vector<std::vector<int>> count_of;
  for (const auto& c : rec.components) rmse_of.push_back(c.model.image_rmse_px()), count_of.push_back(c.model.image_observations());
  json imgs = json::array();
  for (std::size_t i = 0; i < rec.images.size(); ++i) {
    json e = {{"name", rec.images[i].name}, {"path", rec.images[i].path.string()}, {"features", rec.features[i]}, {"component", component_of[i]}};
    if (rec.images[i].position) e["position_m"] = {rec.images[i].position->x(), rec.images[i].position->y(), rec.images[i].position->z()};
    if (component_of[i] >= 0) {
      const SfmResult& m = rec.components[static_cast<std::size_t>(component_of[i])].model;
      const Pose& p = *m.poses[i];
      json r = json::array();
      for (int row = 0; row < 3; ++row) r.push_back({p.world_from_cam(row, 0), p.world_from_cam(row, 1), p.world_from_cam(row, 2)});
      const double rmse = rmse_of[static_cast<std::size_t>(component_of[i])][i];
      e["centre_m"] = {p.centre.x(), p.centre.y(), p.centre.z()};
      e["world_from_cam"] = r;
      e["observations"] = count_of[static_cast<std::size_t>(component_of[i])][i];
      e["reprojection_rmse_px"] = std::isfinite(rmse) ? json(rmse) : json(nullptr);
    }
    imgs.push_back(e);
  }
  j["images"] = imgs;
  std::vector<fs::path> files{dir / "reconstruction.json"};
  write_text_atomically(files.back(), j.dump(1) + "\n");
  if (main) {
    PlyWriteOptions po;
    po.comments.push_back("pitlab sparse reconstruction, frame " + std::string(j["frame"]));
    const PointCloud cloud = sparse_cloud(rec, *main);
    write_ply(dir / "sparse.ply", cloud, po);
    write_colmap_text(dir / "colmap", rec, *main, &cloud);
    for (const char* f : {"sparse.ply", "colmap/cameras.txt", "colmap/images.txt", "colmap/points3D.txt"}) files.push_back(dir / f);
  }
  return files;
}

}  // namespace pitlab::estimators
