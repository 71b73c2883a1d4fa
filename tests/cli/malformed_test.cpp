// Issue 28: a table of malformed inputs, one per row, across every parser a user's file reaches
// through the pitlab executable. Each row writes its input into a folder of its own, runs one
// command on it and expects what pitlab promises for bad input: exit 1, one line on stderr that
// names the file (and, where the row says, the line or field), and nothing written. A row that
// exits 0 is malformed input accepted: the defect this test exists to catch.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "../core/test_util.hpp"
#include "run_pitlab.hpp"

namespace pitlab {
namespace {
namespace fs = std::filesystem;
using test::TempDir;

struct Case {
  std::string id;           // also the row's folder
  std::string file;         // the malformed input's name
  std::string content;      // its bytes
  std::string command;      // {f}: the input, {o}: an output path in the row's folder, {d}: the shared valid inputs
  std::vector<std::string> expect = {};  // besides the file's name, on the one line
  bool names_file = true;   // false where the input is a folder or an option's value
};

const char* kEnu = "# frame: ENU(47.5,19.04,110)\n";

std::string enu(const std::string& body) { return kEnu + body; }

std::vector<Case> cases() {
  std::vector<Case> c;
  // Point clouds as CSV (`info`, `convert`): header names, numbers, frames.
  const std::string info = "info {f}", conv = "convert {f} {o}.ply";
  c.push_back({"csv_empty", "c.csv", "", info});
  c.push_back({"csv_header_only", "c.csv", "x,y,z\n", info});
  c.push_back({"csv_no_z", "c.csv", "x,y\n1,2\n", info});
  c.push_back({"csv_word", "c.csv", "x,y,z\n1,2,abc\n", info, {"c.csv:2"}});
  c.push_back({"csv_overflow", "c.csv", "x,y,z\n1,2,1e999\n", info, {"c.csv:2"}});
  c.push_back({"csv_negative_overflow", "c.csv", "x,y,z\n-1e999,2,3\n", conv, {"c.csv:2"}});
  c.push_back({"csv_nan", "c.csv", "x,y,z\n1,nan,3\n", conv, {"c.csv:2"}});
  c.push_back({"csv_inf", "c.csv", "x,y,z\ninf,2,3\n", conv, {"c.csv:2"}});
  c.push_back({"csv_short_row", "c.csv", "x,y,z\n1,2,3\n1,2\n", info, {"c.csv:3"}});
  c.push_back({"csv_long_row", "c.csv", "x,y,z\n1,2,3,4\n", info, {"c.csv:2"}});
  c.push_back({"csv_column_twice", "c.csv", "x,x,z\n1,2,3\n", info});
  c.push_back({"csv_trailing_text", "c.csv", "x,y,z\n1,2,3abc\n", info, {"c.csv:2"}});
  c.push_back({"csv_empty_field", "c.csv", "x,y,z\n1,,3\n", info, {"c.csv:2"}});
  c.push_back({"csv_unknown_frame", "c.csv", "# frame: Mars\nx,y,z\n1,2,3\n", info});
  c.push_back({"csv_utm_zone_0", "c.csv", "# frame: UTM0N\nx,y,z\n500000,4000000,3\n", info});
  c.push_back({"csv_utm_zone_61", "c.csv", "# frame: UTM61N\nx,y,z\n500000,4000000,3\n", info});
  c.push_back({"csv_enu_two_args", "c.csv", "# frame: ENU(47.5,19.04)\nx,y,z\n1,2,3\n", info});
  c.push_back({"csv_enu_latitude_91", "c.csv", "# frame: ENU(91,19,0)\nx,y,z\n1,2,3\n", info});
  c.push_back({"csv_binary", "c.csv", std::string("\x00\x01\x02\xff\xfe", 5), info});
  c.push_back({"csv_comments_only", "c.csv", "# a\n# b\n", info});
  c.push_back({"csv_quoted_number", "c.csv", "x,y,z\n\"1\",2,3\n", info, {"c.csv:2"}});
  c.push_back({"csv_colour_300", "c.csv", "x,y,z,red,green,blue\n1,2,3,300,0,0\n", conv, {"c.csv:2"}});
  c.push_back({"csv_colour_negative", "c.csv", "x,y,z,red,green,blue\n1,2,3,-1,0,0\n", conv, {"c.csv:2"}});
  c.push_back({"csv_hex", "c.csv", "x,y,z\n0x10,2,3\n", info, {"c.csv:2"}});
  c.push_back({"csv_utm_outside_zone", "c.csv", "# frame: UTM33N\nx,y,z\n5e7,4000000,3\n", "convert {f} {o}.ply --to WGS84"});
  // XYZ clouds.
  c.push_back({"xyz_empty", "c.xyz", "", info});
  c.push_back({"xyz_word", "c.xyz", "1 2 three\n", info, {"c.xyz:1"}});
  c.push_back({"xyz_two_columns", "c.xyz", "1 2\n", info, {"c.xyz:1"}});
  c.push_back({"xyz_nan", "c.xyz", "1 2 3\nnan 2 3\n", conv, {"c.xyz:2"}});
  c.push_back({"xyz_overflow", "c.xyz", "1 2 1e400\n", info, {"c.xyz:1"}});
  c.push_back({"xyz_inf", "c.xyz", "-inf 2 3\n", conv, {"c.xyz:1"}});
  c.push_back({"xyz_trailing_text", "c.xyz", "1 2 3x\n", info, {"c.xyz:1"}});
  // PLY, ASCII and binary.
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  c.push_back({"ply_empty", "c.ply", "", info});
  c.push_back({"ply_magic_only", "c.ply", "ply\n", info});
  c.push_back({"ply_no_format", "c.ply", "ply\nelement vertex 1\nproperty float x\nend_header\n1\n", info});
  c.push_back({"ply_middle_endian", "c.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n", info});
  c.push_back({"ply_version_2", "c.ply", "ply\nformat ascii 2.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n", info});
  c.push_back({"ply_negative_count", "c.ply", "ply\nformat ascii 1.0\nelement vertex -5\nproperty float x\nproperty float y\nproperty float z\nend_header\n", info});
  c.push_back({"ply_huge_count", "c.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + std::string(24, '\0'), info});
  c.push_back({"ply_unknown_type", "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nproperty float y\nproperty float z\nend_header\n1 2 3\n", info});
  c.push_back({"ply_no_x", "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\nend_header\n2 3\n", info});
  c.push_back({"ply_short_row", "c.ply", ply_head + "1 2 3\n4 5\n", info});
  c.push_back({"ply_word", "c.ply", ply_head + "1 2 3\n4 five 6\n", info});
  c.push_back({"ply_overflow", "c.ply", ply_head + "1 2 3\n4 5 1e999\n", info});
  c.push_back({"ply_nan", "c.ply", ply_head + "1 2 3\nnan 5 6\n", info});
  c.push_back({"ply_more_rows", "c.ply", ply_head + "1 2 3\n4 5 6\n7 8 9\n", info});
  c.push_back({"ply_fewer_rows", "c.ply", ply_head + "1 2 3\n", info});
  c.push_back({"ply_binary_truncated", "c.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n" + std::string(30, '\0'), info});
  c.push_back({"ply_face_past_end", "c.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", info});
  c.push_back({"ply_face_negative_index", "c.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", info});
  c.push_back({"ply_no_end_header", "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n1 2 3\n", info});
  c.push_back({"ply_property_twice", "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 1 2 3\n", info});
  c.push_back({"ply_property_before_element", "c.ply", "ply\nformat ascii 1.0\nproperty float x\nelement vertex 1\nproperty float y\nproperty float z\nend_header\n1 2 3\n", info});
  c.push_back({"ply_no_vertices_element", "c.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n", info});
  c.push_back({"ply_inf_binary", "c.ply", [] {
                 std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
                 const float v[3] = {1.0f, std::numeric_limits<float>::infinity(), 2.0f};
                 s.append(reinterpret_cast<const char*>(v), sizeof v);
                 return s;
               }(), conv});
  // Thresholds on a cloud's own fields (filter --keep).
  c.push_back({"keep_unknown_field", "c.csv", enu("x,y,z\n0,0,0\n1,1,1\n"), "filter {f} --keep 'views>2' -o {o}.ply", {"no field 'views'"}});
  c.push_back({"keep_no_number", "c.csv", enu("x,y,z\n0,0,0\n1,1,1\n"), "filter {f} --keep 'z<<3' -o {o}.ply", {"--keep", "z<<3"}, false});
  c.push_back({"keep_no_operator", "c.csv", enu("x,y,z\n0,0,0\n1,1,1\n"), "filter {f} --keep z -o {o}.ply", {"--keep", "no comparison"}, false});
  // LAS (core/las.hpp: its own tests build files byte by byte; here, through the commands).
  c.push_back({"las_text", "c.las", "x,y,z\n1,2,3\n", info, {"LASF"}});
  c.push_back({"las_header_cut", "c.las", "LASF" + std::string(60, '\0'), info});
  c.push_back({"laz", "c.laz", "LASF" + std::string(300, '\0'), info, {"LAZ"}});
  c.push_back({"las_version_9", "c.las", [] {
                 std::string s = "LASF" + std::string(223, '\0');
                 s[24] = 1, s[25] = 9;
                 return s;
               }(), conv, {"version 1.9"}});
  // Ground control points (`info` recognises a GCP file by its header).
  const std::string gh = "id,role,x,y,z,sx,sy,sz\n";
  c.push_back({"gcp_id_twice", "g.csv", enu(gh + "A,control,1,2,3,0.02,0.02,0.04\nA,check,4,5,6,0.02,0.02,0.04\n"), info, {"g.csv:4"}});
  c.push_back({"gcp_unknown_role", "g.csv", enu(gh + "A,anchor,1,2,3,0.02,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_negative_sigma", "g.csv", enu(gh + "A,control,1,2,3,-0.02,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_nan", "g.csv", enu(gh + "A,control,1,nan,3,0.02,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_overflow", "g.csv", enu(gh + "A,control,1e400,2,3,0.02,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_empty_id", "g.csv", enu(gh + ",control,1,2,3,0.02,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_sigma_word", "g.csv", enu(gh + "A,control,1,2,3,two,0.02,0.04\n"), info, {"g.csv:3"}});
  c.push_back({"gcp_header_only", "g.csv", enu(gh), info});
  c.push_back({"gcp_short_row", "g.csv", enu(gh + "A,control,1,2,3\n"), info, {"g.csv:3"}});
  // Helmert point pairs.
  const std::string hh = "id,src_x,src_y,src_z,dst_x,dst_y,dst_z\n";
  const std::string hp = "a,0,0,0,10,0,0\nb,1,0,0,11,0,0\nc,0,1,0,10,1,0\nd,0,0,1,10,0,1\n";
  const std::string helmert = "helmert estimate {f}";
  c.push_back({"helmert_empty", "p.csv", "", helmert});
  c.push_back({"helmert_header_only", "p.csv", hh, helmert});
  c.push_back({"helmert_two_pairs", "p.csv", hh + "a,0,0,0,10,0,0\nb,1,0,0,11,0,0\n", helmert});
  c.push_back({"helmert_id_twice", "p.csv", hh + hp + "a,5,5,5,15,5,5\n", helmert, {"p.csv:6"}});
  c.push_back({"helmert_nan", "p.csv", hh + hp + "e,nan,0,0,10,0,0\n", helmert, {"p.csv:6"}});
  c.push_back({"helmert_word", "p.csv", hh + hp + "e,1,x,0,10,0,0\n", helmert, {"p.csv:6"}});
  c.push_back({"helmert_no_dst_z", "p.csv", "id,src_x,src_y,src_z,dst_x,dst_y\na,0,0,0,10,0\n", helmert});
  c.push_back({"helmert_negative_sigma", "p.csv", "id,src_x,src_y,src_z,dst_x,dst_y,dst_z,dst_sx\n" "a,0,0,0,10,0,0,-1\nb,1,0,0,11,0,0,1\nc,0,1,0,10,1,0,1\nd,0,0,1,10,0,1,1\n", helmert, {"point a", "sigma"}});
  c.push_back({"helmert_overflow", "p.csv", hh + hp + "e,1e999,0,0,10,0,0\n", helmert, {"p.csv:6"}});
  c.push_back({"helmert_empty_id", "p.csv", hh + hp + ",2,2,2,12,2,2\n", helmert, {"p.csv:6"}});
  // Fuzzing (2026-12-22): a header with repeated empty names put 'id' past a short row's end.
  c.push_back({"helmert_empty_names", "p.csv", ",,,,,,,," + hh + "a,0,0\n", helmert, {"p.csv:1", "twice"}});
  c.push_back({"helmert_short_row", "p.csv", "src_x,src_y,src_z,dst_x,dst_y,dst_z,id\n" + std::string("1,2,3,4,5,6,a\n") + "1,2\n", helmert, {"p.csv:3", "expected 7"}});
  c.push_back({"helmert_column_twice", "p.csv", "id,src_x,src_x,src_y,src_z,dst_x,dst_y,dst_z\n", helmert, {"p.csv:1", "twice"}});
  c.push_back({"helmert_coincident", "p.csv", hh + "a,1,1,1,2,2,2\nb,1,1,1,2,2,2\nc,1,1,1,2,2,2\n", helmert});
  // Polygons (`filter --clip`), CSV and GeoJSON.
  const std::string clip = "filter {d}/cloud.csv --clip {f} -o {o}.ply";
  c.push_back({"polycsv_empty", "a.csv", "", clip});
  c.push_back({"polycsv_two_vertices", "a.csv", enu("x,y\n0,0\n1,0\n"), clip});
  c.push_back({"polycsv_word", "a.csv", enu("x,y\n0,0\n1,zero\n1,1\n"), clip, {"a.csv:4"}});
  c.push_back({"polycsv_nan", "a.csv", enu("x,y\n0,0\nnan,0\n1,1\n"), clip, {"a.csv:4"}});
  c.push_back({"polycsv_collinear", "a.csv", enu("x,y\n0,0\n1,0\n2,0\n"), clip});
  c.push_back({"polycsv_bowtie", "a.csv", enu("x,y\n0,0\n2,2\n2,0\n0,2\n"), clip});
  c.push_back({"polycsv_overflow", "a.csv", enu("x,y\n0,0\n1e999,0\n1,1\n"), clip, {"a.csv:4"}});
  c.push_back({"polycsv_other_frame", "a.csv", "# frame: ENU(10,10,0)\nx,y\n0,0\n1,0\n1,1\n", clip});
  c.push_back({"polycsv_ring_jump", "a.csv", enu("x,y,ring\n0,0,0\n10,0,0\n10,10,0\n1,1,5\n2,1,5\n2,2,5\n"), clip});
  const std::string clipj = "filter {d}/cloud.csv --clip {f} -o {o}.ply";
  c.push_back({"geojson_empty", "a.geojson", "", clipj});
  c.push_back({"geojson_not_json", "a.geojson", "{type: Polygon", clipj});
  c.push_back({"geojson_type_number", "a.geojson", R"({"type": 5, "coordinates": [[[0,0],[1,0],[1,1],[0,0]]]})", clipj});
  c.push_back({"geojson_no_coordinates", "a.geojson", R"({"type": "Polygon"})", clipj});
  c.push_back({"geojson_coordinates_string", "a.geojson", R"({"type": "Polygon", "coordinates": "0 0 1 0 1 1"})", clipj});
  c.push_back({"geojson_two_points", "a.geojson", R"({"type": "Polygon", "coordinates": [[[0,0],[1,0],[0,0]]]})", clipj});
  c.push_back({"geojson_string_coordinate", "a.geojson", R"({"type": "Polygon", "coordinates": [[[0,0],["1",0],[1,1],[0,0]]]})", clipj});
  c.push_back({"geojson_point", "a.geojson", R"({"type": "Point", "coordinates": [0,0]})", clipj});
  c.push_back({"geojson_empty_collection", "a.geojson", R"({"type": "FeatureCollection", "features": []})", clipj});
  c.push_back({"geojson_feature_no_geometry", "a.geojson", R"({"type": "Feature", "properties": {}})", clipj});
  c.push_back({"geojson_array", "a.geojson", "[1, 2, 3]", clipj});
  // Scenes (`scene build`): YAML syntax, keys, types, ranges, on scenes/pool.yaml as shipped.
  const std::string scene = "scene build {f} -o {o}";
  const std::string pool = test::read_file(fs::path(PITLAB_SOURCE_DIR) / "scenes/pool.yaml");
  auto edit = [](const std::string& text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    return at == std::string::npos ? std::string("missing: ") + from : text.substr(0, at) + to + text.substr(at + from.size());
  };
  c.push_back({"scene_empty", "s.yaml", "", scene});
  c.push_back({"scene_list", "s.yaml", "- a\n- b\n", scene});
  c.push_back({"scene_syntax", "s.yaml", "name: s\npool: {length_m: [1, 2\n", scene});
  c.push_back({"scene_tab", "s.yaml", edit(pool, "  length_m: 25.0", "\tlength_m: 25.0"), scene});
  c.push_back({"scene_binary", "s.yaml", std::string("\x00\x01\x02", 3), scene});
  c.push_back({"scene_unknown_key", "s.yaml", pool + "colour: blue\n", scene, {"colour"}});
  c.push_back({"scene_key_twice", "s.yaml", pool + "seed: 3\n", scene, {"seed"}});
  c.push_back({"scene_unknown_kind", "s.yaml", edit(pool, "pool:", "volcano:"), scene, {"s.yaml:", "no kind"}});
  c.push_back({"scene_length_negative", "s.yaml", edit(pool, "length_m: 25.0", "length_m: -25.0"), scene, {"length_m"}});
  c.push_back({"scene_length_word", "s.yaml", edit(pool, "length_m: 25.0", "length_m: long"), scene, {"length_m"}});
  c.push_back({"scene_width_nan", "s.yaml", edit(pool, "width_m: 12.5", "width_m: .nan"), scene, {"width_m"}});
  c.push_back({"scene_width_overflow", "s.yaml", edit(pool, "width_m: 12.5", "width_m: 1e999"), scene, {"width_m"}});
  c.push_back({"scene_latitude_91", "s.yaml", edit(pool, "lat_deg: 47.4979", "lat_deg: 91"), scene, {"lat_deg"}});
  c.push_back({"scene_count_fraction", "s.yaml", edit(pool, "count: 8", "count: 8.5"), scene, {"count"}});
  c.push_back({"scene_resolution_zero", "s.yaml", edit(pool, "dsm_resolution_m: 0.1", "dsm_resolution_m: 0"), scene, {"dsm_resolution_m"}});
  c.push_back({"scene_sun_below", "s.yaml", edit(pool, "elevation_deg: 50.0", "elevation_deg: -10"), scene, {"elevation_deg"}});
  // Flights (`fly`), checked before anything is rendered, on flights/pool_quick.yaml.
  const std::string fly = "fly " + (fs::path(PITLAB_SOURCE_DIR) / "scenes/pool.yaml").string() + " {f} -o {o}";
  const std::string flight = test::read_file(fs::path(PITLAB_SOURCE_DIR) / "flights/pool_quick.yaml");
  c.push_back({"flight_empty", "f.yaml", "", fly});
  c.push_back({"flight_unknown_key", "f.yaml", flight + "wind_kmh: 30\n", fly, {"wind_kmh"}});
  c.push_back({"flight_key_twice", "f.yaml", flight + "seed: 4\n", fly, {"seed"}});
  c.push_back({"flight_altitude_word", "f.yaml", edit(flight, "altitude_agl_m: 30.0", "altitude_agl_m: high"), fly, {"altitude_agl_m"}});
  c.push_back({"flight_altitude_negative", "f.yaml", edit(flight, "altitude_agl_m: 30.0", "altitude_agl_m: -30"), fly, {"altitude_agl_m"}});
  c.push_back({"flight_overlap_above_one", "f.yaml", edit(flight, "side_overlap: 0.6", "side_overlap: 1.5"), fly, {"side_overlap"}});
  c.push_back({"flight_scale_zero", "f.yaml", edit(flight, "scale: 0.1", "scale: 0"), fly, {"scale"}});
  c.push_back({"flight_unknown_camera", "f.yaml", edit(flight, "preset: dji_fc6310s", "preset: hasselblad_x"), fly, {"hasselblad_x"}});
  c.push_back({"flight_unknown_platform", "f.yaml", edit(flight, "platform: multirotor", "platform: balloon"), fly, {"balloon"}});
  c.push_back({"flight_speed_negative", "f.yaml", edit(flight, "speed_mps: 5.0", "speed_mps: -5"), fly, {"speed_mps"}});
  c.push_back({"flight_bad_time", "f.yaml", edit(flight, "2024-09-15T08:00:00Z", "2024-13-45T99:00:00Z"), fly, {"start_utc"}});
  c.push_back({"flight_jpeg_150", "f.yaml", edit(flight, "jpeg_quality: 95", "jpeg_quality: 150"), fly, {"jpeg_quality"}});
  c.push_back({"flight_gnss_mode", "f.yaml", edit(flight, "gnss: {mode: rtk}", "gnss: {mode: psychic}"), fly, {"psychic"}});
  c.push_back({"flight_sigma_negative", "f.yaml", edit(flight, "sigma_h_m: 0.025", "sigma_h_m: -0.025"), fly, {"sigma_h_m"}});
  // Studies (`study --dry-run`).
  const std::string study = "study {f} -o {o} --dry-run";
  const std::string sh = "name: s\nscene: " + (fs::path(PITLAB_SOURCE_DIR) / "scenes/pool.yaml").string() + "\nflight: " +
                         (fs::path(PITLAB_SOURCE_DIR) / "flights/pool_quick.yaml").string() + "\n";
  c.push_back({"study_empty", "s.yaml", "", study});
  c.push_back({"study_unknown_key", "s.yaml", sh + "simulation: raycast\ncolour: red\n", study, {"s.yaml:5"}});
  c.push_back({"study_simulation_lidar", "s.yaml", sh + "simulation: lidar\n", study, {"s.yaml:4"}});
  c.push_back({"study_no_scene", "s.yaml", "name: s\nflight: x.yaml\nsimulation: raycast\n", study});
  c.push_back({"study_missing_flight", "s.yaml", "name: s\nscene: " + (fs::path(PITLAB_SOURCE_DIR) / "scenes/pool.yaml").string() + "\nflight: nowhere.yaml\nsimulation: raycast\n", study, {"nowhere.yaml"}});
  c.push_back({"study_key_twice", "s.yaml", sh + "simulation: raycast\nsimulation: render\n", study, {"s.yaml:5"}});
  c.push_back({"study_dense_matcher", "s.yaml", sh + "simulation: render\ndense: {matcher: magic}\n", study, {"s.yaml:5"}});
  c.push_back({"study_volume_area", "s.yaml", sh + "simulation: raycast\nvolume: {truth: pool_below_deck, area: everywhere}\n", study, {"s.yaml:5"}});
  c.push_back({"study_set_unknown", "s.yaml", sh + "simulation: raycast\nset: {flight.plan.speed: 3}\n", study, {"s.yaml:5"}});
  // Gates and the records they read.
  const std::string gate = "gate {d}/report.json {f}";
  c.push_back({"gates_empty", "g.yaml", "", gate});
  c.push_back({"gates_not_list", "g.yaml", "gates: volume.error_pct\n", gate});
  c.push_back({"gates_bound_word", "g.yaml", "gates:\n  - {metric: volume.error_pct, max: one}\n", gate, {"g.yaml:2"}});
  c.push_back({"gates_min_above_max", "g.yaml", "gates:\n  - {metric: volume.error_pct, min: 2, max: 1}\n", gate, {"g.yaml:2"}});
  c.push_back({"gates_unknown_key", "g.yaml", "gates:\n  - {metric: volume.error_pct, max: 1, colour: red}\n", gate, {"g.yaml:2"}});
  c.push_back({"gates_no_bound", "g.yaml", "gates:\n  - {metric: volume.error_pct}\n", gate, {"g.yaml:2"}});
  c.push_back({"gates_no_metric", "g.yaml", "gates:\n  - {max: 1}\n", gate, {"g.yaml:2"}});
  const std::string record = "gate {f} {d}/gates.yaml";
  c.push_back({"record_not_json", "r.json", "{\"schema\": ", record});
  c.push_back({"record_empty", "r.json", "", record});
  c.push_back({"record_newer_version", "r.json", R"({"schema": "pitlab.report", "schema_version": 99, "volume": {"error_pct": 0.1}})", record});
  c.push_back({"record_foreign_schema", "r.json", R"({"schema": "acme.report", "schema_version": 1, "volume": {"error_pct": 0.1}})", record});
  c.push_back({"record_array", "r.json", "[1, 2]", record});
  c.push_back({"record_no_schema", "r.json", R"({"volume": {"error_pct": 0.1}})", record});
  // Rasters.
  c.push_back({"tif_empty", "r.tif", "", info});
  c.push_back({"tif_text", "r.tif", "not a tiff at all\n", info});
  c.push_back({"tif_header_only", "r.tif", std::string("II*\0\x08\0\0\0", 8), info});
  // Image lists (`reconstruct --images-csv`), checked before any image is read.
  const std::string recon = "reconstruct {d}/images --images-csv {f} --camera " +
                            (fs::path(PITLAB_SOURCE_DIR) / "flights/pool_quick.yaml").string() + " -o {o}";
  c.push_back({"images_unknown_image", "i.csv", enu("name,x_m,y_m,z_m\nnowhere.png,1,2,30\n"), recon});
  c.push_back({"images_word", "i.csv", enu("name,x_m,y_m,z_m\na.png,1,two,30\n"), recon, {"i.csv:3"}});
  c.push_back({"images_nan", "i.csv", enu("name,x_m,y_m,z_m\na.png,1,nan,30\n"), recon, {"i.csv:3"}});
  c.push_back({"images_name_twice", "i.csv", enu("name,x_m,y_m,z_m\na.png,1,2,30\na.png,1,3,30\n"), recon, {"i.csv:4"}});
  c.push_back({"images_header_only", "i.csv", enu("name,x_m,y_m,z_m\n"), recon});
  c.push_back({"images_column_x", "i.csv", enu("name,x,y,z\na.png,1,2,30\n"), recon, {"i.csv:2", "column 'x'"}});
  c.push_back({"images_xyz_without_frame", "i.csv", "name,x_m,y_m,z_m\na.png,1,2,30\n", recon, {"frame"}});
  c.push_back({"images_local_frame", "i.csv", "# frame: local\nname,x_m,y_m,z_m\na.png,1,2,30\n", recon, {"frame", "local"}});
  c.push_back({"images_latitude_95", "i.csv", "name,lat_deg,lon_deg,h_m\na.png,95,8,500\n", recon, {"i.csv:2"}});
  // Cameras calibrated in pixels (core/camera.hpp), against the 547 x 365 px image.
  const std::string cam = "reconstruct {d}/images --camera {f} -o {o}";
  c.push_back({"camera_other_aspect", "cam.yaml", "width_px: 4000\nheight_px: 3000\nfx_px: 3000\n", cam, {"--camera", "aspect"}});
  c.push_back({"camera_bad_origin", "cam.yaml", "width_px: 547\nheight_px: 365\nfx_px: 400\npixel_origin: top_left\n", cam, {"cam.yaml:4", "pixel_origin"}});
  c.push_back({"camera_no_focal", "cam.yaml", "width_px: 547\nheight_px: 365\nfx_px: -400\n", cam, {"cam.yaml:3", "fx_px"}});
  c.push_back({"camera_point_outside", "cam.yaml", "width_px: 547\nheight_px: 365\nfx_px: 400\ncx_px: 900\n", cam, {"cam.yaml:4", "cx_px"}});
  // Bundler camera solutions (`import bundler`, core/bundler_io.hpp): the bundle.out, then its list.
  const std::string cam2 = "800 0 0\n1 0 0\n0 -1 0\n0 0 -1\n0 0 30\n";
  const std::string bundler = "import bundler {f} --list {d}/list.txt --images {d}/bundler_images -o {o}";
  c.push_back({"bundler_header", "b.out", "# Bundle file v0.2\n2 0\n" + cam2 + cam2, bundler, {"b.out:1", "v0.3"}});
  c.push_back({"bundler_truncated", "b.out", "# Bundle file v0.3\n2 0\n" + cam2, bundler, {"ends"}});
  c.push_back({"bundler_nan_focal", "b.out", "# Bundle file v0.3\n1 0\nnan 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0\n", bundler, {"b.out:3", "focal"}});
  c.push_back({"bundler_not_a_rotation", "b.out", "# Bundle file v0.3\n1 0\n800 0 0\n1 0 0\n0 1 0\n0 0 3\n0 0 0\n", bundler, {"b.out:3", "rotation"}});
  c.push_back({"bundler_view_of_no_camera", "b.out", "# Bundle file v0.3\n2 1\n" + cam2 + cam2 + "0 0 0\n9 9 9\n1 5 0 1 2\n", bundler,
               {"b.out:15", "view camera 5"}});
  c.push_back({"bundler_colour_300", "b.out", "# Bundle file v0.3\n2 1\n" + cam2 + cam2 + "0 0 0\n300 9 9\n0\n", bundler, {"b.out:14", "colour"}});
  c.push_back({"bundler_points_beyond_count", "b.out", "# Bundle file v0.3\n2 0\n" + cam2 + cam2 + "0 0 0\n9 9 9\n0\n", bundler, {"more numbers"}});
  const std::string bundler_list = "import bundler {d}/bundle.out --list {f} --images {d}/bundler_images -o {o}";
  c.push_back({"bundler_list_short", "l.txt", "a.png\n", bundler_list, {"1 images listed, 2 cameras"}});
  c.push_back({"bundler_list_twice", "l.txt", "a.png\nx/a.png\n", bundler_list, {"l.txt:2", "twice"}});
  c.push_back({"bundler_list_unknown_image", "l.txt", "a.png\nz.png\n", bundler_list, {"'z.png'", "not among the survey's images"}});
  // OpenSfM's reconstruction.json (`import opensfm`, core/opensfm_io.hpp).
  const std::string osfm = "import opensfm {f} --images {d}/bundler_images -o {o}";
  const std::string ocam = R"("cameras": {"c": {"projection_type": "perspective", "width": 547, "height": 365, "focal": 0.9}})";
  c.push_back({"opensfm_empty_list", "r.json", "[]", osfm, {"list of reconstructions"}});
  c.push_back({"opensfm_fisheye", "r.json", R"([{"cameras": {"c": {"projection_type": "fisheye", "width": 547, "height": 365, "focal": 0.9}}, "shots": {}}])",
               osfm, {"[0].cameras.c.projection_type", "fisheye"}});
  c.push_back({"opensfm_rotation_of_two", "r.json", "[{" + ocam + R"(, "shots": {"a.png": {"camera": "c", "rotation": [0, 1], "translation": [0, 0, 30]}}}])",
               osfm, {"[0].shots.a.png.rotation"}});
  c.push_back({"opensfm_unknown_shot", "r.json", "[{" + ocam + R"(, "shots": {"a.png": {"camera": "c", "rotation": [3.14, 0, 0], "translation": [0, 0, 30]},
                "z.png": {"camera": "c", "rotation": [3.14, 0, 0], "translation": [5, 0, 30]}}}])", osfm, {"'z.png'", "not among the survey's images"}});
  return c;
}

// The shared valid inputs the commands above name with {d}.
void write_valid_inputs(const fs::path& d) {
  fs::create_directories(d / "images");
  test::write_file(d / "cloud.csv", enu("x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,1\n"));
  test::write_file(d / "report.json", R"({"schema": "pitlab.report", "schema_version": 1, "volume": {"error_pct": 0.3}})");
  test::write_file(d / "gates.yaml", "gates:\n  - {metric: volume.error_pct, min: -1, max: 1}\n");
  // A grey image of the camera's size (flights/pool_quick.yaml: 547 x 365 px), enough for the image list to name an existing file.
  cv::imwrite((d / "images/a.png").string(), cv::Mat(365, 547, CV_8UC1, cv::Scalar(128)));
  // A Bundler solution of two cameras 30 m above the origin, 5 m apart, looking down, and its images.
  fs::create_directories(d / "bundler_images");
  for (const char* name : {"a.png", "b.png"}) cv::imwrite((d / "bundler_images" / name).string(), cv::Mat(365, 547, CV_8UC1, cv::Scalar(128)));
  test::write_file(d / "bundle.out", "# Bundle file v0.3\n2 1\n800 0 0\n1 0 0\n0 -1 0\n0 0 -1\n0 0 30\n800 0 0\n1 0 0\n0 -1 0\n0 0 -1\n-5 0 30\n"
                                     "2 0 0\n9 9 9\n2 0 0 -53.3 0 1 0 80 0\n");
  test::write_file(d / "list.txt", "a.png\nb.png\n");
}

std::string fill(std::string s, const fs::path& f, const fs::path& o, const fs::path& d) {
  auto replace = [&s](const std::string& key, const std::string& value) {
    for (auto at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size())) s.replace(at, key.size(), value);
  };
  replace("{f}", f.string()), replace("{o}", o.string()), replace("{d}", d.string());
  return s;
}

TEST(Malformed, EveryRowIsOneLineNamingTheFileAndWritesNothing) {
  TempDir dir;
  const fs::path shared = dir / "valid";
  write_valid_inputs(shared);
  const std::vector<Case> all = cases();
  ASSERT_GE(all.size(), 100u) << "issue 28 asks for at least 100 cases beyond its own";
  int accepted = 0;
  for (const Case& k : all) {
    SCOPED_TRACE(k.id);
    const fs::path row = dir / k.id;
    fs::create_directories(row);
    const fs::path f = row / k.file;
    test::write_file(f, k.content);
    const test::Result r = test::pitlab(dir, fill(k.command, f, row / "out", shared));
    if (r.code == 0) ++accepted;
    EXPECT_EQ(r.code, 1) << k.id << ": " << r.out << r.err;
    EXPECT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    if (k.names_file) {
      EXPECT_NE(r.err.find(k.file), std::string::npos) << r.err;
    }
    for (const auto& e : k.expect) EXPECT_NE(r.err.find(e), std::string::npos) << "'" << e << "' not in: " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    // Nothing written: the row's folder holds the input alone.
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(row)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{k.file}) << k.id;
  }
  EXPECT_EQ(accepted, 0) << "malformed inputs accepted with exit 0";
  std::printf("%zu malformed inputs, %d accepted\n", all.size(), accepted);
}

}  // namespace
}  // namespace pitlab
