#include "pitlab/scenes/open_pit.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "mesh_builder.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::scenes {
namespace {

constexpr double kPi = std::numbers::pi;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool inside_convex(const Ring& r, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < r.size(); ++i)
    if (cross2(r[(i + 1) % r.size()] - r[i], p - r[i]) < 0) return false;
  return true;
}

template <class T>
std::vector<T> get_list(const ConfigNode& n, std::string_view key, std::vector<T> def) {
  return n.has(key) ? n.list<T>(key) : def;
}

Ring parse_outline(const ConfigNode& n) {
  const std::string shape = n.get<std::string>("shape", "ellipse");
  Ring r;
  if (shape == "ellipse") {
    const double a = n.get("semi_axis_x_m", 120.0, Range::positive());
    const double b = n.get("semi_axis_y_m", 80.0, Range::positive());
    const int sides = n.get("sides", 24, Range::closed(3, 720));
    const double rot = n.get("rotation_deg", 0.0, Range::closed(-360, 360)) * kPi / 180;
    const auto c = get_list<double>(n, "centre_m", {0.0, 0.0});
    if (c.size() != 2) throw n.error_at("centre_m", "centre_m must be [x, y]");
    for (int i = 0; i < sides; ++i) {
      const double t = 2 * kPi * i / sides;
      const Eigen::Vector2d p(a * std::cos(t), b * std::sin(t));
      r.emplace_back(c[0] + std::cos(rot) * p.x() - std::sin(rot) * p.y(), c[1] + std::sin(rot) * p.x() + std::cos(rot) * p.y());
    }
  } else if (shape == "polygon") {
    for (const auto& v : n.table<double>("vertices_m", 2)) r.emplace_back(v[0], v[1]);
    if (r.size() < 3) throw n.error_at("vertices_m", "a polygon outline needs at least 3 vertices");
    if (signed_area(r) < 0) std::reverse(r.begin(), r.end());
    for (std::size_t i = 0; i < r.size(); ++i)
      if (cross2(r[(i + 1) % r.size()] - r[i], r[(i + 2) % r.size()] - r[(i + 1) % r.size()]) <= 0)
        throw n.error_at("vertices_m", fmt::format("the floor outline must be strictly convex (vertex {} is not)", (i + 1) % r.size()));
  } else {
    throw n.error_at("shape", fmt::format("unknown outline shape '{}' (expected ellipse or polygon)", shape));
  }
  n.finish();
  return r;
}

// Rings of the pit surface from the floor up: ring 0 is the floor outline; then per bench the top
// of its face and, below the top bench, the outer edge of its berm.
struct PitRings {
  std::vector<std::vector<MeshBuilder::Index>> rings;
};

// Per ring (0 = floor, 2k + 1 = top of face k, 2k + 2 = bottom of face k + 1) and per outline edge,
// the extra outward offset from bench cuts; face k (0-based) spans rings 2k and 2k + 1.
std::vector<std::vector<double>> cut_offsets(const OpenPitOptions& o, const std::vector<BenchCut>& cuts) {
  std::vector<std::vector<double>> extra(static_cast<std::size_t>(2 * o.benches), std::vector<double>(o.floor.size(), 0.0));
  for (const auto& c : cuts)
    for (int k = c.first_bench - 1; k <= c.last_bench - 1; ++k)
      for (std::size_t i = 0; i < o.floor.size(); ++i)
        if (c.edges[i]) extra[static_cast<std::size_t>(2 * k)][i] += c.depth_m, extra[static_cast<std::size_t>(2 * k + 1)][i] += c.depth_m;
  return extra;
}

// Ring r's outline: the nominal offset plus any cut offsets.
Ring ring_outline(const OpenPitOptions& o, const std::vector<std::vector<double>>& extra, std::size_t r) {
  const auto levels = bench_levels(o);
  const std::size_t k = r / 2;
  const double d = r == 0 ? 0.0 : r % 2 == 1 ? levels[k].offset_top_m : levels[k - 1].offset_top_m + o.berm_width_m;
  std::vector<double> per_edge(o.floor.size(), d);
  for (std::size_t i = 0; i < per_edge.size(); ++i) per_edge[i] += extra[r][i];
  return offset_per_edge(o.floor, per_edge);
}

PitRings add_pit_surface(MeshBuilder& b, const OpenPitOptions& o, double sign, bool with_floor = true,
                         const std::vector<BenchCut>& cuts = {}) {
  PitRings pr;
  const auto levels = bench_levels(o);
  const auto extra = cut_offsets(o, cuts);
  // Ring r's outline comes from ring_outline (nominal offset plus cuts); only its height is given here.
  auto ring = [&](double z) {
    std::vector<MeshBuilder::Index> v;
    for (const auto& p : ring_outline(o, extra, pr.rings.size())) v.push_back(b.vertex({p.x(), p.y(), z}));
    pr.rings.push_back(v);
  };
  ring(levels[0].z_bottom_m);
  if (with_floor) b.polygon(pr.rings[0], {0, 0, sign}, Material::Berm);  // the floor
  const std::size_t n = o.floor.size();
  auto band = [&](const std::vector<MeshBuilder::Index>& lo, const std::vector<MeshBuilder::Index>& hi, bool face) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d nn = edge_normal(o.floor, i);
      const Eigen::Vector3d hint = face ? Eigen::Vector3d(-nn.x(), -nn.y(), 1.0) : Eigen::Vector3d(0, 0, 1);
      b.polygon({lo[i], lo[(i + 1) % n], hi[(i + 1) % n], hi[i]}, sign * hint, face ? Material::BenchFace : Material::Berm);
    }
  };
  for (std::size_t k = 0; k < levels.size(); ++k) {
    ring(levels[k].z_top_m);
    band(pr.rings[pr.rings.size() - 2], pr.rings.back(), true);
    if (k + 1 < levels.size()) {
      ring(levels[k].z_top_m);
      band(pr.rings[pr.rings.size() - 2], pr.rings.back(), false);
    }
  }
  return pr;
}

}  // namespace

namespace {

// The keys a pit and a dump share: extent_m and ground.
void parse_extent_and_ground(const ConfigNode& n, OpenPitOptions& o) {
  const auto e = get_list<double>(n, "extent_m", {o.extent_min_x_m, o.extent_min_y_m, o.extent_max_x_m, o.extent_max_y_m});
  if (e.size() != 4 || !(e[2] > e[0]) || !(e[3] > e[1]))
    throw n.error_at("extent_m", "extent_m must be [x_min, y_min, x_max, y_max] with max > min");
  o.extent_min_x_m = e[0], o.extent_min_y_m = e[1], o.extent_max_x_m = e[2], o.extent_max_y_m = e[3];
  if (auto g = n.child("ground")) {
    o.ground.amplitude_m = g->get("amplitude_m", o.ground.amplitude_m, Range::non_negative());
    o.ground.wavelength_m = g->get("wavelength_m", o.ground.wavelength_m, Range::positive());
    o.ground.apron_m = g->get("apron_m", o.ground.apron_m, Range::positive());
    o.ground.grid_m = g->get("grid_m", o.ground.grid_m, Range::closed(0.5, 1000));
    g->finish();
  }
}

// Every bench outline, and the apron around the crest, must lie inside the extent.
// `bench`, `crest`, `floor`: the words for them in messages (a dump's lift, toe and plateau).
void check_benches_fit(const ConfigNode& n, const OpenPitOptions& o, const char* bench, const char* crest, const char* floor) {
  const Ring extent = open_pit_extent(o, Frame()).outer;
  const auto levels = bench_levels(o);
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const double margin = k + 1 == levels.size() ? o.ground.apron_m : 0.0;
    const double d = levels[k].offset_top_m + (k + 1 < levels.size() ? o.berm_width_m : 0.0);
    for (const auto& p : offset_convex(o.floor, d)) {
      if (!inside_convex(extent, p) || distance_to_ring(extent, p) < margin)
        throw n.error_at("extent_m", fmt::format("{} {} (its {} reaches {:.1f} m from the {} outline) does not fit "
                                                "inside extent_m{}",
                                                bench, k + 1, k + 1 < levels.size() ? "berm" : crest, d, floor,
                                                margin > 0 ? fmt::format(" with the {} m ground apron", margin) : ""));
    }
  }
}

}  // namespace

OpenPitOptions parse_open_pit(const ConfigNode& n) {
  OpenPitOptions o;
  o.floor = parse_outline(n.require_child("outline"));
  o.benches = n.get("benches", o.benches, Range::closed(1, 100));
  o.bench_height_m = n.get("bench_height_m", o.bench_height_m, Range::positive());
  o.face_angle_deg = n.get("face_angle_deg", o.face_angle_deg, Range{0.0, 89.0, true, false});
  o.berm_width_m = n.get("berm_width_m", o.berm_width_m, Range::non_negative());
  parse_extent_and_ground(n, o);
  if (auto r = n.child("ramp")) {
    o.ramp = parse_haul_ramp(*r, o);
    try {
      plan_haul_ramp(o, o.ramp);
    } catch (const std::invalid_argument& e) {
      throw n.error_at("ramp", e.what());
    }
  }
  check_benches_fit(n, o, "bench", "crest", "floor");
  n.finish();
  return o;
}

OpenPitOptions parse_dump(const ConfigNode& n) {
  OpenPitOptions o;
  const ConfigNode outline = n.require_child("outline");
  const Ring toe = parse_outline(outline);
  o.benches = n.get("lifts", 2, Range::closed(1, 100));
  o.bench_height_m = n.get("lift_height_m", 10.0, Range::positive());
  o.face_angle_deg = n.get("face_angle_deg", 37.0, Range{0.0, 89.0, true, false});
  o.berm_width_m = n.get("berm_width_m", 6.0, Range::non_negative());
  // The plateau: the toe moved inwards by every face's run and every berm. A mitred inset of a
  // convex polygon keeps its edges' directions until an edge shrinks to nothing.
  const double run = o.bench_height_m / std::tan(o.face_angle_deg * kPi / 180.0);
  const double inset = o.benches * run + (o.benches - 1) * o.berm_width_m;
  o.floor = offset_convex(toe, -inset);
  for (std::size_t i = 0; i < toe.size(); ++i) {
    const Eigen::Vector2d a = toe[(i + 1) % toe.size()] - toe[i], b = o.floor[(i + 1) % toe.size()] - o.floor[i];
    if (a.dot(b) <= 0 || b.norm() < 0.01 * a.norm())
      throw n.error_at("outline", fmt::format("the {} lifts need {:.1f} m from the toe inwards (faces {:.1f} m, berms {} m): "
                                              "the outline is too small for them (no plateau left)",
                                              o.benches, inset, run, o.berm_width_m));
  }
  parse_extent_and_ground(n, o);
  check_benches_fit(n, o, "lift", "toe", "plateau");
  n.finish();
  return o;
}

Ring offset_per_edge(const Ring& r, const std::vector<double>& d) {
  Ring out;
  const std::size_t n = r.size();
  for (std::size_t i = 0; i < n; ++i) {
    // Intersection of edge i-1 and edge i moved outwards by their offsets.
    const std::size_t h = (i + n - 1) % n;
    const Eigen::Vector2d n0 = edge_normal(r, h), n1 = edge_normal(r, i);
    Eigen::Matrix2d m;
    m << n0.x(), n0.y(), n1.x(), n1.y();
    const Eigen::Vector2d rhs(n0.dot(r[i]) + d[h], n1.dot(r[i]) + d[i]);
    out.push_back(m.inverse() * rhs);
  }
  return out;
}

std::vector<bool> edges_facing(const Ring& r, double from_deg, double to_deg) {
  std::vector<bool> out(r.size());
  const double span = std::fmod(to_deg - from_deg + 360.0, 360.0);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Eigen::Vector2d n = edge_normal(r, i);
    const double az = std::fmod(std::atan2(n.x(), n.y()) * 180 / kPi + 360.0, 360.0);
    out[i] = std::fmod(az - from_deg + 360.0, 360.0) <= span;
  }
  return out;
}

Eigen::Vector2d edge_normal(const Ring& r, std::size_t i) {
  const Eigen::Vector2d e = r[(i + 1) % r.size()] - r[i];
  return Eigen::Vector2d(e.y(), -e.x()).normalized();
}

Eigen::Vector2d mitre_direction(const Ring& r, std::size_t i) {
  const Eigen::Vector2d n0 = edge_normal(r, (i + r.size() - 1) % r.size()), n1 = edge_normal(r, i);
  return (n0 + n1) / (1.0 + n0.dot(n1));  // the mitre: unit distance from both edges
}

Ring offset_convex(const Ring& r, double d) {
  Ring out;
  for (std::size_t i = 0; i < r.size(); ++i) out.push_back(r[i] + d * mitre_direction(r, i));
  return out;
}

std::vector<BenchLevels> bench_levels(const OpenPitOptions& o) {
  const double run = o.bench_height_m / std::tan(o.face_angle_deg * kPi / 180);
  std::vector<BenchLevels> out;
  for (int k = 0; k < o.benches; ++k) {
    BenchLevels l;
    l.z_bottom_m = -(o.benches - k) * o.bench_height_m;
    l.z_top_m = l.z_bottom_m + o.bench_height_m;
    l.offset_bottom_m = k * (run + o.berm_width_m);
    l.offset_top_m = l.offset_bottom_m + run;
    out.push_back(l);
  }
  return out;
}

namespace {
// Volume between the mitred offsets of a convex polygon at da and db over a height h, with the
// offset linear in height: h [A0 + P0 (da + db) / 2 + K (da^2 + da db + db^2) / 3].
double offset_frustum_volume(const Ring& r, double da, double db, double h) {
  const double a0 = signed_area(r);
  double p0 = 0.0, k = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    p0 += (r[(i + 1) % r.size()] - r[i]).norm();
    const Eigen::Vector2d n0 = edge_normal(r, (i + r.size() - 1) % r.size()), n1 = edge_normal(r, i);
    k += std::abs(cross2(n0, n1)) / (1.0 + n0.dot(n1));  // tan(turning angle / 2) = cot(interior / 2)
  }
  return h * (a0 + p0 * (da + db) / 2 + k * (da * da + da * db + db * db) / 3);
}
}  // namespace

double bench_volume_closed_form(const OpenPitOptions& o, int bench) {
  const BenchLevels l = bench_levels(o)[static_cast<std::size_t>(bench - 1)];
  return offset_frustum_volume(o.floor, l.offset_bottom_m, l.offset_top_m, o.bench_height_m);
}

double bench_cut_volume_closed_form(const OpenPitOptions& o, const std::vector<BenchCut>& before, const BenchCut& cut) {
  std::vector<BenchCut> after = before;
  after.push_back(cut);
  const auto e0 = cut_offsets(o, before), e1 = cut_offsets(o, after);
  const auto area = [&](const std::vector<std::vector<double>>& extra, std::size_t r0, double t) {
    // The cross-section of the face between rings r0 and r0 + 1 at fraction t of its height.
    const Ring a = ring_outline(o, extra, r0), b = ring_outline(o, extra, r0 + 1);
    Ring m;
    for (std::size_t i = 0; i < a.size(); ++i) m.push_back((1 - t) * a[i] + t * b[i]);
    return signed_area(m);
  };
  double v = 0.0;
  for (int k = cut.first_bench - 1; k <= cut.last_bench - 1; ++k) {
    const std::size_t r0 = static_cast<std::size_t>(2 * k);
    v += o.bench_height_m / 6 *
         ((area(e1, r0, 0) - area(e0, r0, 0)) + 4 * (area(e1, r0, 0.5) - area(e0, r0, 0.5)) + (area(e1, r0, 1) - area(e0, r0, 1)));
  }
  return v;
}

std::string bench_cut_problem(const OpenPitOptions& o, const std::vector<BenchCut>& cuts) {
  const auto extra = cut_offsets(o, cuts);
  for (const auto& c : cuts)
    if (c.first_bench < 1 || c.last_bench < c.first_bench || c.last_bench >= o.benches)
      return fmt::format("{}: benches {}..{} must lie within 1..{} (the top bench's crest cannot move)", c.name, c.first_bench,
                         c.last_bench, o.benches - 1);
  for (int k = 0; k + 1 < o.benches; ++k) {
    const auto& top = extra[static_cast<std::size_t>(2 * k + 1)];
    const auto& next = extra[static_cast<std::size_t>(2 * k + 2)];
    for (std::size_t i = 0; i < o.floor.size(); ++i)
      if (o.berm_width_m + next[i] - top[i] < 0.5)
        return fmt::format("the cuts leave the berm above bench {} narrower than 0.5 m", k + 1);
  }
  for (std::size_t r = 0; r < extra.size(); ++r) {
    const Ring ring = ring_outline(o, extra, r);
    for (std::size_t i = 0; i < ring.size(); ++i)
      if ((ring[(i + 1) % ring.size()] - ring[i]).dot(o.floor[(i + 1) % ring.size()] - o.floor[i]) <= 0)
        return "the cuts are too deep for the outline's short edges (an edge of a bench outline would vanish)";
  }
  return {};
}

Ring feature_inner(const FloorFeature& f) {
  return offset_convex(f.footprint, -std::abs(f.dz_m) / std::tan(f.side_angle_deg * kPi / 180));
}

double feature_volume_closed_form(const FloorFeature& f) {
  const double s = std::abs(f.dz_m) / std::tan(f.side_angle_deg * kPi / 180);
  return offset_frustum_volume(f.footprint, 0.0, -s, std::abs(f.dz_m));
}

Mesh feature_mesh(const FloorFeature& f, double floor_z) {
  MeshBuilder b;
  std::vector<MeshBuilder::Index> outer, inner;
  for (const auto& p : f.footprint) outer.push_back(b.vertex({p.x(), p.y(), floor_z}));
  for (const auto& p : feature_inner(f)) inner.push_back(b.vertex({p.x(), p.y(), floor_z + f.dz_m}));
  const double up = f.dz_m > 0 ? 1.0 : -1.0;  // the inner face is the top of a heap, the bottom of a cut
  b.polygon(outer, {0, 0, -up}, Material::Hidden);
  b.polygon(inner, {0, 0, up}, Material::Hidden);
  const std::size_t n = outer.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d nn = edge_normal(f.footprint, i);
    b.polygon({outer[i], outer[(i + 1) % n], inner[(i + 1) % n], inner[i]}, {nn.x(), nn.y(), up}, Material::Hidden);
  }
  return b.take();
}

std::string feature_problem(const FloorFeature& f, const OpenPitOptions& o, double margin_m) {
  if (f.footprint.size() < 3) return "its footprint needs at least 3 vertices";
  if (f.dz_m == 0.0) return "its height or depth is zero";
  for (const auto& p : f.footprint)
    if (!inside_convex(o.floor, p) || distance_to_ring(o.floor, p) < margin_m)
      return fmt::format("its footprint leaves the pit floor (every vertex must be inside it, {} m from its edge)", margin_m);
  const Ring in = feature_inner(f);
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d e0 = f.footprint[(i + 1) % in.size()] - f.footprint[i], e1 = in[(i + 1) % in.size()] - in[i];
    if (e0.dot(e1) <= 0 || e1.norm() < 0.05)
      return "its side slopes meet before its full height: lower the height/depth or steepen the side angle";
  }
  return {};
}

double open_pit_volume_closed_form(const OpenPitOptions& o) {
  double v = 0.0;
  for (int k = 1; k <= o.benches; ++k) v += bench_volume_closed_form(o, k);
  return v;
}

Mesh open_pit_cavity(const OpenPitOptions& o) {
  MeshBuilder b;
  const PitRings pr = add_pit_surface(b, o, -1.0);  // the cavity's outward normals point into the rock
  b.polygon(pr.rings.back(), {0, 0, 1}, Material::Hidden);
  return b.take();
}

Mesh open_pit_bench_slice(const OpenPitOptions& o, int bench) {
  const BenchLevels l = bench_levels(o)[static_cast<std::size_t>(bench - 1)];
  MeshBuilder b;
  std::vector<MeshBuilder::Index> lo, hi;
  for (const auto& p : offset_convex(o.floor, l.offset_bottom_m)) lo.push_back(b.vertex({p.x(), p.y(), l.z_bottom_m}));
  for (const auto& p : offset_convex(o.floor, l.offset_top_m)) hi.push_back(b.vertex({p.x(), p.y(), l.z_top_m}));
  b.polygon(lo, {0, 0, -1}, Material::Hidden);
  b.polygon(hi, {0, 0, 1}, Material::Hidden);
  const std::size_t n = lo.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d nn = edge_normal(o.floor, i);
    b.polygon({lo[i], lo[(i + 1) % n], hi[(i + 1) % n], hi[i]}, {nn.x(), nn.y(), -1.0}, Material::Hidden);
  }
  return b.take();
}

double natural_ground_height(const GroundOptions& g, std::uint64_t seed, double x, double y) {
  // A sum of plane waves with seeded directions, wavelengths (0.5-1.5 x nominal) and phases; the
  // 1/f-like weights keep it gentle. Normalised so that |z| <= amplitude_m.
  constexpr int kWaves = 7;
  Rng rng = make_rng(seed, "ground");
  std::uniform_real_distribution<double> angle(0, 2 * kPi), scale(0.5, 1.5);
  double z = 0.0, total = 0.0;
  for (int k = 0; k < kWaves; ++k) {
    const double dir = angle(rng), lambda = g.wavelength_m * scale(rng) / (1 + 0.5 * k), phase = angle(rng);
    const double w = 1.0 / (1 + k);
    z += w * std::sin(2 * kPi * (std::cos(dir) * x + std::sin(dir) * y) / lambda + phase);
    total += w;
  }
  return g.amplitude_m * z / total;
}

namespace {

// The pit floor with its features: a constrained Delaunay triangulation whose constraints are the
// floor outline and each feature's outer and inner outlines and hip edges, so that every triangle
// lies in one planar piece.
void add_floor(MeshBuilder& b, const OpenPitOptions& o, const Ring& floor, const std::vector<MeshBuilder::Index>& floor_ring,
               const std::vector<FloorFeature>& features) {
  if (features.empty()) {
    b.polygon(floor_ring, {0, 0, 1}, Material::Berm);
    return;
  }
  using K = MeshKernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
  using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb, Fb>, CGAL::Exact_predicates_tag>;
  const double floor_z = bench_levels(o).front().z_bottom_m;
  Cdt cdt;
  auto ring = [&](const Ring& r, const std::vector<int>& ids) {
    std::vector<Cdt::Vertex_handle> h;
    for (std::size_t i = 0; i < r.size(); ++i) {
      h.push_back(cdt.insert(K::Point_2(r[i].x(), r[i].y())));
      h.back()->info() = ids[i];
    }
    for (std::size_t i = 0; i < h.size(); ++i) cdt.insert_constraint(h[i], h[(i + 1) % h.size()]);
    return h;
  };
  std::vector<int> ids;
  for (auto v : floor_ring) ids.push_back(static_cast<int>(v));
  ring(floor, ids);
  for (const auto& f : features) {
    std::vector<int> outer_ids, inner_ids;
    const Ring inner = feature_inner(f);
    for (const auto& p : f.footprint) outer_ids.push_back(static_cast<int>(b.vertex({p.x(), p.y(), floor_z})));
    for (const auto& p : inner) inner_ids.push_back(static_cast<int>(b.vertex({p.x(), p.y(), floor_z + f.dz_m})));
    const auto ho = ring(f.footprint, outer_ids), hi = ring(inner, inner_ids);
    for (std::size_t i = 0; i < ho.size(); ++i) cdt.insert_constraint(ho[i], hi[i]);  // hips
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const K::Point_2 c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    const Eigen::Vector2d cc(c.x(), c.y());
    if (!inside_convex(floor, cc)) continue;
    Material m = Material::Berm;
    for (const auto& feat : features)
      if (inside_convex(feat.footprint, cc)) m = feat.dz_m > 0 ? Material::Spoil : Material::BenchFace;
    std::vector<MeshBuilder::Index> tri;
    for (int k = 0; k < 3; ++k) tri.push_back(MeshBuilder::Index(static_cast<std::uint32_t>(f->vertex(k)->info())));
    b.polygon(tri, {0, 0, 1}, m);
  }
}

}  // namespace

Mesh make_open_pit_solid(const OpenPitOptions& o, std::uint64_t seed, const std::vector<FloorFeature>& features,
                         const std::vector<BenchCut>& cuts) {
  MeshBuilder b;
  const PitRings pr = add_pit_surface(b, o, 1.0, false, cuts);
  add_floor(b, o, ring_outline(o, cut_offsets(o, cuts), 0), pr.rings[0], features);
  const std::vector<MeshBuilder::Index>& crest = pr.rings.back();
  const Ring crest_xy = offset_convex(o.floor, bench_levels(o).back().offset_top_m);

  // Natural ground: a constrained Delaunay triangulation of the crest ring, the extent boundary and
  // a grid in between; vertices carry their mesh index.
  using K = MeshKernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
  using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb, Fb>, CGAL::Exact_predicates_tag>;
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> crest_handles;
  for (std::size_t i = 0; i < crest.size(); ++i) {
    auto h = cdt.insert(K::Point_2(crest_xy[i].x(), crest_xy[i].y()));
    h->info() = static_cast<int>(crest[i]);
    crest_handles.push_back(h);
  }
  for (std::size_t i = 0; i < crest_handles.size(); ++i) cdt.insert_constraint(crest_handles[i], crest_handles[(i + 1) % crest_handles.size()]);

  const double g = o.ground.grid_m;
  const double x0 = o.extent_min_x_m, y0 = o.extent_min_y_m, x1 = o.extent_max_x_m, y1 = o.extent_max_y_m;
  const int nx = std::max(1, static_cast<int>(std::round((x1 - x0) / g))), ny = std::max(1, static_cast<int>(std::round((y1 - y0) / g)));
  auto height = [&](double x, double y) {
    const double d = inside_convex(crest_xy, {x, y}) ? 0.0 : distance_to_ring(crest_xy, {x, y});
    const double t = std::clamp(d / o.ground.apron_m, 0.0, 1.0);
    return t * t * (3 - 2 * t) * natural_ground_height(o.ground, seed, x, y);
  };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + (x1 - x0) * i / nx, y = y0 + (y1 - y0) * j / ny;
      const bool boundary = i == 0 || j == 0 || i == nx || j == ny;
      // Interior grid points keep clear of the crest, so no sliver triangles form along it.
      if (!boundary && (inside_convex(crest_xy, {x, y}) || distance_to_ring(crest_xy, {x, y}) < g / 3)) continue;
      cdt.insert(K::Point_2(x, y))->info() = -1;
    }
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (v->info() < 0) v->info() = static_cast<int>(b.vertex({v->point().x(), v->point().y(), height(v->point().x(), v->point().y())}));
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const K::Point_2 c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    if (inside_convex(crest_xy, {c.x(), c.y()})) continue;  // the pit
    std::vector<MeshBuilder::Index> tri;
    for (int k = 0; k < 3; ++k) tri.push_back(MeshBuilder::Index(static_cast<std::uint32_t>(f->vertex(k)->info())));
    b.polygon(tri, {0, 0, 1}, Material::Ground);
  }

  // Skirts straight down from the extent boundary to a flat base 10 m below the pit floor.
  const double zb = bench_levels(o).front().z_bottom_m - 10.0;
  std::vector<std::pair<double, Cdt::Vertex_handle>> boundary;  // by position along the boundary, counter-clockwise
  const double w = x1 - x0, h = y1 - y0;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    const double x = v->point().x(), y = v->point().y();
    double s = -1;
    if (y == y0) s = x - x0;
    else if (x == x1) s = w + (y - y0);
    else if (y == y1) s = w + h + (x1 - x);
    else if (x == x0) s = 2 * w + h + (y1 - y);
    if (s >= 0) boundary.emplace_back(s, v);
  }
  std::sort(boundary.begin(), boundary.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
  std::vector<MeshBuilder::Index> top, bottom;
  for (const auto& [s, v] : boundary) {
    top.emplace_back(static_cast<std::uint32_t>(v->info()));
    bottom.push_back(b.vertex({v->point().x(), v->point().y(), zb}));
  }
  for (std::size_t i = 0; i < top.size(); ++i) {
    const std::size_t j = (i + 1) % top.size();
    const Eigen::Vector2d mid = (Eigen::Vector2d(boundary[i].second->point().x(), boundary[i].second->point().y()) +
                                 Eigen::Vector2d(boundary[j].second->point().x(), boundary[j].second->point().y())) / 2;
    const Eigen::Vector3d out(mid.x() - (x0 + x1) / 2, mid.y() - (y0 + y1) / 2, 0.0);
    const Eigen::Vector3d outward = std::abs(mid.x() - x0) < 1e-9 ? Eigen::Vector3d(-1, 0, 0)
                                    : std::abs(mid.x() - x1) < 1e-9 ? Eigen::Vector3d(1, 0, 0)
                                    : std::abs(mid.y() - y0) < 1e-9 ? Eigen::Vector3d(0, -1, 0)
                                    : std::abs(mid.y() - y1) < 1e-9 ? Eigen::Vector3d(0, 1, 0)
                                                                    : out;
    b.polygon({top[i], top[j], bottom[j], bottom[i]}, outward, Material::Hidden);
  }
  const MeshBuilder::Index centre = b.vertex({(x0 + x1) / 2, (y0 + y1) / 2, zb});
  for (std::size_t i = 0; i < bottom.size(); ++i) b.polygon({centre, bottom[(i + 1) % bottom.size()], bottom[i]}, {0, 0, -1}, Material::Hidden);
  Mesh solid = b.take();
  if (o.ramp.enabled) cut_haul_ramp(solid, o, plan_haul_ramp(o, o.ramp));
  return solid;
}

double distance_to_convex(const Ring& polygon, const Eigen::Vector2d& p) {
  return inside_convex(polygon, p) ? 0.0 : distance_to_ring(polygon, p);
}

bool convex_apart(const Ring& a, const Ring& b, double gap_m) {
  for (const Ring* r : {&a, &b})
    for (std::size_t i = 0; i < r->size(); ++i) {
      const Eigen::Vector2d n = edge_normal(*r, i);
      double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
      for (const auto& p : a) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const auto& p : b) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (amax + gap_m <= bmin || bmax + gap_m <= amin) return true;
    }
  return false;
}

Mesh make_dump_solid(const OpenPitOptions& o, std::uint64_t seed) {
  if (o.ramp.enabled) throw std::invalid_argument("make_dump_solid: a dump has no haul ramp");
  Mesh m = make_open_pit_solid(o, seed);
  const Ring toe = open_pit_crest(o, Frame()).outer;
  const double floor_z = bench_levels(o).front().z_bottom_m;  // the base lies 10 m below it
  for (const auto v : m.vertices()) {
    const MeshPoint& p = m.point(v);
    if (p.z() < 0 && p.z() > floor_z - 1.0 && inside_convex(toe, {p.x(), p.y()})) m.point(v) = MeshPoint(p.x(), p.y(), -p.z());
  }
  // Faces keep their xy winding, so their normals still point up; the lift faces are tipped spoil.
  auto material = material_map(m);
  for (const auto f : m.faces())
    if (material[f] == Material::BenchFace) material[f] = Material::Spoil;
  return m;
}

Polygon open_pit_crest(const OpenPitOptions& o, const Frame& frame) {
  Polygon p;
  p.frame = frame;
  p.outer = offset_convex(o.floor, bench_levels(o).back().offset_top_m);
  return p;
}

Polygon open_pit_extent(const OpenPitOptions& o, const Frame& frame) {
  Polygon p;
  p.frame = frame;
  p.outer = {{o.extent_min_x_m, o.extent_min_y_m}, {o.extent_max_x_m, o.extent_min_y_m},
             {o.extent_max_x_m, o.extent_max_y_m}, {o.extent_min_x_m, o.extent_max_y_m}};
  return p;
}

}  // namespace pitlab::scenes
