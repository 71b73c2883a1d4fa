// Writes the issue-8 pit epoch pair for peer-tool runs, and scores a peer's transform:
//   pit_pair_tool make N DIR [--no-change] [--registered]   DIR/ref.ply, DIR/mov.ply (float32 PLY, ENU),
//                                   DIR/truth.txt; --no-change samples epoch 0 for both (no
//                                   excavation); --registered leaves mov.ply where it belongs (M3C2)
//   pit_pair_tool error MATRIX.txt  rotation (degrees) and displacement errors (m) of a 4 x 4
//                                   ref_from_mov matrix (whitespace-separated, row-major, or
//                                   pitlab's icp.json)
//   pit_pair_tool volume FILE       net volume (m^3) and its error (%) against the excavation, from
//                                   pitlab's volume.json or CloudCompare's volume report
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <string>

#include "pit_pair.hpp"
#include "pitlab/core/cloud_io.hpp"

int main(int argc, char** argv) {
  using namespace pitlab;
  spdlog::set_default_logger(spdlog::stderr_color_mt("stderr"));
  spdlog::set_level(spdlog::level::warn);
  const std::string mode = argc > 1 ? argv[1] : "";
  bool no_change = false, registered = false, flags_ok = true;
  for (int i = 4; i < argc; ++i) {
    const std::string f = argv[i];
    no_change = no_change || f == "--no-change";
    registered = registered || f == "--registered";
    flags_ok = flags_ok && (f == "--no-change" || f == "--registered");
  }
  if (mode == "make" && argc >= 4 && flags_ok) {
    const int second = no_change ? 0 : 1;  // --no-change: the second cloud samples epoch 0 again
    const std::size_t n = std::stoull(argv[2]);
    const std::filesystem::path dir = argv[3];
    std::filesystem::create_directories(dir);
    // float32 positions: what PCL, Open3D and CloudCompare read natively; the pit is within 400 m
    // of the origin, where float32 keeps 0.03 mm.
    write_cloud(dir / "ref.ply", bench::pit_epoch(0, n, 1, false), {false, true});
    write_cloud(dir / "mov.ply", bench::pit_epoch(second, n, 2, !registered), {false, true});
    std::ofstream t(dir / "truth.txt");
    t << "excavated_m3 " << bench::pit_pair().excavated_m3 << "\n";
    return 0;
  }
  if (mode == "error" && argc == 3) {
    std::ifstream in(argv[2]);
    Eigen::Matrix4d m;
    const std::string path = argv[2];
    if (path.size() > 5 && path.substr(path.size() - 5) == ".json") {  // pitlab's icp.json
      const auto j = nlohmann::json::parse(in);
      for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = j["transform"]["matrix"][i / 4][i % 4].get<double>();
    } else {
      for (int i = 0; i < 16; ++i)
        if (!(in >> m(i / 4, i % 4))) {
          std::cerr << argv[2] << ": not a 4 x 4 matrix\n";
          return 1;
        }
    }
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double s = std::cbrt(r.determinant());
    const Similarity3 t{s, r / s, m.topRightCorner<3, 1>()};
    const bench::TransformError e = bench::transform_error(t);
    std::printf("%.5f %.4f %.4f\n", e.rotation_deg, e.centre_m, e.corner_m);
    return 0;
  }
  if (mode == "volume" && argc == 3) {
    // The net volume of pitlab's volume.json or of a CloudCompare VolumeCalculationReport, and its
    // error against the excavation (the unchanged ground nets to zero).
    std::ifstream in(argv[2]);
    const std::string path = argv[2];
    double net = 0;
    if (path.size() > 5 && path.substr(path.size() - 5) == ".json") {
      net = nlohmann::json::parse(in)["net_m3"].get<double>();
    } else {
      std::string line;
      while (std::getline(in, line))
        if (line.rfind("Volume:", 0) == 0) {
          std::string digits;
          for (char c : line.substr(7))
            if (c != ',' && c != ' ') digits += c;
          net = std::stod(digits);
        }
    }
    const double truth = bench::pit_pair().excavated_m3;
    std::printf("%.1f %.3f\n", net, 100 * (-net / truth - 1));
    return 0;
  }
  std::cerr << "usage: pit_pair_tool make N DIR [--no-change] | error MATRIX.txt | volume FILE\n";
  return 2;
}
