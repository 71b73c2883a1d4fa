#include "pitlab/scenes/haul_ramp.hpp"

#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

#include "mesh_builder.hpp"
#include "pitlab/scenes/open_pit.hpp"

namespace pitlab::scenes {
namespace PMP = CGAL::Polygon_mesh_processing;
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kStep_m = 2.0;  // centreline sampling: the road surface is exact at each section

std::size_t wrap(long i, std::size_t n) { return static_cast<std::size_t>(((i % long(n)) + long(n)) % long(n)); }

// Ring parameter s split into the edge it lies on and the fraction along it.
std::pair<std::size_t, double> split(const Ring& r, double s) {
  const double f = std::floor(s);
  return {wrap(static_cast<long>(f), r.size()), s - f};
}

Eigen::Vector2d radial(const Ring& r, double s) {
  const auto [i, t] = split(r, s);
  return ((1 - t) * mitre_direction(r, i) + t * mitre_direction(r, (i + 1) % r.size())).normalized();
}

// Bench geometry the ramp depends on.
struct Stair {
  double zf, h, berm, pitch;  // floor height, bench height, berm width, horizontal pitch P
  double d_line(double z) const { return pitch * (z - zf) / h; }
};

Stair stair_of(const OpenPitOptions& o) {
  const double run = o.bench_height_m / std::tan(o.face_angle_deg * kPi / 180);
  return {-o.benches * o.bench_height_m, o.bench_height_m, o.berm_width_m, run + o.berm_width_m};
}

// A cross-section at ring parameter s whose offsets are those of road level z_ref and whose
// bottom is at z_bottom (equal on the road; higher on the leaning end walls).
RampSection section(const OpenPitOptions& o, const HaulRampOptions& r, const Stair& st, double lid, double s, double z_ref,
                    double z_bottom, bool on_road) {
  RampSection x;
  x.s = s;
  x.road_z_m = z_bottom;
  x.on_road = on_road;
  const double line = st.d_line(z_ref);
  x.d_outer_m = line - st.berm / 2 + r.width_m;
  // Any offset below the stair's lowest possible edge at z_ref (d_line - berm) is in air above
  // the benches; 1 m more keeps the inner side clear of the face it overhangs. Near the floor the
  // inner side stays 0.5 m inside the floor outline: in air, clear of floor features (1 m inside),
  // and not on the outline itself, where coincident edges would make rounding degenerate.
  x.d_inner_m = std::max(-0.5, line - st.berm - 1.0);
  x.d_top_m = x.d_outer_m + (lid - z_bottom) / std::tan(r.wall_angle_deg * kPi / 180);
  x.d_centre_m = (line + x.d_outer_m) / 2;
  const Eigen::Vector2d c = ring_point(o.floor, s, x.d_centre_m);
  x.centreline = {c.x(), c.y(), z_bottom};
  return x;
}

// Marches along the ring from parameter s in direction dir (+1 counter-clockwise), in steps of at
// most kStep_m that stop at every outline vertex. z_at(dist) gives {bottom height, offset level}
// after a horizontal centreline distance dist; the march ends at bottom height z_end exactly (the
// last step found by bisection). Adds the parameter travelled; sets the centreline length.
template <class ZAt>
std::vector<RampSection> march(const OpenPitOptions& o, const HaulRampOptions& r, const Stair& st, double lid, double s,
                               int dir, ZAt z_at, double z_end, bool road, double& travelled, double& length) {
  const Ring& f = o.floor;
  const std::size_t n = f.size();
  auto make = [&](double s1, double dist) {
    const auto [zb, zr] = z_at(dist);
    return section(o, r, st, lid, s1, zr, zb, road);
  };
  std::vector<RampSection> out{make(s, 0.0)};
  length = 0.0;
  const bool rising = z_end > out[0].road_z_m;
  auto beyond = [&](double z) { return rising ? z >= z_end : z <= z_end; };
  for (bool done = false; !done;) {
    const RampSection cur = out.back();
    const double next_vertex = dir > 0 ? std::floor(s) + 1 : std::ceil(s) - 1;
    const std::size_t i = split(f, dir > 0 ? s : next_vertex).first, j = (i + 1) % n;
    const double dc = cur.d_centre_m;
    const double edge_len = ((f[j] + dc * mitre_direction(f, j)) - (f[i] + dc * mitre_direction(f, i))).norm();
    const double ds_max = std::abs(next_vertex - s);
    double step = std::min(ds_max, kStep_m / edge_len), dist = 0.0;
    // The centreline moves inwards as it falls, so distance and height depend on each other: a
    // few fixed-point iterations of height(distance(height)).
    auto advance = [&](double ds) {
      const double s1 = ds == ds_max ? next_vertex : s + dir * ds;
      double d = ds * edge_len;
      RampSection x;
      for (int k = 0; k < 5; ++k) {
        x = make(s1, length + d);
        d = (x.centreline.head<2>() - cur.centreline.head<2>()).norm();
      }
      dist = d;
      return x;
    };
    RampSection x = advance(step);
    if (beyond(x.road_z_m)) {
      double lo = 0.0, hi = step;
      for (int k = 0; k < 60; ++k) {
        const double mid = (lo + hi) / 2;
        (beyond(advance(mid).road_z_m) ? hi : lo) = mid;
      }
      step = hi;
      x = advance(step);
      x.road_z_m = x.centreline.z() = z_end;
      done = true;
    }
    travelled += step;
    length += dist;
    s = x.s;
    out.push_back(x);
    if (travelled > static_cast<double>(n))
      throw std::invalid_argument("the ramp would wind more than once round the pit; raise grade_percent or use fewer benches");
  }
  return out;
}

}  // namespace

Eigen::Vector2d ring_point(const Ring& floor, double s, double d) {
  const auto [i, t] = split(floor, s);
  const std::size_t j = (i + 1) % floor.size();
  return (1 - t) * (floor[i] + d * mitre_direction(floor, i)) + t * (floor[j] + d * mitre_direction(floor, j));
}

HaulRampOptions parse_haul_ramp(const ConfigNode& n, const OpenPitOptions& pit) {
  HaulRampOptions r;
  r.enabled = true;
  r.width_m = n.get("width_m", r.width_m, Range::positive());
  r.grade_percent = n.get("grade_percent", r.grade_percent, Range{0.0, 25.0, true, false});
  r.start_azimuth_deg = n.get("start_azimuth_deg", r.start_azimuth_deg, Range::half_open(0, 360));
  const std::string turn = n.get<std::string>("descent", "clockwise");
  if (turn != "clockwise" && turn != "counterclockwise")
    throw n.error_at("descent", fmt::format("descent must be clockwise or counterclockwise, not '{}'", turn));
  r.clockwise = turn == "clockwise";
  r.wall_angle_deg = n.get("wall_angle_deg", r.wall_angle_deg, Range{0.0, 89.0, true, false});
  if (r.wall_angle_deg <= pit.face_angle_deg)
    throw n.error_at("wall_angle_deg", fmt::format("the ramp's wall ({} degrees) must be steeper than the bench faces ({} "
                                                   "degrees), or it never meets the benches above",
                                                   r.wall_angle_deg, pit.face_angle_deg));
  if (r.width_m < pit.berm_width_m / 2 + 1.0)
    throw n.error_at("width_m", fmt::format("a {} m road is narrower than half a berm plus 1 m ({} m): it would vanish "
                                            "where it crosses a berm",
                                            r.width_m, pit.berm_width_m / 2 + 1.0));
  n.finish();
  return r;
}

HaulRamp plan_haul_ramp(const OpenPitOptions& o, const HaulRampOptions& r) {
  const Stair st = stair_of(o);
  const Ring& f = o.floor;
  HaulRamp ramp;
  ramp.lid_z_m = o.ground.amplitude_m + 2.0;  // above the natural ground everywhere
  const double lid = ramp.lid_z_m, tan_wall = std::tan(r.wall_angle_deg * kPi / 180);
  const double grade = r.grade_percent / 100;

  // Where the ray from the floor centroid at start_azimuth_deg crosses the crest ring.
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : f) c += p / static_cast<double>(f.size());
  const double az = r.start_azimuth_deg * kPi / 180;
  const Eigen::Vector2d dir_az(std::sin(az), std::cos(az));
  const double crest = st.d_line(0.0) - st.berm;
  double s0 = -1;
  for (std::size_t i = 0; i < f.size() && s0 < 0; ++i) {
    // Solve c + lambda u = a + t e for the crest edge from a to a + e.
    const std::size_t j = (i + 1) % f.size();
    const Eigen::Vector2d a = f[i] + crest * mitre_direction(f, i) - c, e = f[j] + crest * mitre_direction(f, j) - (f[i] + crest * mitre_direction(f, i));
    const double den = dir_az.x() * e.y() - dir_az.y() * e.x();
    if (std::abs(den) < 1e-15) continue;
    const double t = (a.x() * dir_az.y() - a.y() * dir_az.x()) / den, lambda = (a.x() * e.y() - a.y() * e.x()) / den;
    if (t >= 0 && t < 1 && lambda > 0) s0 = double(i) + t;
  }
  if (s0 < 0) throw std::invalid_argument("start_azimuth_deg does not meet the crest");
  const int dir = r.clockwise ? -1 : 1;
  double travelled = 0.0, length = 0.0;

  // The road from the crest (z = 0) to the floor; offsets follow road level.
  auto road_z = [&](double dist) { return std::pair{-grade * dist, -grade * dist}; };
  std::vector<RampSection> road = march(o, r, st, lid, s0, dir, road_z, st.zf, true, travelled, length);
  ramp.length_m = length;
  // The leaning end walls: the bottom rises at the wall angle beyond each end, offsets frozen.
  double ignored = 0.0;
  auto floor_end = [&](double dist) { return std::pair{st.zf + tan_wall * dist, st.zf}; };
  std::vector<RampSection> tail = march(o, r, st, lid, road.back().s, dir, floor_end, lid - 1.0, false, travelled, ignored);
  auto crest_end = [&](double dist) { return std::pair{tan_wall * dist, 0.0}; };
  std::vector<RampSection> head = march(o, r, st, lid, s0, -dir, crest_end, lid - 1.0, false, travelled, ignored);
  for (auto it = head.rbegin(); it != head.rend(); ++it) ramp.sections.push_back(*it);
  ramp.sections.back().on_road = true;  // the crest end of the road
  ramp.sections.insert(ramp.sections.end(), road.begin() + 1, road.end());
  ramp.sections.insert(ramp.sections.end(), tail.begin() + 1, tail.end());
  for (std::size_t k = 0; k + 1 < ramp.sections.size(); ++k) {
    const RampSection &a = ramp.sections[k], &b = ramp.sections[k + 1];
    Ring q{ring_point(f, a.s, a.d_inner_m), ring_point(f, a.s, a.d_top_m), ring_point(f, b.s, b.d_top_m),
           ring_point(f, b.s, b.d_inner_m)};
    if (signed_area(q) < 0) std::reverse(q.begin(), q.end());
    ramp.footprint.push_back(q);
  }
  return ramp;
}

Mesh haul_ramp_cut_solid(const OpenPitOptions& o, const HaulRamp& ramp) {
  const Ring& f = o.floor;
  MeshBuilder b;
  struct Quad {
    MeshBuilder::Index a, bo, c, d;  // inner bottom, outer bottom, outer top, inner top
  };
  std::vector<Quad> q;
  for (const RampSection& x : ramp.sections) {
    auto v = [&](double d, double z) {
      const Eigen::Vector2d p = ring_point(f, x.s, d);
      return b.vertex({p.x(), p.y(), z});
    };
    q.push_back({v(x.d_inner_m, x.road_z_m), v(x.d_outer_m, x.road_z_m), v(x.d_top_m, ramp.lid_z_m), v(x.d_inner_m, ramp.lid_z_m)});
  }
  const Eigen::Vector3d down(0, 0, -1), up(0, 0, 1);
  for (std::size_t k = 0; k + 1 < q.size(); ++k) {
    const RampSection &x0 = ramp.sections[k], &x1 = ramp.sections[k + 1];
    const Eigen::Vector2d m2 = radial(f, (x0.s + x1.s) / 2);
    const Eigen::Vector3d out(m2.x(), m2.y(), 0.0);
    const Quad &a = q[k], &c = q[k + 1];
    const Material bottom = x0.on_road && x1.on_road ? Material::Road : Material::BenchFace;
    b.polygon({a.a, a.bo, c.bo}, down, bottom);
    b.polygon({a.a, c.bo, c.a}, down, bottom);
    b.polygon({a.bo, a.c, c.c}, out, Material::BenchFace);
    b.polygon({a.bo, c.c, c.bo}, out, Material::BenchFace);
    b.polygon({a.c, a.d, c.d}, up, Material::Hidden);
    b.polygon({a.c, c.d, c.c}, up, Material::Hidden);
    b.polygon({a.d, a.a, c.a}, -out, Material::Hidden);
    b.polygon({a.d, c.a, c.d}, -out, Material::Hidden);
  }
  auto cap = [&](std::size_t k, std::size_t toward) {
    const Eigen::Vector3d t = ramp.sections[k].centreline - ramp.sections[toward].centreline;
    const Eigen::Vector3d out(t.x(), t.y(), 0.0);
    b.polygon({q[k].a, q[k].bo, q[k].c, q[k].d}, out, Material::Hidden);
  };
  cap(0, 1);
  cap(q.size() - 1, q.size() - 2);
  return b.take();
}

namespace {
// Carries each face's material through corefinement: split faces keep their parent's, and faces
// copied from the cut solid bring theirs.
struct CopyMaterials : PMP::Corefinement::Default_visitor<Mesh> {
  Material pending = Material::Hidden;
  static Mesh::Property_map<Mesh::Face_index, Material> map(const Mesh& m) {
    return m.property_map<Mesh::Face_index, Material>("f:material").first;
  }
  void before_subface_creations(Mesh::Face_index f, Mesh& tm) { pending = map(tm)[f]; }
  void after_subface_created(Mesh::Face_index f, Mesh& tm) { map(tm)[f] = pending; }
  void after_face_copy(Mesh::Face_index f_old, const Mesh& src, Mesh::Face_index f_new, Mesh& tgt) {
    map(tgt)[f_new] = map(src)[f_old];
  }
};
}  // namespace

void cut_haul_ramp(Mesh& solid, const OpenPitOptions& o, const HaulRamp& ramp) {
  Mesh cutter = haul_ramp_cut_solid(o, ramp);
  material_map(solid);  // both meshes must carry the map the visitor copies
  if (!PMP::corefine_and_compute_difference(solid, cutter, solid, PMP::parameters::visitor(CopyMaterials{})))
    throw std::runtime_error("CGAL could not subtract the haul ramp from the pit solid");
  // Intersection points are rounded to doubles; where one falls within rounding of a vertex (the
  // ramp's sections lie on the same mitre lines as the bench corners) a triangle degenerates.
  for (int pass = 0; pass < 3; ++pass) {
    const bool clean = PMP::remove_degenerate_edges(solid) && PMP::remove_degenerate_faces(solid);
    solid.collect_garbage();
    if (clean) break;
  }
}

std::string ramp_bench_cut_problem(const OpenPitOptions& o, const HaulRamp& ramp, const std::vector<BenchCut>& cuts) {
  const auto levels = bench_levels(o);
  for (const BenchCut& c : cuts) {
    const double z_top = levels[static_cast<std::size_t>(c.last_bench - 1)].z_top_m;
    const double d_lo = levels[static_cast<std::size_t>(c.first_bench - 1)].offset_bottom_m;
    const double d_hi = levels[static_cast<std::size_t>(c.last_bench - 1)].offset_top_m + o.berm_width_m + c.depth_m;
    for (const RampSection& x : ramp.sections) {
      // The section's line lies in the sector of the edge it is on (both edges at a vertex).
      const auto [i, t] = split(o.floor, x.s);
      const bool selected = c.edges[i] || (t == 0.0 && c.edges[(i + o.floor.size() - 1) % o.floor.size()]);
      if (selected && x.road_z_m <= z_top && x.d_top_m >= d_lo && x.d_inner_m <= d_hi)
        return fmt::format("{} reaches the haul ramp (cut benches away from the ramp, or move the ramp's start)", c.name);
    }
  }
  return {};
}

}  // namespace pitlab::scenes
