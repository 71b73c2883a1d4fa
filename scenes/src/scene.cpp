#include "pitlab/scenes/scene.hpp"

#include <CGAL/Polygon_mesh_processing/bbox.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <fmt/format.h>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/core/raster_io.hpp"
#include "pitlab/core/version.hpp"
#include "pitlab/scenes/povray.hpp"
#include "pitlab/scenes/sun.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Geodetic parse_anchor(const ConfigNode& n) {
  Geodetic g;
  g.lat_deg = n.require<double>("lat_deg", Range::closed(-90, 90));
  g.lon_deg = n.require<double>("lon_deg", Range::closed(-180, 180));
  g.h_m = n.require<double>("h_m", Range::closed(-500, 9000));
  n.finish();
  return g;
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Ring rectangle_footprint(const ConfigNode& n) {
  const auto c = n.list<double>("centre_m");
  const auto size = n.list<double>("size_m", Range::positive());
  if (c.size() != 2) throw n.error_at("centre_m", "centre_m must be [x, y]");
  if (size.size() != 2) throw n.error_at("size_m", "size_m must be [length, width]");
  const double rot = n.get("rotation_deg", 0.0, Range::closed(-360, 360)) * std::numbers::pi / 180;
  Ring r;
  for (const auto& [u, v] : {std::pair{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}) {
    const double x = u * size[0], y = v * size[1];
    r.emplace_back(c[0] + std::cos(rot) * x - std::sin(rot) * y, c[1] + std::sin(rot) * x + std::cos(rot) * y);
  }
  return r;
}

EditSpec parse_edit(const ConfigNode& n, const OpenPitOptions& pit) {
  EditSpec e;
  e.where = n.location();
  e.type = n.require<std::string>("type");
  e.feature.name = n.path() + " (" + e.type + ")";
  if (e.type == "bench_cut") {
    const auto benches = n.list<int>("benches", Range::closed(1, 100));
    if (benches.size() != 2 || benches[1] < benches[0])
      throw n.error_at("benches", "benches must be [first, last] with first <= last (1 = the lowest bench)");
    e.bench_cut.name = e.feature.name;
    e.bench_cut.first_bench = benches[0];
    e.bench_cut.last_bench = benches[1];
    e.bench_cut.depth_m = n.require<double>("depth_m", Range::positive());
    const double from = n.require<double>("azimuth_from_deg", Range::half_open(0, 360));
    const double to = n.require<double>("azimuth_to_deg", Range::half_open(0, 360));
    e.bench_cut.edges = edges_facing(pit.floor, from, to);
    if (std::none_of(e.bench_cut.edges.begin(), e.bench_cut.edges.end(), [](bool b) { return b; }))
      throw n.error_at("azimuth_from_deg", "no bench face faces that azimuth range");
    if (e.bench_cut.last_bench >= pit.benches)
      throw n.error_at("benches", fmt::format("the top bench ({}) cannot be cut back: its crest bounds the pit", pit.benches));
  } else if (e.type == "cut") {
    if (n.has("footprint")) {
      if (n.require<std::string>("footprint") != "floor")
        throw n.error_at("footprint", "footprint must be 'floor' (or give centre_m and size_m)");
      e.feature.footprint = offset_convex(pit.floor, -n.get("inset_m", 5.0, Range::positive()));
    } else {
      e.feature.footprint = rectangle_footprint(n);
    }
    e.feature.dz_m = -n.require<double>("depth_m", Range::positive());
    e.feature.side_angle_deg = n.get("wall_angle_deg", 65.0, Range{0.0, 89.0, true, false});
  } else if (e.type == "spoil_heap" || e.type == "landslide") {
    e.feature.footprint = rectangle_footprint(n);
    e.feature.dz_m = n.require<double>("height_m", Range::positive());
    e.feature.side_angle_deg = n.get("repose_angle_deg", e.type == "landslide" ? 38.0 : 35.0, Range{0.0, 89.0, true, false});
    if (e.type == "landslide") {
      const auto d = n.list<double>("displacement_m");
      if (d.size() != 2) throw n.error_at("displacement_m", "displacement_m must be [east, north] (a horizontal slide)");
      e.displacement_m = {d[0], d[1]};
    }
  } else {
    throw n.error_at("type", fmt::format("unknown edit type '{}' (expected bench_cut, cut, spoil_heap or landslide)", e.type));
  }
  n.finish();
  return e;
}

}  // namespace

SceneSpec load_scene(const fs::path& path) {
  const ConfigNode root = ConfigNode::load(path);
  SceneSpec s;
  s.file = path.string();
  s.yaml = root.yaml();
  s.name = root.require<std::string>("name");
  s.seed = root.get<std::uint64_t>("seed", 1);
  s.anchor = parse_anchor(root.require_child("anchor"));
  const bool has_pool = root.has("pool"), has_pit = root.has("open_pit"), has_face = root.has("rock_face"), has_dump = root.has("dump");
  if (int(has_pool) + int(has_pit) + int(has_face) + int(has_dump) > 1)
    throw root.error("a scene has one kind: pool, open_pit, dump or rock_face");
  s.dsm_resolution_m = root.get("dsm_resolution_m", has_pit ? 0.5 : has_dump ? 0.25 : 0.1, Range::closed(0.005, 100.0));
  s.texture_scale = root.get("texture_scale", 1.0, Range::closed(0.1, 100.0));
  if (auto lt = root.child("low_texture")) {
    static const std::vector<std::pair<std::string, Material>> names{
        {"ground", Material::Ground}, {"deck", Material::Deck},   {"pool_tile", Material::PoolTile}, {"bench_face", Material::BenchFace},
        {"berm", Material::Berm},     {"spoil", Material::Spoil}, {"road", Material::Road},          {"lawn", Material::Lawn}};
    for (const auto& m : lt->list<std::string>("materials")) {
      const auto it = std::find_if(names.begin(), names.end(), [&](const auto& n) { return n.first == m; });
      if (it == names.end())
        throw lt->error_at("materials", "unknown material '" + m + "' (ground, deck, pool_tile, bench_face, berm, spoil, road, lawn)");
      s.low_texture.push_back(it->second);
    }
    s.low_texture_contrast = lt->get("contrast", 0.1, Range::closed(0.0, 1.0));
    lt->finish();
  }
  if (root.has("movers")) {
    for (const ConfigNode& m : root.children("movers")) {
      SceneSpec::Mover v;
      const auto from = m.list<double>("from"), to = m.list<double>("to");
      if (from.size() != 2) throw m.error_at("from", "expected [x, y] in metres (ENU)");
      if (to.size() != 2) throw m.error_at("to", "expected [x, y] in metres (ENU)");
      v.from = {from[0], from[1]}, v.to = {to[0], to[1]};
      if ((v.to - v.from).norm() < 1.0) throw m.error_at("to", "a mover's track must be at least 1 m long");
      v.speed_mps = m.get("speed_mps", v.speed_mps, Range::closed(0.0, 50.0));
      if (m.has("size_m")) {
        const auto sz = m.list<double>("size_m");
        if (sz.size() != 3 || *std::min_element(sz.begin(), sz.end()) <= 0) throw m.error_at("size_m", "expected [length, width, height] > 0");
        v.size_m = {sz[0], sz[1], sz[2]};
      }
      v.phase_s = m.get("phase_s", 0.0, Range::closed(0.0, 1e6));
      m.finish();
      s.movers.push_back(v);
    }
  }
  if (auto sun = root.child("sun")) {
    if (sun->has("utc")) {
      if (sun->has("azimuth_deg") || sun->has("elevation_deg"))
        throw sun->error_at("utc", "give either utc or azimuth_deg/elevation_deg, not both");
      UtcTime t;
      try {
        t = parse_utc(sun->require<std::string>("utc"));
      } catch (const std::invalid_argument& e) {
        throw sun->error_at("utc", e.what());
      }
      const SunHorizontal p = sun_position(t, s.anchor.lat_deg, s.anchor.lon_deg);
      if (p.elevation_deg < 1.0)
        throw sun->error_at("utc", fmt::format("the sun is {:.1f} degrees above the horizon then: the scene would be dark",
                                               p.elevation_deg));
      s.sun = {p.azimuth_deg, p.elevation_deg};
      s.sun_utc = sun->require<std::string>("utc");
    } else {
      s.sun.azimuth_deg = sun->get("azimuth_deg", s.sun.azimuth_deg, Range::half_open(0, 360));
      s.sun.elevation_deg = sun->get("elevation_deg", s.sun.elevation_deg, Range::closed(1, 90));
    }
    sun->finish();
  }
  if (auto pool = root.child("pool")) {
    s.kind = "pool";
    s.pool = parse_pool(*pool);
  } else if (auto pit = root.child("open_pit")) {
    s.kind = "open_pit";
    s.open_pit = parse_open_pit(*pit);
  } else if (auto dump = root.child("dump")) {
    s.kind = "dump";
    s.open_pit = parse_dump(*dump);
  } else if (auto face = root.child("rock_face")) {
    s.kind = "rock_face";
    s.rock_face = parse_rock_face(*face);
  } else {
    throw root.error("scene has no kind: add a 'pool', 'open_pit', 'dump' or 'rock_face' section");
  }
  {
    // Refuse DSMs that would not fit in memory before any work is done.
    // The same extents build_scene uses; a rock face's is known only after building, so its size
    // bounds it (whatever the facing azimuth).
    const auto& f = s.rock_face;
    const double face_size = f.length_m + f.floor_depth_m + f.top_depth_m + f.height_m;
    Eigen::Vector2d size(face_size, face_size);
    if (!has_face) {
      const Bounds2 b = bounds_of((has_pit || has_dump ? open_pit_extent(s.open_pit, Frame()) : pool_deck_outline(s.pool, Frame())).outer);
      size = b.max - b.min;
    }
    const double w = size.x(), h = size.y();
    const double cells = std::ceil(w / s.dsm_resolution_m) * std::ceil(h / s.dsm_resolution_m);
    if (cells > 1e8)
      throw root.error_at("dsm_resolution_m", fmt::format("a {} m DSM of this extent would have {:.0f} cells (more than 1e8, "
                                                          "{:.1f} GB); choose a coarser resolution",
                                                          s.dsm_resolution_m, cells, cells * 8 / 1e9));
  }
  if (root.has("epochs")) {
    if (s.kind != "open_pit") throw root.error_at("epochs", "later epochs are defined for open_pit scenes only");
    for (const ConfigNode& en : root.children("epochs")) {
      EpochSpec e;
      e.name = en.require<std::string>("name");
      for (const ConfigNode& ed : en.children("edits")) e.edits.push_back(parse_edit(ed, s.open_pit));
      en.finish();
      s.epochs.push_back(std::move(e));
    }
  }
  if (auto t = root.child("targets")) s.targets = parse_targets(*t);
  else s.targets.where = root.location();
  root.finish();
  return s;
}

namespace {

void build_pool(BuiltScene& b, TargetSite& site) {
  const PoolOptions& p = b.spec.pool;
  b.ground = {b.frame, make_pool_solid(p)};
  b.extent = pool_deck_outline(p, b.frame);
  b.mask = pool_basin_outline(p, b.frame);

  // The solid spans the deck extent from the deck plane z = 0 down to its base; the basin is
  // what the box lacks.
  // The footprint from the layout (a turned pool's bounding box is larger than it).
  const auto bbox = CGAL::Polygon_mesh_processing::bbox(b.ground.mesh);
  const double box = (p.length_m + 2 * (p.deck_width_m + p.surround_m)) * (p.width_m + 2 * (p.deck_width_m + p.surround_m)) * (0.0 - bbox.zmin());
  b.volumes.push_back({"pool_below_deck", box - enclosed_volume(b.ground.mesh), pool_volume_closed_form(p),
                       "water volume of the empty basin up to the deck plane (z = 0), inside the basin outline (mask)"});

  site.allowed = {b.extent};
  site.allowed[0].holes.push_back(b.mask.outer);  // no targets in the basin
  // Perimeter layouts run along the middle of the deck; a centre target would sit on the basin
  // floor, which place_targets rejects as off the allowed area.
  const double ex = p.length_m / 2 + p.deck_width_m / 2, ey = p.width_m / 2 + p.deck_width_m / 2;
  site.perimeter = {pool_to_enu(p, {-ex, -ey}), pool_to_enu(p, {ex, -ey}), pool_to_enu(p, {ex, ey}), pool_to_enu(p, {-ex, ey})};
  site.centre = {0.0, 0.0};
}

// The target site of a pit, or of the dump that mirrors one: the natural ground outside the crest
// (a dump's toe) and the floor (its plateau) allowed, the perimeter ring half the ground apron
// outside the crest, the centre at the floor's.
void pit_target_site(const BuiltScene& b, TargetSite& site) {
  const OpenPitOptions& o = b.spec.open_pit;
  Polygon outside = b.extent;
  outside.holes.push_back(b.mask.outer);
  Polygon floor;
  floor.frame = b.frame;
  floor.outer = o.floor;
  site.allowed = {outside, floor};
  site.perimeter = offset_convex(o.floor, bench_levels(o).back().offset_top_m + o.ground.apron_m / 2);
  for (const auto& p : o.floor) site.centre += p / static_cast<double>(o.floor.size());
}

void build_open_pit(BuiltScene& b, TargetSite& site) {
  const OpenPitOptions& o = b.spec.open_pit;
  b.ground = {b.frame, make_open_pit_solid(o, b.spec.seed)};
  b.extent = open_pit_extent(o, b.frame);
  b.mask = open_pit_crest(o, b.frame);
  const bool ramp = o.ramp.enabled;
  std::optional<double> closed;
  if (!ramp) closed = open_pit_volume_closed_form(o);
  b.volumes.push_back({"pit_below_crest", volume_below_plane(b.ground.mesh, b.mask.outer, 0.0), closed,
                       std::string("volume of the pit below the crest plane z = 0, inside the crest outline (mask)") +
                           (ramp ? ", haul ramp included (mesh only)" : "")});
  for (int k = 1; k <= o.benches; ++k)
    b.volumes.push_back({fmt::format("bench_{}", k), enclosed_volume(open_pit_bench_slice(o, k)),
                         bench_volume_closed_form(o, k),
                         fmt::format("pit volume between the bottom and top of bench {}'s face (bench 1 is the lowest){}", k,
                                     ramp ? ", of the benches as designed, before the ramp is cut" : "")});
  if (ramp) {
    OpenPitOptions bare = o;
    bare.ramp.enabled = false;
    b.volumes.push_back({"haul_ramp_cut", enclosed_volume(make_open_pit_solid(bare, b.spec.seed)) - enclosed_volume(b.ground.mesh),
                         std::nullopt,
                         "rock and ground removed by cutting the haul ramp (inside and outside the crest), from the solids "
                         "with and without it (mesh only)"});
    b.ramp = plan_haul_ramp(o, o.ramp);
    for (const Ring& q : b.ramp.footprint) site.forbidden.push_back(q);
  }
  // Targets on natural ground outside the crest, or on the pit floor; never on faces or berms.
  pit_target_site(b, site);
}

void build_dump(BuiltScene& b, TargetSite& site) {
  const OpenPitOptions& o = b.spec.open_pit;
  b.ground = {b.frame, make_dump_solid(o, b.spec.seed)};
  b.extent = open_pit_extent(o, b.frame);
  b.mask = open_pit_crest(o, b.frame);  // the toe
  b.volumes.push_back({"dump_above_toe", volume_above_plane(b.ground.mesh, b.mask.outer, 0.0), open_pit_volume_closed_form(o),
                       "volume of the dump above its toe plane z = 0, inside the toe outline (mask)", VolumeSide::AbovePlane});
  // Targets on the ground around the dump, on its plateau and, unlike a pit's, on its berms (a
  // lift's berm is as wide as a road); never on the faces.
  pit_target_site(b, site);
  const auto levels = bench_levels(o);
  for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
    Polygon berm;
    berm.frame = b.frame;
    berm.outer = offset_convex(o.floor, levels[k].offset_top_m + o.berm_width_m);
    berm.holes.push_back(offset_convex(o.floor, levels[k].offset_top_m));
    site.allowed.push_back(berm);
  }
}

// The floor features present in epoch e (0 = the scene itself), each tagged with its edit.
std::vector<std::pair<FloorFeature, const EditSpec*>> features_at(const SceneSpec& spec, std::size_t e) {
  std::vector<std::pair<FloorFeature, const EditSpec*>> out;
  for (std::size_t j = 0; j < spec.epochs.size(); ++j)
    for (const EditSpec& ed : spec.epochs[j].edits) {
      const bool happened = j + 1 <= e;
      if (ed.type == "bench_cut" || (ed.type != "landslide" && !happened)) continue;
      FloorFeature f = ed.feature;
      if (ed.type == "landslide" && happened)
        for (auto& p : f.footprint) p += ed.displacement_m;
      out.emplace_back(std::move(f), &ed);
    }
  return out;
}

// The bench cuts made up to and including epoch e, in order.
std::vector<std::pair<BenchCut, const EditSpec*>> cuts_at(const SceneSpec& spec, std::size_t e) {
  std::vector<std::pair<BenchCut, const EditSpec*>> out;
  for (std::size_t j = 0; j < spec.epochs.size() && j + 1 <= e; ++j)
    for (const EditSpec& ed : spec.epochs[j].edits)
      if (ed.type == "bench_cut") out.emplace_back(ed.bench_cut, &ed);
  return out;
}

InputError edit_error(const EditSpec& ed, const std::string& message) {
  return InputError(ed.where, message);  // where = the edit's node: "file:line:col: key 'epochs[i].edits[j]'"
}

void build_epochs(BuiltScene& b) {
  const SceneSpec& spec = b.spec;
  const OpenPitOptions& o = spec.open_pit;
  constexpr double kFloorMargin_m = 1.0, kGap_m = 0.5;
  std::vector<Mesh> solids;
  for (std::size_t e = 0; e <= spec.epochs.size(); ++e) {
    const auto active = features_at(spec, e);
    std::vector<FloorFeature> features;
    for (std::size_t i = 0; i < active.size(); ++i) {
      const auto& [f, ed] = active[i];
      if (const std::string p = feature_problem(f, o, kFloorMargin_m); !p.empty())
        throw edit_error(*ed, fmt::format("{}{}", e > 0 && ed->type == "landslide" ? "after sliding, " : "", p));
      for (std::size_t j = 0; j < i; ++j)
        if (!convex_apart(f.footprint, active[j].first.footprint, kGap_m))
          throw edit_error(*ed, fmt::format("overlaps {} in epoch {} (features must be {} m apart)", active[j].first.name,
                                            e, kGap_m));
      features.push_back(f);
    }
    std::vector<BenchCut> cuts;
    for (const auto& [c, ed] : cuts_at(spec, e)) {
      cuts.push_back(c);
      if (const std::string p = bench_cut_problem(o, cuts); !p.empty()) throw edit_error(*ed, p);
      if (o.ramp.enabled)
        if (const std::string p = ramp_bench_cut_problem(o, b.ramp, {c}); !p.empty()) throw edit_error(*ed, p);
    }
    solids.push_back(make_open_pit_solid(o, spec.seed, features, cuts));
    if (const std::string p = solid_problem(solids.back()); !p.empty())
      throw Error(fmt::format("{}: epoch {} mesh is not a valid solid: {}", spec.file, e, p));
  }
  b.ground.mesh = solids[0];
  for (std::size_t e = 0; e < solids.size(); ++e) {
    EpochTruth t;
    t.name = e == 0 ? "epoch_0" : spec.epochs[e - 1].name;
    t.ground = {b.frame, solids[e]};
    if (e > 0) {
      std::vector<BenchCut> before;
      for (const auto& [c, ed] : cuts_at(spec, e - 1)) before.push_back(c);
      for (const EditSpec& ed : spec.epochs[e - 1].edits) {
        double v = 0.0;
        if (ed.type == "bench_cut") {
          v = bench_cut_volume_closed_form(o, before, ed.bench_cut);
          before.push_back(ed.bench_cut);
          t.excavated_m3 += v;
          t.edits.push_back({ed.type, ed.feature.name, v, Eigen::Vector2d::Zero(), {}});
          continue;
        }
        v = feature_volume_closed_form(ed.feature);
        if (ed.type == "cut") t.excavated_m3 += v;
        if (ed.type == "spoil_heap") t.deposited_m3 += v;
        t.edits.push_back({ed.type, ed.feature.name, v, ed.displacement_m, ed.feature.footprint});
      }
      t.net_m3 = t.deposited_m3 - t.excavated_m3;
      t.net_from_mesh_m3 = enclosed_volume(solids[e]) - enclosed_volume(solids[e - 1]);
    }
    b.epochs.push_back(std::move(t));
  }
}

// Targets stay put across epochs: none may sit on a feature in any epoch.
void check_targets_clear_of_edits(const BuiltScene& b) {
  const double radius = b.spec.targets.size_m / 2;
  for (std::size_t e = 0; e <= b.spec.epochs.size(); ++e)
    for (const auto& [f, ed] : features_at(b.spec, e))
      for (const auto& g : b.targets.points)
        if (distance_to_convex(f.footprint, g.position.head<2>()) < radius)
          throw edit_error(*ed, fmt::format("target {} at ({:.1f}, {:.1f}) lies on this {} in epoch {}; move the edit or "
                                            "the targets",
                                            g.id, g.position.x(), g.position.y(), ed->type, e));
}

void build_rock_face(BuiltScene& b, TargetSite& site) {
  RockFace rf = make_rock_face(b.spec.rock_face, b.spec.seed);
  b.ground = {b.frame, std::move(rf.solid)};
  b.extent = rf.extent;
  b.extent.frame = b.frame;
  b.mask = b.extent;
  b.facets = std::move(rf.facets);
  rf.floor_area.frame = rf.top_area.frame = b.frame;
  site.allowed = {rf.floor_area, rf.top_area};
  site.perimeter = rf.floor_area.outer;
  site.centre = Eigen::Vector2d::Zero();
  for (const auto& p : rf.floor_area.outer) site.centre += p / 4.0;
}

}  // namespace

BuiltScene build_scene(const SceneSpec& spec) {
  BuiltScene b;
  b.spec = spec;
  b.frame = Frame::enu(spec.anchor);
  TargetSite site;
  if (spec.kind == "pool") build_pool(b, site);
  else if (spec.kind == "open_pit") build_open_pit(b, site);
  else if (spec.kind == "dump") build_dump(b, site);
  else build_rock_face(b, site);
  if (const std::string problem = solid_problem(b.ground.mesh); !problem.empty())
    throw Error(fmt::format("{}: {} mesh is not a valid solid: {}", spec.file, spec.kind, problem));
  if (!spec.epochs.empty()) build_epochs(b);  // b.ground becomes epoch 0 (landslide blocks in place)
  b.triangles = b.ground.mesh.number_of_faces();
  const SurfaceSampler surface(b.ground.mesh);
  b.targets = place_targets(spec.targets, site, surface, b.frame, spec.seed, spec.targets.where);
  if (!spec.epochs.empty()) check_targets_clear_of_edits(b);
  return b;
}

json truth_json(const BuiltScene& b) {
  json j;
  j["schema"] = "pitlab.scene_truth";
  j["schema_version"] = 1;
  j["pitlab_version"] = std::string(kVersion) + " (" + kGitRevision + ")";
  j["scene"] = b.spec.name;
  j["kind"] = b.spec.kind;
  j["seed"] = b.spec.seed;
  j["frame"] = b.frame.to_string();
  const Frame utm = Frame::utm_for(b.spec.anchor);
  j["utm_frame"] = utm.to_string();
  j["anchor"] = {{"lat_deg", b.spec.anchor.lat_deg}, {"lon_deg", b.spec.anchor.lon_deg}, {"h_m", b.spec.anchor.h_m},
                 {"ecef_m", vec(ecef_from_geodetic(b.spec.anchor))}};
  json extent = json::array();
  for (const auto& v : b.extent.outer) extent.push_back({v.x(), v.y()});
  j["extent_enu_m"] = extent;
  j["mesh"] = {{"file", "mesh.ply"}, {"triangles", b.triangles}, {"closed", true}};
  json vols = json::array();
  for (const auto& v : b.volumes) {
    json jv = {{"name", v.name}, {"volume_m3", v.mesh_m3}, {"closed_form_m3", nullptr}, {"definition", v.definition},
               {"side", v.side == VolumeSide::AbovePlane ? "above" : "below"}};
    if (v.closed_form_m3) {
      jv["closed_form_m3"] = *v.closed_form_m3;
      jv["relative_difference"] = (v.mesh_m3 - *v.closed_form_m3) / *v.closed_form_m3;
    }
    vols.push_back(jv);
  }
  j["volumes"] = vols;
  const LocalEnu enu(b.spec.anchor);
  const FrameConverter to_utm(b.frame, utm);
  json targets = json::array();
  for (const auto& g : b.targets.points) {
    const Geodetic geo = enu.geodetic_from_enu(g.position);
    targets.push_back({{"id", g.id},
                       {"role", to_string(g.role)},
                       {"size_m", b.spec.targets.size_m},
                       {"enu_m", vec(g.position)},
                       {"ecef_m", vec(enu.ecef_from_enu(g.position))},
                       {"wgs84", {{"lat_deg", geo.lat_deg}, {"lon_deg", geo.lon_deg}, {"h_m", geo.h_m}}},
                       {"utm_m", vec(to_utm(g.position))}});
  }
  j["targets"] = targets;
  json epochs = json::array();
  const double bare_pit = b.volumes.empty() ? 0.0 : b.volumes[0].mesh_m3;
  double change_from_bare = 0.0;
  for (std::size_t e = 0; e < b.epochs.size(); ++e) {
    const EpochTruth& t = b.epochs[e];
    if (e == 0)
      for (const auto& ep : b.spec.epochs)
        for (const auto& ed : ep.edits)
          if (ed.type == "landslide") change_from_bare += feature_volume_closed_form(ed.feature);
    change_from_bare += t.net_m3;
    json edits = json::array();
    for (const auto& ed : t.edits) {
      json fp = json::array();
      for (const auto& p : ed.footprint) fp.push_back({p.x(), p.y()});
      edits.push_back({{"type", ed.type}, {"name", ed.name}, {"volume_m3", ed.volume_m3},
                       {"displacement_enu_m", {ed.displacement_m.x(), ed.displacement_m.y(), 0.0}},
                       {"footprint_enu_m", fp}});
    }
    epochs.push_back({{"name", t.name},
                      {"mesh", e == 0 ? "mesh.ply" : "epochs/" + t.name + "/mesh.ply"},
                      {"dsm", e == 0 ? "dsm.tif" : "epochs/" + t.name + "/dsm.tif"},
                      {"excavated_m3", t.excavated_m3},
                      {"deposited_m3", t.deposited_m3},
                      {"net_change_m3", t.net_m3},
                      {"net_change_from_mesh_m3", t.net_from_mesh_m3},
                      {"pit_below_crest_m3", bare_pit - change_from_bare},
                      {"edits", edits}});
  }
  if (!epochs.empty()) j["epochs"] = epochs;
  if (b.spec.kind == "open_pit" && b.spec.open_pit.ramp.enabled) {
    const HaulRampOptions& r = b.spec.open_pit.ramp;
    json centreline = json::array();
    for (const RampSection& x : b.ramp.sections)
      if (x.on_road) centreline.push_back(vec(x.centreline));
    j["haul_ramp"] = {{"width_m", r.width_m},
                      {"grade_percent", r.grade_percent},
                      {"start_azimuth_deg", r.start_azimuth_deg},
                      {"descent", r.clockwise ? "clockwise" : "counterclockwise"},
                      {"wall_angle_deg", r.wall_angle_deg},
                      {"length_m", b.ramp.length_m},
                      {"centreline_enu_m", centreline},
                      {"centreline_note", "road centre from crest (z = 0) to floor; the mesh surface passes through "
                                          "each point exactly"}};
  }
  if (!b.facets.empty()) {
    json sets = json::array(), facets = json::array();
    for (const auto& s : b.spec.rock_face.joint_sets)
      sets.push_back({{"dip_direction_deg", s.dip_direction_deg}, {"dip_deg", s.dip_deg},
                      {"strike_deg", std::fmod(s.dip_direction_deg + 270.0, 360.0)}});
    for (const auto& f : b.facets) {
      const JointSet o = orientation_of(f.normal);
      facets.push_back({{"id", f.id}, {"joint_set", f.joint_set}, {"dip_direction_deg", o.dip_direction_deg},
                        {"dip_deg", o.dip_deg}, {"normal_enu", vec(f.normal)}, {"point_enu_m", vec(f.point)},
                        {"area_m2", f.area_m2}});
    }
    j["joint_sets"] = sets;
    j["facets"] = facets;
    j["facet_labels"] = "mesh face property f:facet (not in mesh.ply): facet id, -1 on creases";
  }
  j["sun"] = {{"azimuth_deg", b.spec.sun.azimuth_deg}, {"elevation_deg", b.spec.sun.elevation_deg}};
  if (!b.spec.sun_utc.empty()) j["sun"]["utc"] = b.spec.sun_utc;
  j["config"] = yaml_to_json(b.spec.yaml);
  return j;
}

Raster stable_map(const Raster& first, const Raster& later, double margin_m) {
  if (first.width != later.width || first.height != later.height) throw InputError({}, "stable_map: the DSMs are not on one grid");
  const int w = first.width, h = first.height;
  const int m = static_cast<int>(std::ceil(margin_m / std::abs(first.transform.cell_width)));
  // Changed cells, then dilated by m cells in x and then in y (a square window, separable).
  std::vector<char> changed(first.values.size()), rows(first.values.size(), 0);
  for (std::size_t i = 0; i < changed.size(); ++i) changed[i] = !(std::abs(later.values[i] - first.values[i]) < 0.001);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (changed[static_cast<std::size_t>(r) * w + c])
        for (int d = std::max(0, c - m); d <= std::min(w - 1, c + m); ++d) rows[static_cast<std::size_t>(r) * w + d] = 1;
  Raster out = Raster::filled(w, h, first.transform, first.frame, 1.0);
  for (int c = 0; c < w; ++c)
    for (int r = 0; r < h; ++r)
      if (rows[static_cast<std::size_t>(r) * w + c])
        for (int d = std::max(0, r - m); d <= std::min(h - 1, r + m); ++d) out.at(c, d) = 0.0;
  return out;
}

SceneFiles write_scene(const BuiltScene& b, const fs::path& dir) {
  const PovFiles pov = write_povray(b, dir);
  SceneFiles f{dir / "mesh.ply", dir / "truth.json", dir / "dsm.tif", dir / "mask.geojson", dir / "extent.geojson", dir / "targets.csv",
               pov.include, pov.preview};
  write_mesh_ply(f.mesh, b.ground);
  const SurfaceSampler surface(b.ground.mesh);
  const double res = b.spec.dsm_resolution_m;
  const auto [lo, hi] = bounds_of(b.extent.outer);
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / res));
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / res));
  const Raster first = surface.dsm({lo.x(), hi.y(), res, -res}, w, h, b.frame);
  write_geotiff(f.dsm, first);
  write_polygon_geojson(f.mask, b.mask);
  write_polygon_geojson(f.extent, b.extent);
  write_gcp_csv(f.targets, b.targets);
  for (std::size_t e = 1; e < b.epochs.size(); ++e) {
    const fs::path d = dir / "epochs" / b.epochs[e].name;
    write_mesh_ply(d / "mesh.ply", b.epochs[e].ground);
    const Raster later = SurfaceSampler(b.epochs[e].ground.mesh).dsm({lo.x(), hi.y(), res, -res}, w, h, b.frame);
    write_geotiff(d / "dsm.tif", later);
    write_geotiff(d / "stable.tif", stable_map(first, later));
    write_text_atomically(d / "scene.inc", povray_scene(b, b.epochs[e].ground.mesh));
    write_text_atomically(d / "preview.pov", povray_preview(b));
  }
  write_text_atomically(f.truth, truth_json(b).dump(2) + "\n");
  return f;
}

}  // namespace pitlab::scenes
