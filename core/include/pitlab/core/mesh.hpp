// Mesh: a triangle surface mesh, CGAL::Surface_mesh over the Epick kernel (float64 points).
// CGAL rather than OpenMesh because the same library gives the AABB trees (ray casting in sim/),
// Polygon Mesh Processing (closedness, volume, self-intersection checks in scenes/) and the 2D
// triangulations (DEM gridding in estimators/) that consume it, with no conversion in between.
// See docs/architecture.md.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <filesystem>

#include "pitlab/core/frame.hpp"

namespace pitlab {

using MeshKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using MeshPoint = MeshKernel::Point_3;
using Mesh = CGAL::Surface_mesh<MeshPoint>;

// A mesh with the frame its vertex coordinates are in.
struct FramedMesh {
  Frame frame;
  Mesh mesh;
};

// Binary little-endian PLY (vertex x y z as double, face vertex_indices), written atomically.
// The frame is recorded in a "comment pitlab_frame ..." header line.
void write_mesh_ply(const std::filesystem::path& path, const FramedMesh& mesh);
// Reads a triangle mesh PLY (ASCII or binary). Throws InputError naming the file.
FramedMesh read_mesh_ply(const std::filesystem::path& path);

}  // namespace pitlab
