#include "pitlab/scenes/rock_face.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>

#include "mesh_builder.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::scenes {
namespace {
constexpr double kDeg = std::numbers::pi / 180;
constexpr int kFloor = 0, kTop = 1;  // facet ids of the floor and the bench top; cells follow
}  // namespace

RockFaceOptions parse_rock_face(const ConfigNode& n) {
  RockFaceOptions o;
  o.length_m = n.get("length_m", o.length_m, Range::positive());
  o.height_m = n.get("height_m", o.height_m, Range::positive());
  o.facing_azimuth_deg = n.get("facing_azimuth_deg", o.facing_azimuth_deg, Range::half_open(0, 360));
  o.face_dip_deg = n.get("face_dip_deg", o.face_dip_deg, Range{30.0, 90.0, false, false});
  o.floor_depth_m = n.get("floor_depth_m", o.floor_depth_m, Range::positive());
  o.top_depth_m = n.get("top_depth_m", o.top_depth_m, Range::positive());
  o.cell_m = n.get("cell_m", o.cell_m, Range::positive());
  o.relief_m = n.get("relief_m", o.relief_m, Range::non_negative());
  o.grid_m = n.get("grid_m", o.grid_m, Range::closed(0.01, 10));
  if (o.grid_m * 4 > o.cell_m) throw n.error_at("grid_m", fmt::format("grid_m {} must be at most cell_m / 4 ({})", o.grid_m, o.cell_m / 4));
  if (n.has("joint_sets")) {
    o.joint_sets.clear();
    for (const ConfigNode& j : n.children("joint_sets")) {
      JointSet s;
      s.dip_deg = j.require<double>("dip_deg", Range::closed(0, 90));
      if (j.has("strike_deg") == j.has("dip_direction_deg"))
        throw j.error("give exactly one of strike_deg (right-hand rule) or dip_direction_deg");
      s.dip_direction_deg = j.has("strike_deg") ? std::fmod(j.require<double>("strike_deg", Range::half_open(0, 360)) + 90.0, 360.0)
                                                : j.require<double>("dip_direction_deg", Range::half_open(0, 360));
      j.finish();
      o.joint_sets.push_back(s);
    }
  }
  const double a = o.facing_azimuth_deg * kDeg;
  const Eigen::Vector3d out(std::sin(a), std::cos(a), 0.0);
  bool usable = false;
  for (const auto& s : o.joint_sets) usable = usable || std::abs(upward_normal(s).dot(out)) >= std::cos(70 * kDeg);
  if (!usable) throw n.error_at("joint_sets", "no joint set is within 70 degrees of facing the face outwards: the face would have no facets");
  n.finish();
  return o;
}

RockFace make_rock_face(const RockFaceOptions& o, std::uint64_t seed) {
  const double a = o.facing_azimuth_deg * kDeg;
  const Eigen::Vector3d out(std::sin(a), std::cos(a), 0.0), along(std::cos(a), -std::sin(a), 0.0), up(0, 0, 1);
  auto at = [&](double u, double w, double z) -> Eigen::Vector3d { return u * along + w * out + z * up; };
  const double lean = 1.0 / std::tan(o.face_dip_deg * kDeg);  // metres back per metre up
  auto w0 = [&](double v) { return -v * lean; };

  RockFace rf;
  // Floor and top: planes of the flattest joint set if it is within 20 degrees of horizontal.
  int flat = 0;
  for (std::size_t j = 1; j < o.joint_sets.size(); ++j)
    if (o.joint_sets[j].dip_deg < o.joint_sets[static_cast<std::size_t>(flat)].dip_deg) flat = static_cast<int>(j);
  const Eigen::Vector3d n_flat = o.joint_sets[static_cast<std::size_t>(flat)].dip_deg < 20
                                     ? upward_normal(o.joint_sets[static_cast<std::size_t>(flat)])
                                     : Eigen::Vector3d(0, 0, 1);
  rf.facets.push_back({kFloor, flat, n_flat, Eigen::Vector3d::Zero(), 0.0});
  rf.facets.push_back({kTop, flat, n_flat, at(0, w0(o.height_m), o.height_m), 0.0});
  auto plane_z = [&](const Facet& f, const Eigen::Vector3d& p) {  // height of a near-horizontal facet
    return f.point.z() - (f.normal.x() * (p.x() - f.point.x()) + f.normal.y() * (p.y() - f.point.y())) / f.normal.z();
  };

  // Face cells: a jittered grid of seeds; each cell a plane of a joint set facing outwards.
  std::vector<int> usable;
  for (std::size_t j = 0; j < o.joint_sets.size(); ++j)
    if (std::abs(upward_normal(o.joint_sets[j]).dot(out)) >= std::cos(70 * kDeg)) usable.push_back(static_cast<int>(j));
  Rng rng = make_rng(seed, "rock_face");
  std::uniform_real_distribution<double> jitter(-0.35, 0.35), relief(-0.5, 0.5);
  std::uniform_int_distribution<std::size_t> pick(0, usable.size() - 1);
  const int ncu = std::max(1, static_cast<int>(std::round(o.length_m / o.cell_m)));
  const int ncv = std::max(1, static_cast<int>(std::round(o.height_m / o.cell_m)));
  const double cu = o.length_m / ncu, cv = o.height_m / ncv;
  std::vector<Eigen::Vector2d> seeds;
  for (int j = 0; j < ncv; ++j)
    for (int i = 0; i < ncu; ++i) {
      const double jv = jitter(rng), ju = jitter(rng);  // in this order: core/rng.hpp
      const Eigen::Vector2d s(-o.length_m / 2 + (i + 0.5 + ju) * cu, (j + 0.5 + jv) * cv);
      const int set = usable[pick(rng)];
      Eigen::Vector3d n = upward_normal(o.joint_sets[static_cast<std::size_t>(set)]);
      if (n.dot(out) < 0) n = -n;
      // Facets recede into the rock (behind the mean face) by up to relief_m at their seed.
      rf.facets.push_back({static_cast<int>(rf.facets.size()), set, n, at(s.x(), w0(s.y()) - o.relief_m * (0.5 + relief(rng)), s.y()), 0.0});
      seeds.push_back(s);
    }
  auto cell_of = [&](double u, double v) {
    const int i0 = std::clamp(static_cast<int>(std::floor((u + o.length_m / 2) / cu)), 0, ncu - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor(v / cv)), 0, ncv - 1);
    int best = 0;
    double bd = INFINITY;
    for (int j = std::max(0, j0 - 1); j <= std::min(ncv - 1, j0 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(ncu - 1, i0 + 1); ++i) {
        const double d = (seeds[static_cast<std::size_t>(j * ncu + i)] - Eigen::Vector2d(u, v)).squaredNorm();
        if (d < bd) bd = d, best = j * ncu + i;
      }
    return best + 2;
  };
  auto w_plane = [&](double u, double v, int facet) {  // where the line (u, v, .) meets the facet plane
    const Facet& f = rf.facets[static_cast<std::size_t>(facet)];
    return f.normal.dot(f.point - u * along - v * up) / f.normal.dot(out);
  };
  // The face never stands in front of the mean face plane (a facet is clipped there), and its relief
  // tapers to zero over the 0.5 m above the foot and below the crest, so that the face meets the
  // floor and the bench top without crossing them. Where either applies the surface is not on a
  // facet plane: such vertices are labelled -2.
  constexpr double kTaper_m = 0.5;
  auto face_point = [&](double u, double v, double vb, double vt, int facet, int& lab) {
    const double wp = w_plane(u, v, facet), recess = std::min(0.0, wp - w0(v));
    const double t = std::clamp(std::min(v - vb, vt - v) / kTaper_m, 0.0, 1.0);
    lab = (t == 1.0 && wp <= w0(v)) ? facet : -2;
    return at(u, w0(v) + t * recess, v);
  };

  // The surface on a (u, s) grid: floor rows towards the foot, face rows up, top rows back.
  MeshBuilder b;
  const int nu = static_cast<int>(std::round(o.length_m / o.grid_m));
  const int nf = std::max(2, static_cast<int>(std::round(o.floor_depth_m / o.grid_m)));
  const int nv = std::max(2, static_cast<int>(std::round(o.height_m / o.grid_m)));
  const int nt = std::max(2, static_cast<int>(std::round(o.top_depth_m / o.grid_m)));
  const double w_front = o.floor_depth_m, w_back = w0(o.height_m) - o.top_depth_m;
  const int rows = nf + nv + 1 + nt;
  std::vector<MeshBuilder::Index> grid(static_cast<std::size_t>((nu + 1) * rows));
  std::vector<int> label(grid.size());
  auto idx = [&](int i, int j) { return static_cast<std::size_t>(j * (nu + 1) + i); };
  for (int i = 0; i <= nu; ++i) {
    const double u = -o.length_m / 2 + o.length_m * i / nu;
    const double vb = plane_z(rf.facets[kFloor], at(u, w0(0), 0)), vt = plane_z(rf.facets[kTop], at(u, w0(o.height_m), 0));
    std::vector<Eigen::Vector3d> col;
    std::vector<int> lab;
    for (int k = 0; k <= nv; ++k) {
      const double v = vb + (vt - vb) * k / nv;
      int l = 0;
      col.push_back(face_point(u, v, vb, vt, cell_of(u, std::clamp(v, 0.0, o.height_m)), l));
      lab.push_back(l);
    }
    const double w_foot = col.front().dot(out), w_crest = col.back().dot(out);
    for (int j = 0; j < nf; ++j) {
      Eigen::Vector3d p = at(u, w_front - (w_front - w_foot) * j / nf, 0);
      p.z() = plane_z(rf.facets[kFloor], p);
      grid[idx(i, j)] = b.vertex(p);
      label[idx(i, j)] = kFloor;
    }
    for (int k = 0; k <= nv; ++k) {
      grid[idx(i, nf + k)] = b.vertex(col[static_cast<std::size_t>(k)]);
      label[idx(i, nf + k)] = lab[static_cast<std::size_t>(k)];
    }
    for (int m = 1; m <= nt; ++m) {
      Eigen::Vector3d p = at(u, w_crest - (w_crest - w_back) * m / nt, 0);
      p.z() = plane_z(rf.facets[kTop], p);
      grid[idx(i, nf + nv + m)] = b.vertex(p);
      label[idx(i, nf + nv + m)] = kTop;
    }
  }
  auto facet_map = b.mesh().add_property_map<Mesh::Face_index, int>("f:facet", -1).first;
  for (int j = 0; j + 1 < rows; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::size_t a00 = idx(i, j), a10 = idx(i + 1, j), a01 = idx(i, j + 1), a11 = idx(i + 1, j + 1);
      for (const auto& t : {std::array{a00, a11, a10}, std::array{a00, a01, a11}}) {
        const int l = label[t[0]] == label[t[1]] && label[t[1]] == label[t[2]] ? std::max(-1, label[t[0]]) : -1;
        const Material m = l == kFloor || l == kTop ? Material::Berm : Material::BenchFace;
        facet_map[b.triangle(grid[t[0]], grid[t[1]], grid[t[2]], m)] = l;
      }
    }

  // Close the solid: side walls (CDT of the profile), front and back walls, base.
  const double z_base = -3.0 - o.height_m * 0.25 - std::abs(plane_z(rf.facets[kFloor], at(0, w_front, 0)));
  auto bottom = [&](int i, double w) {
    return b.vertex(at(-o.length_m / 2 + o.length_m * i / nu, w, z_base));
  };
  const MeshBuilder::Index fb0 = bottom(0, w_front), fbn = bottom(nu, w_front), bb0 = bottom(0, w_back), bbn = bottom(nu, w_back);
  using K = MeshKernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<MeshBuilder::Index, K>;
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
      K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>, CGAL::Exact_predicates_tag>;
  for (int side = 0; side < 2; ++side) {
    const int i = side == 0 ? 0 : nu;
    std::vector<MeshBuilder::Index> ring{side == 0 ? fb0 : fbn};
    for (int j = 0; j < rows; ++j) ring.push_back(grid[idx(i, j)]);
    ring.push_back(side == 0 ? bb0 : bbn);
    Cdt cdt;
    Polygon poly;
    std::vector<Cdt::Vertex_handle> h;
    for (auto v : ring) {
      const auto& p = b.mesh().point(v);
      const Eigen::Vector3d q(p.x(), p.y(), p.z());
      poly.outer.emplace_back(q.dot(out), q.z());
      h.push_back(cdt.insert(K::Point_2(q.dot(out), q.z())));
      h.back()->info() = v;
    }
    if (const std::string p = poly.problem(); !p.empty())
      throw std::logic_error("rock face: the side profile is not a simple polygon: " + p);
    for (std::size_t k = 0; k < h.size(); ++k) cdt.insert_constraint(h[k], h[(k + 1) % h.size()]);
    // Faces inside the polygon, found by flooding from the infinite face and counting crossings of
    // constrained edges (exact, unlike a centroid test on slivers).
    std::map<Cdt::Face_handle, int> level;
    std::vector<Cdt::Face_handle> queue{cdt.infinite_face()};
    level[cdt.infinite_face()] = 0;
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.back();
      queue.pop_back();
      for (int k = 0; k < 3; ++k) {
        const Cdt::Face_handle g = f->neighbor(k);
        if (level.count(g)) continue;
        level[g] = level[f] + (cdt.is_constrained({f, k}) ? 1 : 0);
        queue.push_back(g);
      }
    }
    std::vector<std::array<MeshBuilder::Index, 3>> tris;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (level[f] % 2 == 0) continue;
      // CDT faces are counter-clockwise in (w, z), whose normal out x up is +along: keep that order
      // on the +along side and reverse it on the other.
      if (side == 0) tris.push_back({f->vertex(0)->info(), f->vertex(2)->info(), f->vertex(1)->info()});
      else tris.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    }
    b.patch(tris, Material::Hidden);
  }
  std::vector<MeshBuilder::Index> front{fb0}, back{bb0};
  for (int i = 0; i <= nu; ++i) front.push_back(grid[idx(i, 0)]), back.push_back(grid[idx(i, rows - 1)]);
  front.push_back(fbn), back.push_back(bbn);
  b.polygon(front, out, Material::Hidden);
  b.polygon(back, -out, Material::Hidden);
  b.polygon({fb0, fbn, bbn, bb0}, -up, Material::Hidden);

  rf.solid = b.take();
  const auto fm = rf.solid.property_map<Mesh::Face_index, int>("f:facet").first;
  for (auto f : rf.solid.faces())
    if (const int l = fm[f]; l >= 0) {
      auto h = rf.solid.halfedge(f);
      const auto& p = rf.solid.point(rf.solid.source(h));
      const auto& q = rf.solid.point(rf.solid.target(h));
      const auto& r = rf.solid.point(rf.solid.target(rf.solid.next(h)));
      rf.facets[static_cast<std::size_t>(l)].area_m2 += std::sqrt(CGAL::squared_area(p, q, r));
    }
  rf.extent.outer.clear();
  for (const auto& [u, w] : {std::pair{-0.5, w_back}, {0.5, w_back}, {0.5, w_front}, {-0.5, w_front}}) {
    const Eigen::Vector3d p = at(u * o.length_m, w, 0);
    rf.extent.outer.emplace_back(p.x(), p.y());
  }
  if (signed_area(rf.extent.outer) < 0) std::reverse(rf.extent.outer.begin(), rf.extent.outer.end());
  auto band = [&](double wa, double wb) {
    Polygon p;
    for (const auto& [u, w] : {std::pair{-0.5, wa}, {0.5, wa}, {0.5, wb}, {-0.5, wb}}) {
      const Eigen::Vector3d q = at(u * (o.length_m - 0.2), w, 0);
      p.outer.emplace_back(q.x(), q.y());
    }
    if (signed_area(p.outer) < 0) std::reverse(p.outer.begin(), p.outer.end());
    return p;
  };
  // The face stands nowhere in front of its mean plane: 1 m clear of the foot and crest lines.
  rf.floor_area = band(w0(0) + 1.0, w_front - 0.1);
  rf.top_area = band(w_back + 0.1, w0(o.height_m) - 1.0);
  return rf;
}

}  // namespace pitlab::scenes
