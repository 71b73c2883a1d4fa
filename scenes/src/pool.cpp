#include "pitlab/scenes/pool.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "mesh_builder.hpp"

namespace pitlab::scenes {

PoolOptions parse_pool(const ConfigNode& n) {
  PoolOptions o;
  o.length_m = n.get("length_m", o.length_m, Range::positive());
  o.width_m = n.get("width_m", o.width_m, Range::positive());
  o.shallow_depth_m = n.get("shallow_depth_m", o.shallow_depth_m, Range::positive());
  o.deep_depth_m = n.get("deep_depth_m", o.deep_depth_m, Range::positive());
  o.deck_width_m = n.get("deck_width_m", o.deck_width_m, Range::positive());
  o.coping_width_m = n.get("coping_width_m", o.coping_width_m, Range::non_negative());
  o.surround_m = n.get("surround_m", o.surround_m, Range::non_negative());
  o.rotation_deg = n.get("rotation_deg", o.rotation_deg, Range::closed(-180, 180));
  if (o.deep_depth_m < o.shallow_depth_m)
    throw n.error_at("deep_depth_m", fmt::format("depth profile inverted: deep_depth_m {} is less than shallow_depth_m {}",
                                                 o.deep_depth_m, o.shallow_depth_m));
  if (o.coping_width_m >= o.deck_width_m)
    throw n.error_at("coping_width_m", fmt::format("coping ({} m) must be narrower than the deck ({} m)",
                                                   o.coping_width_m, o.deck_width_m));
  n.finish();
  return o;
}

double pool_volume_closed_form(const PoolOptions& o) {
  return o.length_m * o.width_m * 0.5 * (o.shallow_depth_m + o.deep_depth_m);
}

Eigen::Vector2d pool_to_enu(const PoolOptions& o, const Eigen::Vector2d& layout) {
  if (o.rotation_deg == 0.0) return layout;  // exactly: the unrotated scene's files stay as they were
  const double a = o.rotation_deg * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  return {c * layout.x() - s * layout.y(), s * layout.x() + c * layout.y()};
}

Mesh make_pool_solid(const PoolOptions& o, double base_depth_m) {
  const double hx = o.length_m / 2, hy = o.width_m / 2, m = o.deck_width_m, s = o.surround_m;
  // Grid lines: surround, deck, basin, deck, surround (the surround cells collapse when s = 0).
  const bool ring = s > 0;
  std::vector<double> xs{-hx - m, -hx, hx, hx + m}, ys{-hy - m, -hy, hy, hy + m};
  if (ring) {
    xs.insert(xs.begin(), -hx - m - s), xs.push_back(hx + m + s);
    ys.insert(ys.begin(), -hy - m - s), ys.push_back(hy + m + s);
  }
  const int n = static_cast<int>(xs.size()), lo = ring ? 1 : 0;  // lo: first deck line
  const double zb = -(o.deep_depth_m + base_depth_m);
  auto depth = [&](double x) { return o.shallow_depth_m + (o.deep_depth_m - o.shallow_depth_m) * (x + hx) / o.length_m; };

  MeshBuilder b;
  std::vector<std::vector<MeshBuilder::Index>> top(static_cast<std::size_t>(n), std::vector<MeshBuilder::Index>(static_cast<std::size_t>(n)));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) top[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = b.vertex({xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)], 0.0});
  auto t = [&](int i, int j) { return top[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]; };
  const int b0 = lo + 1, b1 = lo + 2;  // the basin's grid lines
  MeshBuilder::Index floor[2][2], base[2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const double x = xs[static_cast<std::size_t>(b0 + i)], y = ys[static_cast<std::size_t>(b0 + j)];
      floor[i][j] = b.vertex({x, y, -depth(x)});
      base[i][j] = b.vertex({xs[static_cast<std::size_t>(i * (n - 1))], ys[static_cast<std::size_t>(j * (n - 1))], zb});
    }

  const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1), east(1, 0, 0), west(-1, 0, 0), north(0, 1, 0), south(0, -1, 0);
  // Top: every grid cell but the basin; deck cells inside the deck outline, ground outside it.
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      if (i == b0 && j == b0) continue;
      const bool deck = i >= lo && i < lo + 3 && j >= lo && j < lo + 3;
      b.polygon({t(i, j), t(i + 1, j), t(i + 1, j + 1), t(i, j + 1)}, up, deck ? Material::Deck : Material::Lawn);
    }
  // Basin: outward normals of the solid point into the cavity.
  b.polygon({floor[0][0], floor[1][0], floor[1][1], floor[0][1]}, up, Material::PoolTile);
  b.polygon({t(b0, b0), t(b0, b1), floor[0][1], floor[0][0]}, east, Material::PoolTile);   // shallow end wall
  b.polygon({t(b1, b0), t(b1, b1), floor[1][1], floor[1][0]}, west, Material::PoolTile);   // deep end wall
  b.polygon({t(b0, b0), t(b1, b0), floor[1][0], floor[0][0]}, north, Material::PoolTile);  // south side wall
  b.polygon({t(b0, b1), t(b1, b1), floor[1][1], floor[0][1]}, south, Material::PoolTile);  // north side wall
  // Skirts and base close the solid.
  std::vector<MeshBuilder::Index> s_side{base[0][0]}, n_side{base[0][1]}, w_side{base[0][0]}, e_side{base[1][0]};
  for (int i = 0; i < n; ++i) s_side.push_back(t(i, 0)), n_side.push_back(t(i, n - 1));
  for (int j = 0; j < n; ++j) w_side.push_back(t(0, j)), e_side.push_back(t(n - 1, j));
  s_side.push_back(base[1][0]), n_side.push_back(base[1][1]), w_side.push_back(base[0][1]), e_side.push_back(base[1][1]);
  b.polygon(s_side, south, Material::Hidden);
  b.polygon(n_side, north, Material::Hidden);
  b.polygon(w_side, west, Material::Hidden);
  b.polygon(e_side, east, Material::Hidden);
  b.polygon({base[0][0], base[1][0], base[1][1], base[0][1]}, down, Material::Hidden);
  Mesh solid = b.take();
  if (o.rotation_deg != 0.0)
    for (const auto v : solid.vertices()) {
      const MeshPoint q = solid.point(v);
      const Eigen::Vector2d r = pool_to_enu(o, {q.x(), q.y()});
      solid.point(v) = MeshPoint(r.x(), r.y(), q.z());
    }
  return solid;
}

namespace {
Polygon rectangle(const PoolOptions& o, double hx, double hy, const Frame& frame) {
  Polygon p;
  p.frame = frame;
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy), Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy)})
    p.outer.push_back(pool_to_enu(o, c));
  return p;
}
}  // namespace

Polygon pool_deck_outline(const PoolOptions& o, const Frame& frame) {
  return rectangle(o, o.length_m / 2 + o.deck_width_m, o.width_m / 2 + o.deck_width_m, frame);
}

Polygon pool_basin_outline(const PoolOptions& o, const Frame& frame) {
  return rectangle(o, o.length_m / 2, o.width_m / 2, frame);
}

}  // namespace pitlab::scenes
