#include "pitlab/scenes/povray.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numbers>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/quote.hpp"
#include "pitlab/scenes/material.hpp"
#include "pitlab/scenes/sun.hpp"
#include "pitlab/scenes/surface.hpp"

namespace pitlab::scenes {
namespace fs = std::filesystem;
namespace {

// Textures are multi-scale on purpose: feature matchers need contrast at the GSD (0.01-0.1 m) and
// at the scale of an image footprint, or a survey of the scene would fail for lack of texture.
constexpr const char* kTextures = R"(// Textures (pitlab): multi-scale so that feature matching works at survey GSDs. Each is a sum
// of noise patterns at the grain (cm), element (tile, slab) and blotch (m) scales, stretched by a
// steep colour map so that the sum keeps its contrast. PitlabTextureScale (the scene's
// texture_scale) multiplies every scale, for surveys whose pixels are far larger than the grain.
#declare PitlabFGrain = function { pigment { granite color_map { [0 rgb 0] [1 rgb 1] } scale 0.05 * PitlabTextureScale } }
#declare PitlabFFine = function { pigment { granite color_map { [0 rgb 0] [1 rgb 1] } scale 0.015 * PitlabTextureScale } }
#declare PitlabFBlotch = function { pigment { bozo color_map { [0 rgb 0] [1 rgb 1] } scale 0.6 * PitlabTextureScale } }
#declare PitlabFSlab = function { pigment { cells color_map { [0 rgb 0] [1 rgb 1] } scale 1.25 * PitlabTextureScale } }
#declare PitlabFTile = function { pigment { cells color_map { [0 rgb 0] [1 rgb 1] } scale 0.25 * PitlabTextureScale } }
#declare PitlabFStone = function { pigment { crackle color_map { [0 rgb 0] [1 rgb 1] } scale 0.3 * PitlabTextureScale } }
// Blast rubble and boulders on the pit's surfaces: sharp-edged blocks of random grey, 0.8 m
// across, the contrast a UAV survey of a pit matches at 5-20 cm pixels, where the grain has
// averaged out.
#declare PitlabFRubble = function { pigment { cells color_map { [0 rgb 0] [1 rgb 1] } scale 0.8 * PitlabTextureScale } }
#declare PitlabConcretePigment = pigment {
  function { 0.45 * PitlabFGrain(x, y, z).gray + 0.3 * PitlabFFine(x, y, z).gray + 0.15 * PitlabFSlab(x, y, z).gray
             + 0.1 * PitlabFBlotch(x, y, z).gray }
  color_map { [0.3 rgb 0.15] [0.5 rgb 0.55] [0.7 rgb 0.95] }
}
#declare PitlabCopingPigment = pigment {
  function { 0.45 * PitlabFGrain(x, y, z).gray + 0.25 * PitlabFFine(x, y, z).gray + 0.3 * PitlabFStone(x, y, z).gray }
  color_map { [0.3 rgb <0.45, 0.40, 0.32>] [0.7 rgb <0.98, 0.96, 0.90>] }
}
#declare PitlabTilePigment = pigment {
  function { 0.55 * PitlabFTile(x, y, z).gray + 0.25 * PitlabFFine(x, y, z).gray + 0.2 * PitlabFBlotch(x, y, z).gray }
  color_map { [0.15 rgb <0.05, 0.30, 0.50>] [0.5 rgb <0.30, 0.62, 0.80>] [0.85 rgb <0.85, 0.95, 0.98>] }
}
#declare PitlabGroundPigment = pigment {
  function { 0.3 * PitlabFGrain(x, y, z).gray + 0.2 * PitlabFFine(x, y, z).gray + 0.15 * PitlabFStone(x, y, z).gray
             + 0.1 * PitlabFBlotch(x, y, z).gray + 0.25 * PitlabFRubble(x, y, z).gray }
  color_map { [0.3 rgb <0.15, 0.12, 0.08>] [0.5 rgb <0.50, 0.43, 0.32>] [0.7 rgb <0.90, 0.83, 0.68>] }
}
// Bench faces: horizontal strata (bands 0.3-2 m thick, slightly wavy) over rock grain.
#declare PitlabFStrata = function { pigment { gradient y turbulence 0.15 color_map { [0 rgb 0] [0.3 rgb 0.8] [0.45 rgb 0.35]
  [0.7 rgb 1] [1 rgb 0] } scale 2.2 * PitlabTextureScale } }
#declare PitlabFacePigment = pigment {
  function { 0.35 * PitlabFStrata(x, y, z).gray + 0.2 * PitlabFGrain(x, y, z).gray + 0.15 * PitlabFFine(x, y, z).gray
             + 0.3 * PitlabFRubble(x, y, z).gray }
  color_map { [0.25 rgb <0.30, 0.22, 0.16>] [0.5 rgb <0.62, 0.50, 0.38>] [0.75 rgb <0.88, 0.80, 0.66>] }
}
#declare PitlabBermPigment = pigment {
  function { 0.25 * PitlabFGrain(x, y, z).gray + 0.2 * PitlabFFine(x, y, z).gray + 0.2 * PitlabFStone(x, y, z).gray
             + 0.35 * PitlabFRubble(x, y, z).gray }
  color_map { [0.3 rgb <0.30, 0.28, 0.24>] [0.5 rgb <0.58, 0.55, 0.48>] [0.7 rgb <0.90, 0.87, 0.80>] }
}
#declare PitlabFinish = finish { diffuse 0.85 ambient 0.12 }
#declare PitlabTileTexture = texture { pigment { PitlabTilePigment } finish { PitlabFinish } }
#declare PitlabGroundTexture = texture { pigment { PitlabGroundPigment } finish { PitlabFinish } }
#declare PitlabFaceTexture = texture { pigment { PitlabFacePigment } finish { PitlabFinish } }
#declare PitlabBermTexture = texture { pigment { PitlabBermPigment } finish { PitlabFinish } }
#declare PitlabSpoilPigment = pigment {
  function { 0.35 * PitlabFStone(x, y, z).gray + 0.2 * PitlabFGrain(x, y, z).gray + 0.15 * PitlabFFine(x, y, z).gray
             + 0.3 * PitlabFRubble(x, y, z).gray }
  color_map { [0.3 rgb <0.18, 0.15, 0.12>] [0.5 rgb <0.42, 0.36, 0.28>] [0.7 rgb <0.75, 0.68, 0.55>] }
}
#declare PitlabSpoilTexture = texture { pigment { PitlabSpoilPigment } finish { PitlabFinish } }
#declare PitlabRoadPigment = pigment {
  function { 0.45 * PitlabFGrain(x, y, z).gray + 0.3 * PitlabFFine(x, y, z).gray + 0.25 * PitlabFRubble(x, y, z).gray }
  color_map { [0.3 rgb <0.45, 0.40, 0.34>] [0.5 rgb <0.62, 0.57, 0.49>] [0.7 rgb <0.80, 0.76, 0.68>] }
}
#declare PitlabRoadTexture = texture { pigment { PitlabRoadPigment } finish { PitlabFinish } }
// Lawn: one turbulent noise (clumps of 0.1-0.5 m), cheap to evaluate and smooth at the pixel scale
// of survey GSDs, so adaptive anti-aliasing does not supersample it (a fine granite did, at 8x the
// render time) while SIFT finds more features in it than on the deck.
#declare PitlabLawnTexture = texture {
  pigment { bozo turbulence 0.5 octaves 3 color_map { [0.2 rgb <0.10, 0.20, 0.06>] [0.5 rgb <0.30, 0.45, 0.18>]
            [0.8 rgb <0.62, 0.70, 0.38>] } scale 0.4 * PitlabTextureScale }
  finish { PitlabFinish }
}
)";

const char* texture_name(Material m) {
  switch (m) {
    case Material::Deck: return "PitlabDeckTexture";
    case Material::PoolTile: return "PitlabTileTexture";
    case Material::BenchFace: return "PitlabFaceTexture";
    case Material::Berm: return "PitlabBermTexture";
    case Material::Spoil: return "PitlabSpoilTexture";
    case Material::Road: return "PitlabRoadTexture";
    case Material::Lawn: return "PitlabLawnTexture";
    case Material::Ground:
    case Material::Hidden: return "PitlabGroundTexture";
  }
  return "PitlabGroundTexture";
}

// The middle of each texture's colour map above: what a texture-poor version fades to.
const char* mean_colour(Material m) {
  switch (m) {
    case Material::Deck: return "<0.55, 0.55, 0.55>";
    case Material::PoolTile: return "<0.30, 0.62, 0.80>";
    case Material::BenchFace: return "<0.62, 0.50, 0.38>";
    case Material::Berm: return "<0.58, 0.55, 0.48>";
    case Material::Spoil: return "<0.42, 0.36, 0.28>";
    case Material::Road: return "<0.62, 0.57, 0.49>";
    case Material::Lawn: return "<0.30, 0.45, 0.18>";
    case Material::Ground:
    case Material::Hidden: return "<0.50, 0.43, 0.32>";
  }
  return "<0.5, 0.5, 0.5>";
}

std::string vec(const Eigen::Vector3d& enu) {
  const Eigen::Vector3d p = pov_from_enu(enu);
  return fmt::format("<{}, {}, {}>", p.x(), p.y(), p.z());
}

void append_mesh2(std::string& out, const Mesh& mesh, Material material) {
  const auto [mat, has_materials] = mesh.property_map<Mesh::Face_index, Material>("f:material");
  std::map<std::uint32_t, std::uint32_t> local;
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (auto f : mesh.faces()) {
    if ((has_materials ? mat[f] : Material::Ground) != material) continue;
    std::array<std::uint32_t, 3> tri{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      tri[static_cast<std::size_t>(k++)] = local.try_emplace(v.idx(), static_cast<std::uint32_t>(local.size())).first->second;
    faces.push_back(tri);
  }
  if (faces.empty()) return;
  std::vector<std::uint32_t> order(local.size());
  for (const auto& [global, l] : local) order[l] = global;
  out += fmt::format("  mesh2 {{\n    vertex_vectors {{ {}", order.size());
  for (std::uint32_t g : order) {
    const auto& p = mesh.point(Mesh::Vertex_index(g));
    out += ",\n      " + vec({p.x(), p.y(), p.z()});
  }
  out += fmt::format("\n    }}\n    face_indices {{ {}", faces.size());
  for (const auto& t : faces) out += fmt::format(",\n      <{}, {}, {}>", t[0], t[1], t[2]);
  out += fmt::format("\n    }}\n    texture {{ {} }}\n  }}\n", texture_name(material));
}

}  // namespace

OrthoView ortho_view_of(const BuiltScene& s, double cell_m) {
  const auto [lo, hi] = bounds_of(s.extent.outer);
  OrthoView v;
  v.width_px = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m));
  v.height_px = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m));
  v.width_m = v.width_px * cell_m;
  v.height_m = v.height_px * cell_m;
  v.centre = (lo + hi) / 2;
  return v;
}

Eigen::Vector2d ortho_pixel(const OrthoView& v, const Eigen::Vector3d& enu) {
  const double col = (enu.x() - (v.centre.x() - v.width_m / 2)) / v.width_m * v.width_px;
  const double row = ((v.centre.y() + v.height_m / 2) - enu.y()) / v.height_m * v.height_px;
  return {col - 0.5, row - 0.5};  // POV-Ray's pixel centres are at +0.5
}

std::string povray_scene(const BuiltScene& s) { return povray_scene(s, s.ground.mesh); }

std::string povray_scene(const BuiltScene& s, const Mesh& ground) {
  std::string out = fmt::format(
      "// pitlab scene '{}' ({}), frame {}\n// Axes: ENU (e, n, u) is written as POV <e, u, n>; see scenes/povray.hpp.\n"
      "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 ambient_light rgb 1 }}\n\n",
      s.spec.name, s.spec.kind, s.frame.to_string());
  out += fmt::format("#declare PitlabTextureScale = {};\n", s.spec.texture_scale);
  out += kTextures;
  if (s.spec.kind == "pool") {
    // The coping: a stone band of coping_width_m around the basin edge, drawn on the deck.
    const auto& p = s.spec.pool;
    const double cx = p.length_m / 2 + p.coping_width_m, cy = p.width_m / 2 + p.coping_width_m;
    out += fmt::format(
        "#declare PitlabDeckTexture = texture {{\n  pigment {{ object {{ box {{ <{}, -10, {}>, <{}, 10, {}> }}\n"
        "    pigment {{ PitlabConcretePigment }} pigment {{ PitlabCopingPigment }} }} }}\n  finish {{ PitlabFinish }}\n}}\n",
        -cx, -cy, cx, cy);
  } else {
    out += "#declare PitlabDeckTexture = texture { pigment { PitlabConcretePigment } finish { PitlabFinish } }\n";
  }
  // Texture-poor surfaces: the texture averaged with its mean colour (the middle of its colour
  // map), keeping `contrast` of its variation.
  for (Material m : s.spec.low_texture) {
    const std::string name = texture_name(m);
    out += fmt::format("#declare {0}Rich = {0};\n#declare {0} = texture {{ average texture_map {{\n"
                       "  [{1} pigment {{ rgb {2} }} finish {{ PitlabFinish }}]\n  [{3} {0}Rich] }} }}\n",
                       name, 1.0 - s.spec.low_texture_contrast, mean_colour(m), s.spec.low_texture_contrast);
  }
  out += "\n#declare PitlabGround = union {\n";
  for (Material m : {Material::Deck, Material::PoolTile, Material::Ground, Material::Hidden, Material::BenchFace, Material::Berm,
                     Material::Spoil, Material::Road, Material::Lawn})
    append_mesh2(out, ground, m);
  out += "}\n\n";
  // Targets: 2 mm thick discs with a 2 x 2 checkerboard whose centre cross is the surveyed point.
  out += fmt::format(
      "#declare PitlabTarget = cylinder {{ <0, 0, 0>, <0, 0.002, 0>, {}\n"
      "  pigment {{ checker rgb 0.03, rgb 0.97 scale {} }} finish {{ diffuse 0.9 ambient 0.15 }} }}\n",
      s.spec.targets.size_m / 2, s.spec.targets.size_m / 2);
  // Each disc lies in the ground's tangent plane at the target's surveyed centre, which
  // target_disc raised so that no crease of the mesh cuts it (scenes/targets.hpp).
  out += "#declare PitlabTargets = union {\n";
  const SurfaceSampler surface(ground);
  for (const auto& g : s.targets.points) {
    const auto disc = target_disc(surface, g.position.head<2>(), s.spec.targets.size_m / 2);
    const Eigen::Vector3d n = disc ? disc->normal : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d t1 = Eigen::Vector3d::UnitY().cross(n).normalized(), t2 = n.cross(t1);
    // POV's matrix maps local (x, y, z) to x * row1 + y * row2 + z * row3 + row4; local y is the axis.
    const Eigen::Vector3d a = pov_from_enu(t1), b = pov_from_enu(n), c = pov_from_enu(t2), p = pov_from_enu(g.position);
    out += fmt::format("  object {{ PitlabTarget matrix <{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}> }}  // {} ({})\n", a.x(),
                       a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(), p.x(), p.y(), p.z(), g.id, to_string(g.role));
  }
  out += "}\n\nobject { PitlabGround }\nobject { PitlabTargets }\n\n";
  // Movers (haul trucks): each at its place at PitlabTime, which a render of image k declares as
  // the image's time (sim/render.hpp); 0 in a plain render of the include. A mover shuttles: s =
  // (t v + phase v) mod 2L along its track, at s or 2L - s from `from`, its height interpolated
  // between the ground's at both ends.
  if (!s.spec.movers.empty()) {
    out += "#ifndef (PitlabTime) #declare PitlabTime = 0; #end\n"
           "#declare PitlabTruck = union {\n"
           "  box { <-0.45, 0, -0.45>, <0.45, 0.15, 0.45> pigment { rgb 0.05 } }\n"
           "  box { <-0.5, 0.15, -0.5>, <0.5, 1, 0.5> pigment { granite color_map { [0 rgb <0.75, 0.55, 0.05>] [1 rgb <0.98, 0.80, 0.12>] } scale 0.05 } }\n"
           "  finish { diffuse 0.8 ambient 0.1 }\n}\n";
    for (std::size_t i = 0; i < s.spec.movers.size(); ++i) {
      const auto& m = s.spec.movers[i];
      const double length = (m.to - m.from).norm();
      const Eigen::Vector2d d2 = (m.to - m.from) / length;
      const Eigen::Vector3d d(d2.x(), d2.y(), 0.0), up(0, 0, 1), side = up.cross(d);
      const double z0 = surface.height(m.from.x(), m.from.y()).value_or(0.0), z1 = surface.height(m.to.x(), m.to.y()).value_or(0.0);
      const Eigen::Vector3d a = pov_from_enu(d), b = pov_from_enu(up), c = pov_from_enu(side);
      out += fmt::format("#declare PitlabMover{0}S = mod((PitlabTime + {1}) * {2}, {3});\n"
                         "#declare PitlabMover{0}U = select(PitlabMover{0}S - {4}, PitlabMover{0}S, {3} - PitlabMover{0}S) / {4};\n",
                         i, m.phase_s, m.speed_mps, 2 * length, length);
      out += fmt::format("object {{ PitlabTruck scale <{}, {}, {}> matrix <{}, {}, {}, {}, {}, {}, {}, {}, {}, 0, 0, 0>\n"
                         "  translate <{} + {} * PitlabMover{}U, {} + {} * PitlabMover{}U, {} + {} * PitlabMover{}U> }}\n",
                         m.size_m.x(), m.size_m.z(), m.size_m.y(), a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(),
                         m.from.x(), m.to.x() - m.from.x(), i, z0, z1 - z0, i, m.from.y(), m.to.y() - m.from.y(), i);
    }
    out += "\n";
  }
  // The sun: a parallel light from the configured azimuth (clockwise from north) and elevation,
  // unless a render declares its own direction (PitlabSunDirection: the sun at the image's time).
  out += fmt::format("#ifndef (PitlabSunDirection) #declare PitlabSunDirection = {}; #end\n",
                     vec(enu_direction(s.spec.sun.azimuth_deg, s.spec.sun.elevation_deg)));
  out += "light_source { 10000 * PitlabSunDirection rgb 1.0 parallel point_at <0, 0, 0> }\n";
  out += "sky_sphere { pigment { gradient y color_map { [0 rgb <0.85, 0.88, 0.92>] [1 rgb <0.35, 0.52, 0.85>] } } }\n";
  return out;
}

std::string povray_ortho_camera(const OrthoView& v, const std::string& include_file) {
  return fmt::format(
      "// Orthographic map view straight down: image right = east, image up = north.\n"
      "// Render: povray +I<this file> +W{} +H{} +A0.1 +AM2 -D\n#version 3.7;\n#include {}\n"
      "camera {{\n  orthographic\n  location <{}, 1000, {}>\n  right <{}, 0, 0>\n  up <0, 0, {}>\n"
      "  direction <0, -1, 0>\n}}\n",
      v.width_px, v.height_px, povray_string(include_file), v.centre.x(), v.centre.y(), v.width_m, v.height_m);
}

std::string povray_preview(const BuiltScene& s) {
  OrthoView v = ortho_view_of(s, 0.05);
  if (v.width_px > 4000 || v.height_px > 4000) v = ortho_view_of(s, std::max(v.width_m, v.height_m) / 4000);
  return povray_ortho_camera(v, "scene.inc");
}

PovFiles write_povray(const BuiltScene& s, const fs::path& dir) {
  PovFiles f{dir / "scene.inc", dir / "preview.pov"};
  write_text_atomically(f.include, povray_scene(s));
  write_text_atomically(f.preview, povray_preview(s));
  return f;
}

}  // namespace pitlab::scenes
