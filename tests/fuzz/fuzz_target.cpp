// libFuzzer targets for pitlab's parsers (issue 28), one executable per parser: this file compiled
// with PITLAB_FUZZ_TARGET set to one of the names below (tests/fuzz/CMakeLists.txt). Each input is
// written to a file with the extension its reader expects (the readers take paths, as the CLI
// does) and read; pitlab::Error (InputError) is the expected answer to a malformed file. Anything
// else escapes: another exception, a crash, or what AddressSanitizer or UBSan find is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "pitlab/core/bundler_io.hpp"
#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/image_list.hpp"
#include "pitlab/core/las.hpp"
#include "pitlab/core/log.hpp"
#include "pitlab/core/metashape_io.hpp"
#include "pitlab/core/odm_io.hpp"
#include "pitlab/core/opensfm_io.hpp"
#include "pitlab/core/ply.hpp"
#include "pitlab/core/polygon_io.hpp"
#include "pitlab/validation/gates.hpp"
#if defined(PITLAB_FUZZ_helmert_pairs)
#include "pitlab/estimators/helmert_io.hpp"  // compiled into this target alone (tests/fuzz/CMakeLists.txt)
#endif

namespace fs = std::filesystem;

namespace {

// One folder per fuzzing process for the parsers that read files, removed when the process ends
// normally (libFuzzer exits through exit(); a crash leaves it beside the finding).
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("pitlab-fuzz-" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const fs::path& scratch() {
  static const Scratch s;
  return s.dir;
}

fs::path write(std::string_view name, std::string_view bytes) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

// A YAML document walked through ConfigNode as every binder walks it: each key read as each type
// and each child visited, so that the typed getters meet every kind of node.
void walk(const pitlab::ConfigNode& n, int depth) {
  if (depth > 8) return;
  for (const std::string& key : n.keys()) {
    try { (void)n.require<double>(key); } catch (const pitlab::Error&) {}
    try { (void)n.require<std::int64_t>(key); } catch (const pitlab::Error&) {}
    try { (void)n.require<bool>(key); } catch (const pitlab::Error&) {}
    try { (void)n.require<pitlab::Frame>(key); } catch (const pitlab::Error&) {}
    try { (void)n.list<double>(key); } catch (const pitlab::Error&) {}
    try { (void)n.table<double>(key, 2); } catch (const pitlab::Error&) {}
    try {
      if (const auto c = n.child(key)) walk(*c, depth + 1);
    } catch (const pitlab::Error&) {}
    try {
      for (const auto& c : n.children(key)) walk(c, depth + 1);
    } catch (const pitlab::Error&) {}
  }
  try { n.finish(); } catch (const pitlab::Error&) {}
}

void run(std::string_view in) {
#if defined(PITLAB_FUZZ_ply)
  pitlab::read_ply(write("input.ply", in));
#elif defined(PITLAB_FUZZ_las)
  pitlab::read_las(write("input.las", in));
#elif defined(PITLAB_FUZZ_cloud_csv)
  pitlab::read_cloud(write("input.csv", in));
#elif defined(PITLAB_FUZZ_cloud_xyz)
  pitlab::read_cloud(write("input.xyz", in));
#elif defined(PITLAB_FUZZ_gcp_csv)
  pitlab::read_gcp_csv(write("input.csv", in));
#elif defined(PITLAB_FUZZ_polygon_csv)
  pitlab::read_polygon(write("input.csv", in));
#elif defined(PITLAB_FUZZ_polygon_geojson)
  pitlab::read_polygon(write("input.geojson", in));
#elif defined(PITLAB_FUZZ_image_list)
  pitlab::read_image_list(write("images.csv", in));
#elif defined(PITLAB_FUZZ_colmap)
  // The three files of a text model, separated in the input by a form feed.
  const fs::path dir = scratch() / "model";
  fs::create_directories(dir);
  const char* names[] = {"cameras.txt", "images.txt", "points3D.txt"};
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? std::min(in.find('\f', start), in.size()) : in.size();
    std::ofstream(dir / names[k], std::ios::binary).write(in.data() + start, static_cast<std::streamsize>(end - start));
    start = std::min(end + 1, in.size());
  }
  pitlab::read_colmap_text(dir);
#elif defined(PITLAB_FUZZ_bundler)
  // bundle.out and its list.txt, separated by a form feed.
  const std::size_t cut = std::min(in.find('\f'), in.size());
  pitlab::read_bundler(write("bundle.out", in.substr(0, cut)), write("list.txt", cut < in.size() ? in.substr(cut + 1) : std::string_view()));
#elif defined(PITLAB_FUZZ_opensfm)
  // reconstruction.json and its tracks.csv, separated by a form feed.
  const std::size_t cut = std::min(in.find('\f'), in.size());
  pitlab::read_opensfm(write("reconstruction.json", in.substr(0, cut)), write("tracks.csv", cut < in.size() ? in.substr(cut + 1) : std::string_view()));
#elif defined(PITLAB_FUZZ_metashape)
  pitlab::read_metashape_xml(write("cameras.xml", in));
#elif defined(PITLAB_FUZZ_helmert_pairs)
  pitlab::estimators::read_point_pairs(write("pairs.csv", in));
#elif defined(PITLAB_FUZZ_odm_coords)
  pitlab::read_odm_coords(write("coords.txt", in));
#elif defined(PITLAB_FUZZ_yaml)
  walk(pitlab::ConfigNode::parse(std::string(in), "input.yaml"), 0);
#elif defined(PITLAB_FUZZ_gates)
  // A gates file and a record, separated by a form feed: read, checked and compared as pitlab gate does.
  const std::size_t cut = std::min(in.find('\f'), in.size());
  const auto gates = pitlab::validation::read_gates(write("gates.yaml", in.substr(0, cut)));
  const nlohmann::json record = pitlab::read_json(write("record.json", cut < in.size() ? in.substr(cut + 1) : std::string_view()));
  pitlab::validation::check_record_schema(record, "record.json");
  (void)pitlab::validation::check_gates(record, gates);
#else
#error "PITLAB_FUZZ_<target> not set"
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = [] {
    pitlab::setup_logging("off");
    return true;
  }();
  (void)quiet;
  try {
    run(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const pitlab::Error&) {
    // the expected answer to a malformed input
  }
  return 0;
}
