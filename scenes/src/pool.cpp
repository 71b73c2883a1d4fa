#include "pitlab/scenes/pool.hpp"

#include <fmt/format.h>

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

Mesh make_pool_solid(const PoolOptions& o, double base_depth_m) {
  const double hx = o.length_m / 2, hy = o.width_m / 2, m = o.deck_width_m;
  const double xs[4] = {-hx - m, -hx, hx, hx + m};
  const double ys[4] = {-hy - m, -hy, hy, hy + m};
  const double zb = -(o.deep_depth_m + base_depth_m);
  auto depth = [&](double x) { return o.shallow_depth_m + (o.deep_depth_m - o.shallow_depth_m) * (x + hx) / o.length_m; };

  MeshBuilder b;
  MeshBuilder::Index top[4][4], floor[4][4], base[2][2];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) top[i][j] = b.vertex({xs[i], ys[j], 0.0});
  for (int i = 1; i < 3; ++i)
    for (int j = 1; j < 3; ++j) floor[i][j] = b.vertex({xs[i], ys[j], -depth(xs[i])});
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) base[i][j] = b.vertex({xs[3 * i], ys[3 * j], zb});

  const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1), east(1, 0, 0), west(-1, 0, 0), north(0, 1, 0), south(0, -1, 0);
  // Deck: the 3 x 3 grid of cells minus the centre one (the basin).
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != 1 || j != 1) b.polygon({top[i][j], top[i + 1][j], top[i + 1][j + 1], top[i][j + 1]}, up, Material::Deck);
  // Basin: outward normals of the solid point into the cavity.
  b.polygon({floor[1][1], floor[2][1], floor[2][2], floor[1][2]}, up, Material::PoolTile);
  b.polygon({top[1][1], top[1][2], floor[1][2], floor[1][1]}, east, Material::PoolTile);   // shallow end wall
  b.polygon({top[2][1], top[2][2], floor[2][2], floor[2][1]}, west, Material::PoolTile);   // deep end wall
  b.polygon({top[1][1], top[2][1], floor[2][1], floor[1][1]}, north, Material::PoolTile);  // south side wall
  b.polygon({top[1][2], top[2][2], floor[2][2], floor[1][2]}, south, Material::PoolTile);  // north side wall
  // Skirts and base close the solid.
  b.polygon({base[0][0], top[0][0], top[1][0], top[2][0], top[3][0], base[1][0]}, south, Material::Hidden);
  b.polygon({base[0][1], top[0][3], top[1][3], top[2][3], top[3][3], base[1][1]}, north, Material::Hidden);
  b.polygon({base[0][0], top[0][0], top[0][1], top[0][2], top[0][3], base[0][1]}, west, Material::Hidden);
  b.polygon({base[1][0], top[3][0], top[3][1], top[3][2], top[3][3], base[1][1]}, east, Material::Hidden);
  b.polygon({base[0][0], base[1][0], base[1][1], base[0][1]}, down, Material::Hidden);
  return b.take();
}

namespace {
Polygon rectangle(double hx, double hy, const Frame& frame) {
  Polygon p;
  p.frame = frame;
  p.outer = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  return p;
}
}  // namespace

Polygon pool_deck_outline(const PoolOptions& o, const Frame& frame) {
  return rectangle(o.length_m / 2 + o.deck_width_m, o.width_m / 2 + o.deck_width_m, frame);
}

Polygon pool_basin_outline(const PoolOptions& o, const Frame& frame) {
  return rectangle(o.length_m / 2, o.width_m / 2, frame);
}

}  // namespace pitlab::scenes
