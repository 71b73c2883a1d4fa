// Surface materials of scene meshes: each face carries one (property map "f:material"), and the
// POV-Ray export gives each its texture.
#pragma once

#include <cstdint>

#include "pitlab/core/mesh.hpp"

namespace pitlab::scenes {

enum class Material : std::uint8_t {
  Ground = 0,  // natural ground: multi-scale gravel and soil
  Deck,        // pool surround: concrete slabs, with the coping band near the basin edge
  PoolTile,    // basin walls and floor: glazed tiles with grout lines
  Hidden,      // skirts and base that close the solid; never seen from the air
  BenchFace,   // pit faces: rock with horizontal strata
  Berm,        // pit berms and floor: compacted gravel
  Spoil,       // dumped or slid material: loose, darker, coarse
  Road,        // haul ramp surface: graded fines with wheel ruts
  Lawn,        // grass around a pool: one built-in granite pattern, cheap to render over large areas
};

inline Mesh::Property_map<Mesh::Face_index, Material> material_map(Mesh& mesh) {
  return mesh.add_property_map<Mesh::Face_index, Material>("f:material", Material::Ground).first;
}

}  // namespace pitlab::scenes
