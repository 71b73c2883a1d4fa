#include <CGAL/IO/PLY.h>

#include <cstdio>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/mesh.hpp"
#include "pitlab/core/ply.hpp"

namespace pitlab {
namespace fs = std::filesystem;

void write_mesh_ply(const fs::path& path, const FramedMesh& m) {
  const Mesh& mesh = m.mesh;
  std::vector<std::uint32_t> index(mesh.num_vertices());  // used and removed vertex slots
  std::string header = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment pitlab_frame {}\nelement vertex {}\nproperty double x\n"
      "property double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
      m.frame.to_string(), mesh.number_of_vertices(), mesh.number_of_faces());
  std::vector<unsigned char> buf;
  buf.insert(buf.end(), header.begin(), header.end());
  std::uint32_t k = 0;
  for (auto v : mesh.vertices()) {
    index[v.idx()] = k++;
    const auto& p = mesh.point(v);
    const double xyz[3] = {p.x(), p.y(), p.z()};
    const auto* b = reinterpret_cast<const unsigned char*>(xyz);
    buf.insert(buf.end(), b, b + sizeof xyz);
  }
  for (auto f : mesh.faces()) {
    std::vector<std::int32_t> ids;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) ids.push_back(static_cast<std::int32_t>(index[v.idx()]));
    if (ids.size() > 255) throw Error(fmt::format("{}: face with {} vertices cannot be written", path.string(), ids.size()));
    buf.push_back(static_cast<unsigned char>(ids.size()));
    const auto* b = reinterpret_cast<const unsigned char*>(ids.data());
    buf.insert(buf.end(), b, b + ids.size() * sizeof(std::int32_t));
  }
  write_text_atomically(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

FramedMesh read_mesh_ply(const fs::path& path) {
  const PlyHeader header = read_ply_header(path);  // also reports a missing or non-PLY file
  // CGAL's reader trusts the file; pitlab's checks the counts, the values and every face's vertex
  // indices against the vertex count first (a point cloud read that is discarded).
  read_ply(path);
  FramedMesh out;
  for (const auto& c : header.comments)
    if (c.starts_with("pitlab_frame ")) out.frame = Frame::parse(c.substr(13), {path.string(), 0, 0, "comment pitlab_frame"});
  std::ifstream in(path, std::ios::binary);
  if (!CGAL::IO::read_PLY(in, out.mesh) || out.mesh.is_empty())
    throw InputError({path.string()}, "not a readable triangle mesh (vertex and face elements expected)");
  return out;
}

}  // namespace pitlab
