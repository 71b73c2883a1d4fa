// Scenes: a YAML description -> a ground-truth world (closed surface mesh in local ENU, exact
// volumes, targets, mask polygon) -> files (mesh PLY, truth.json, DSM GeoTIFF, mask, GCP truth).
//
// Scene YAML (unknown keys are errors):
//   name: pool
//   seed: 1
//   anchor: {lat_deg: 47.4979, lon_deg: 19.0402, h_m: 110.0}   # WGS84 origin of the ENU frame
//   pool: {...}            # the scene kind and its options: pool (pool.hpp), open_pit
//                          # (open_pit.hpp) or rock_face (rock_face.hpp); exactly one
//   targets: {...}         # targets.hpp
//   sun: {azimuth_deg: 135, elevation_deg: 50}   # or {utc: 2024-06-21T09:30:00Z} at the anchor
//   dsm_resolution_m: 0.1
//   texture_scale: 1.0     # rendered textures' noise scales x this (coarse GSDs)
//   low_texture: {materials: [berm, ground], contrast: 0.1}  # texture-poor surfaces (uniform sand, wet floors)
//   movers: [{from: [x, y], to: [x, y], speed_mps: 6, size_m: [9, 5, 4.5], phase_s: 0}]  # haul trucks
#pragma once

#include <Eigen/Core>

#include "pitlab/scenes/material.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "pitlab/core/config.hpp"
#include "pitlab/core/frame.hpp"
#include "pitlab/core/gcp.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/polygon.hpp"
#include "pitlab/scenes/open_pit.hpp"
#include "pitlab/scenes/pool.hpp"
#include "pitlab/scenes/rock_face.hpp"
#include "pitlab/scenes/targets.hpp"

namespace pitlab::scenes {

struct Sun {
  double azimuth_deg = 135.0;   // clockwise from north
  double elevation_deg = 50.0;  // above the horizon
};

// A change between survey epochs, on the open-pit floor (open_pit.hpp FloorFeature):
//   bench_cut   excavation: the faces of benches [first, last] cut back by depth_m over the outline
//               edges facing azimuth_from_deg..azimuth_to_deg (open_pit.hpp BenchCut)
//   cut         excavation: a frustum of depth_m with walls at wall_angle_deg, cut into the floor
//   spoil_heap  deposition: a frustum of height_m with sides at repose_angle_deg, on the floor
//   landslide   a block (a spoil-heap frustum present from the first epoch) that slides rigidly
//               by displacement_m (horizontal; seed 002 reports 3.3-4.0 m) in this epoch
// Footprints are rectangles (centre_m, size_m, rotation_deg), or for a cut `footprint: floor` with
// inset_m (deepening the whole floor by one bench).
struct EditSpec {
  std::string type;  // "bench_cut", "cut", "spoil_heap", "landslide"
  FloorFeature feature;  // all but bench_cut
  BenchCut bench_cut;    // bench_cut only
  Eigen::Vector2d displacement_m = Eigen::Vector2d::Zero();  // landslide only
  Location where;
};

struct EpochSpec {
  std::string name;
  std::vector<EditSpec> edits;
};

struct SceneSpec {
  std::string file;  // the YAML it came from, for messages and reports
  std::string name;
  std::uint64_t seed = 1;
  Geodetic anchor;
  std::string kind;  // "pool", "open_pit", "dump" or "rock_face"
  PoolOptions pool;
  OpenPitOptions open_pit;  // an open pit, or the pit a dump mirrors (open_pit.hpp parse_dump)
  RockFaceOptions rock_face;
  TargetOptions targets;
  std::vector<EpochSpec> epochs;  // later epochs, cumulative, in survey order (open pit only)
  Sun sun;
  std::string sun_utc;  // when the sun was given as a UTC time (sun.hpp) rather than angles
  double dsm_resolution_m = 0.1;  // default 0.1 m for a pool, 0.5 m for an open pit
  // Multiplies the scales of the rendered textures' noise (centimetre grain to metre blotches):
  // > 1 for renders whose pixels are much larger than the grain, which would otherwise alias
  // into noise and make POV-Ray's anti-aliasing sample every pixel at its limit.
  double texture_scale = 1.0;
  // Texture-poor surfaces: these materials' textures blended towards their mean colour, keeping
  // `contrast` of their variation (POV-Ray `average` texture_map), so matching finds little there.
  std::vector<Material> low_texture;
  double low_texture_contrast = 1.0;
  // Objects that move between images (haul trucks): each shuttles between `from` and `to` on the
  // ground at `speed_mps`, a box body of `size_m` (length along its track, width, height). They
  // are not part of the truth (the DSM, the mesh, the volumes): a survey that reconstructs them
  // carries them as error, as a real one does. Their position at time t is written into the
  // POV-Ray include as a function of PitlabTime (seconds since the flight's first image), which
  // the renderer declares per image.
  struct Mover {
    Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
    double speed_mps = 6.0;
    Eigen::Vector3d size_m{9.0, 5.0, 4.5};
    double phase_s = 0.0;  // where on its shuttle it starts
  };
  std::vector<Mover> movers;
  YAML::Node yaml;  // the file as read, echoed into truth.json
};

// Reads and validates a scene file; every problem is an InputError naming file:line:column.
SceneSpec load_scene(const std::filesystem::path& path);

// Which side of its reference plane a truth volume lies (truth.json "side"): a pool's water and a
// pit's void below it, a dump's or heap's material above it.
enum class VolumeSide { BelowPlane, AbovePlane };

// One exactly known volume and how it was obtained.
struct TruthVolume {
  std::string name;         // e.g. "pool_below_deck"
  double mesh_m3 = 0.0;     // from the mesh by the divergence theorem
  std::optional<double> closed_form_m3;  // from the shape's formula (an independent check), where one exists
  std::string definition;   // what the volume is, in words
  VolumeSide side = VolumeSide::BelowPlane;
};

// One survey epoch: its ground and the exact changes since the previous epoch. Epoch 0 is the
// scene itself (with any landslide blocks at their starting positions).
struct EpochTruth {
  std::string name;
  FramedMesh ground;
  double excavated_m3 = 0.0;  // sum of this epoch's cuts (closed form)
  double deposited_m3 = 0.0;  // sum of this epoch's spoil heaps (closed form)
  double net_m3 = 0.0;        // deposited - excavated; a landslide moves volume without changing it
  double net_from_mesh_m3 = 0.0;  // the same from the two solids' enclosed volumes
  struct Edit {
    std::string type, name;
    double volume_m3;
    Eigen::Vector2d displacement_m;
    Ring footprint;  // where it acts (for a landslide: its starting footprint)
  };
  std::vector<Edit> edits;
};

struct BuiltScene {
  SceneSpec spec;
  Frame frame;                      // ENU at the anchor
  FramedMesh ground;                // closed solid; its top is the surface
  Polygon extent;                   // the scene's area
  Polygon mask;                     // the volume mask (pool basin outline, pit crest = mine contour)
  std::vector<TruthVolume> volumes;
  GcpSet targets;                   // true target centres, sigma 0
  std::size_t triangles = 0;
  std::vector<EpochTruth> epochs;   // epochs[0] is `ground`'s epoch; empty for single-epoch scenes
  std::vector<Facet> facets;        // rock face: the planar facets and their joint sets
  HaulRamp ramp;                    // open pit with a ramp: its sections and plan footprint
};

BuiltScene build_scene(const SceneSpec& spec);

struct SceneFiles {
  std::filesystem::path mesh, truth, dsm, mask, extent, targets, pov_include, pov_preview;
};
// The map of the works a surveyor has: 1 where the epoch's true DSM equals the first's (within
// 1 mm) and no changed cell lies within margin_m (the edits' edges, where a DEM's interpolation
// smears the change), 0 elsewhere and where either DSM has no data; on the DSMs' common grid.
// The stable ground of a DoD's measured error (pitlab volume --stable).
Raster stable_map(const Raster& first, const Raster& later, double margin_m = 3.0);

// Writes mesh.ply, truth.json, dsm.tif, mask.geojson, extent.geojson (the scene's area, what the
// DSM covers), targets.csv, and the POV-Ray files scene.inc
// and preview.pov (povray.hpp) into `dir`, each atomically; later epochs go to
// dir/epochs/<name>/ (mesh.ply, dsm.tif, stable.tif: stable_map against the first, scene.inc).
SceneFiles write_scene(const BuiltScene& scene, const std::filesystem::path& dir);

// The truth.json document (schema "pitlab.scene_truth", version 1): frame, anchor, extent,
// volumes, targets in ENU, ECEF, WGS84 and UTM, and the scene config as read.
nlohmann::json truth_json(const BuiltScene& scene);

}  // namespace pitlab::scenes
