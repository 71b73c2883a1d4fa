// PLY reading and writing: round trips of every property type and format, files written by
// CloudCompare, and every kind of bad input.
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pitlab/core/cloud_io.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/ply.hpp"
#include "test_util.hpp"

namespace pitlab {
namespace {
using test::TempDir;

// A cloud with normals, colours and one field of each storage type, holding values that every
// type represents exactly (so a round trip must reproduce them bit for bit).
PointCloud all_types_cloud() {
  PointCloud c;
  c.frame = Frame::enu({39.13, 27.58, 250.0});
  const ValueType types[] = {ValueType::Int8,  ValueType::UInt8,  ValueType::Int16,   ValueType::UInt16,
                             ValueType::Int32, ValueType::UInt32, ValueType::Float32, ValueType::Float64};
  const std::size_t n = 300;
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(1000.0 + 0.1 * static_cast<double>(i), -2.5e5 + std::sqrt(2.0) * static_cast<double>(i), 123.456789012345);
    c.normals.emplace_back(0.0f, std::sin(0.01f * static_cast<float>(i)), std::cos(0.01f * static_cast<float>(i)));
    c.colors.push_back({static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>((3 * i) % 256), 255});
  }
  for (ValueType t : types) {
    ScalarField f{std::string("f_") + ply_type_name(t), {}, t};
    for (std::size_t i = 0; i < n; ++i) {
      const double k = static_cast<double>(i);
      double v = 0.0;
      switch (t) {
        case ValueType::Int8: v = -128.0 + k * 255.0 / (n - 1); v = std::round(v); break;
        case ValueType::UInt8: v = std::round(k * 255.0 / (n - 1)); break;
        case ValueType::Int16: v = -32768.0 + std::round(k * 65535.0 / (n - 1)); break;
        case ValueType::UInt16: v = std::round(k * 65535.0 / (n - 1)); break;
        case ValueType::Int32: v = -2147483648.0 + std::round(k * 4294967295.0 / (n - 1)); break;
        case ValueType::UInt32: v = std::round(k * 4294967295.0 / (n - 1)); break;
        case ValueType::Float32: v = static_cast<double>(static_cast<float>(k / 7.0)); break;
        case ValueType::Float64: v = k / 7.0 + 1e9; break;
      }
      f.values.push_back(v);
    }
    c.fields.push_back(std::move(f));
  }
  return c;
}

void expect_same(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.frame, b.frame);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.positions[i], b.positions[i]) << "point " << i;
    ASSERT_EQ(a.normals[i], b.normals[i]) << "normal " << i;
    ASSERT_EQ(a.colors[i], b.colors[i]) << "colour " << i;
  }
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t k = 0; k < a.fields.size(); ++k) {
    EXPECT_EQ(a.fields[k].name, b.fields[k].name);
    EXPECT_EQ(a.fields[k].storage, b.fields[k].storage) << a.fields[k].name;
    EXPECT_EQ(a.fields[k].values, b.fields[k].values) << a.fields[k].name;
  }
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyFormat> {};

TEST_P(PlyRoundTrip, EveryPropertyTypeSurvives) {
  TempDir dir;
  const PointCloud c = all_types_cloud();
  PlyWriteOptions o;
  o.format = GetParam();
  write_ply(dir / "c.ply", c, o);
  EXPECT_EQ(read_ply_header(dir / "c.ply").format, GetParam());
  expect_same(c, read_ply(dir / "c.ply"));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"c.ply"});  // no temporary file left
}

INSTANTIATE_TEST_SUITE_P(Formats, PlyRoundTrip,
                         ::testing::Values(PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Ply, PositionsOnlyUsesTheDirectPathAndSurvives) {
  TempDir dir;
  PointCloud c;
  for (int i = 0; i < 200000; ++i) c.positions.emplace_back(i * 0.001, -i * 1e-7, 4.0e6 + i);
  write_ply(dir / "xyz.ply", c);
  EXPECT_EQ(std::filesystem::file_size(dir / "xyz.ply"), read_ply_header(dir / "xyz.ply").header_bytes + 24u * 200000u);
  const PointCloud r = read_ply(dir / "xyz.ply");
  EXPECT_EQ(r.positions, c.positions);
}

TEST(Ply, PositionsAsFloat) {
  TempDir dir;
  PointCloud c;
  c.positions = {{1.25, 2.5, 3.75}, {1e-3, 2e-3, 3e-3}};
  PlyWriteOptions o;
  o.positions_as_float = true;
  write_ply(dir / "f.ply", c, o);
  EXPECT_EQ(read_ply_header(dir / "f.ply").elements[0].properties[0].type, ValueType::Float32);
  const PointCloud r = read_ply(dir / "f.ply");
  EXPECT_EQ(r.positions[0], c.positions[0]);
  EXPECT_NEAR(r.positions[1].z(), 3e-3, 1e-10);  // float32 resolution
}

// Truth: the generator's text file; CloudCompare converted it to PLY (float32 xyz).
struct CcPoint {
  double x, y, z;
  int r, g, b;
  double s;
};
std::vector<CcPoint> cc_truth() {
  std::ifstream in(test::data_path("cc_in.txt"));
  std::vector<CcPoint> out;
  CcPoint p;
  while (in >> p.x >> p.y >> p.z >> p.r >> p.g >> p.b >> p.s) out.push_back(p);
  return out;
}

class CloudCompareFile : public ::testing::TestWithParam<std::string> {};

TEST_P(CloudCompareFile, ReadsWhatCloudCompareWrote) {
  const auto truth = cc_truth();
  ASSERT_EQ(truth.size(), 500u);
  const PointCloud c = read_ply(test::data_path(GetParam()));
  ASSERT_EQ(c.size(), truth.size());
  ASSERT_TRUE(c.has_colors());
  ASSERT_EQ(c.fields.size(), 1u);
  EXPECT_EQ(c.fields[0].name, "scalar_Scalar_field");
  EXPECT_EQ(c.fields[0].storage, ValueType::Float32);
  EXPECT_FALSE(c.frame.is_georeferenced());
  constexpr double kFloat32_m = 1e-5;  // float32 keeps ~7 digits of values below 10
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(c.positions[i].x(), truth[i].x, kFloat32_m);
    EXPECT_NEAR(c.positions[i].y(), truth[i].y, kFloat32_m);
    EXPECT_NEAR(c.positions[i].z(), truth[i].z, kFloat32_m);
    EXPECT_EQ(c.colors[i], (Rgb8{static_cast<std::uint8_t>(truth[i].r), static_cast<std::uint8_t>(truth[i].g),
                                 static_cast<std::uint8_t>(truth[i].b)}));
    EXPECT_NEAR(c.fields[0].values[i], truth[i].s, 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(Files, CloudCompareFile, ::testing::Values("cc_binary.ply", "cc_ascii.ply"),
                         [](const auto& info) { return info.param.substr(3, info.param.size() - 7); });

std::string binary_ply(const std::string& header_elements, const std::string& data) {
  return "ply\nformat binary_little_endian 1.0\n" + header_elements + "end_header\n" + data;
}

std::string doubles(std::initializer_list<double> v) {
  std::string out(v.size() * sizeof(double), '\0');
  std::memcpy(out.data(), std::data(v), out.size());
  return out;
}

const std::string kXyzDouble = "element vertex 3\nproperty double x\nproperty double y\nproperty double z\n";

TEST(PlyBadInput, MissingFile) {
  PITLAB_EXPECT_INPUT_ERROR(read_ply("/nonexistent/cloud.ply"), "/nonexistent/cloud.ply", "no such file");
}

TEST(PlyBadInput, NotAPlyFile) {
  TempDir dir;
  test::write_file(dir / "x.ply", "hello\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "x.ply"), "x.ply:1", "not a PLY file");
}

TEST(PlyBadInput, TruncatedBinary) {
  TempDir dir;
  std::string data = doubles({1, 2, 3, 4, 5, 6, 7, 8, 9});
  data.resize(data.size() - 5);  // cut inside the last vertex
  test::write_file(dir / "t.ply", binary_ply(kXyzDouble, data));
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "t.ply"), "t.ply", "vertex 2", "2 of the 3 vertices", "truncated");
}

// Counts larger than the data must fail from the file size, before allocating (24 TB for the first;
// the second would overflow count * record size if the check multiplied).
TEST(PlyBadInput, VertexCountLargerThanDataIsRefusedBeforeAllocating) {
  TempDir dir;
  for (const std::string count : {"1000000000000", "18000000000000000000"}) {
    test::write_file(dir / "big.ply", binary_ply("element vertex " + count + "\nproperty double x\nproperty double y\nproperty double z\n",
                                                 doubles({1, 2, 3})));
    PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "big.ply"), "big.ply", "1 of the " + count + " vertices");
  }
  test::write_file(dir / "huge_ascii.ply", "ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\n"
                                           "property float y\nproperty float z\nend_header\n1 2 3\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "huge_ascii.ply"), "huge_ascii.ply", "999999999999 vertices", "bytes of data");
}

TEST(PlyBadInput, TruncatedAscii) {
  TempDir dir;
  test::write_file(dir / "a.ply", "ply\nformat ascii 1.0\n" + kXyzDouble + "end_header\n1 2 3\n4 5 6\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:10", "2 of the 3 vertices");
}

TEST(PlyBadInput, OutOfRangeAsciiValueIsAnErrorNotZero) {
  TempDir dir;
  test::write_file(dir / "a.ply", "ply\nformat ascii 1.0\n" + kXyzDouble + "end_header\n1 2 3\n4 5 6\n7 8 -1e999\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:10:5", "property 'z'", "'-1e999' is beyond the range of a double");
}

TEST(PlyBadInput, NonNumericAsciiValueNamesLineAndColumn) {
  TempDir dir;
  test::write_file(dir / "a.ply", "ply\nformat ascii 1.0\n" + kXyzDouble + "end_header\n1 2 3\n4 five 6\n7 8 9\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:9:3", "property 'y'", "'five' is not a number");
}

TEST(PlyBadInput, NanCoordinateRejectedUnlessDropped) {
  TempDir dir;
  test::write_file(dir / "n.ply", binary_ply(kXyzDouble, doubles({1, 2, 3, 4, NAN, 6, 7, 8, INFINITY})));
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "n.ply"), "n.ply", "vertex 1", "NaN or infinite");
  CloudReadOptions o;
  o.drop_invalid = true;
  const PointCloud c = read_ply(dir / "n.ply", o);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.positions[0], Eigen::Vector3d(1, 2, 3));
  test::write_file(dir / "a.ply", "ply\nformat ascii 1.0\n" + kXyzDouble + "end_header\n1 2 3\nnan 5 6\n7 8 9\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:9", "vertex 1");
  EXPECT_EQ(read_ply(dir / "a.ply", o).size(), 2u);
}

TEST(PlyBadInput, MalformedHeader) {
  TempDir dir;
  test::write_file(dir / "h.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\nend_header\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "h.ply"), "h.ply:4", "unknown property type 'quad'");
  test::write_file(dir / "h.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "h.ply"), "h.ply", "before 'end_header'");
  test::write_file(dir / "h.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "h.ply"), "h.ply", "x, y and z");
}

TEST(Ply, SkipsFacesAndElementsBeforeVertices) {
  TempDir dir;
  // A binary file with a variable-size element *before* the vertices and faces after them.
  std::string data;
  data += '\x02' + std::string("\x01\x00\x00\x00\x02\x00\x00\x00", 8);  // one "edge" list of 2 ints
  data += doubles({1, 2, 3, 4, 5, 6, 7, 8, 9});
  data += '\x03' + std::string(12, '\0');  // one face
  test::write_file(dir / "m.ply", binary_ply("element edge 1\nproperty list uchar int vertex_indices\n" + kXyzDouble +
                                                 "element face 1\nproperty list uchar int vertex_indices\n",
                                             data));
  const PointCloud c = read_ply(dir / "m.ply");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.positions[2], Eigen::Vector3d(7, 8, 9));
}

// The header's counts must match the data (issue 28): rows beyond the declared vertices, bytes
// beyond the declared elements and a face naming a vertex past the end are refused; a line end
// after binary data, which some writers leave, is not.
TEST(PlyBadInput, CountsAndIndicesMustMatchTheData) {
  TempDir dir;
  const std::string ascii = "ply\nformat ascii 1.0\n" + kXyzDouble;
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  test::write_file(dir / "a.ply", ascii + "end_header\n1 2 3\n4 5 6\n7 8 9\n10 11 12\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:11", "data beyond the elements", "3 vertices");
  test::write_file(dir / "a.ply", ascii + "end_header\n1 2 3\n4 5 6\n7 8 9\n\n");
  EXPECT_EQ(read_ply(dir / "a.ply").size(), 3u);
  test::write_file(dir / "a.ply", ascii + face + "end_header\n1 2 3\n4 5 6\n7 8 9\n3 0 1 3\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:13", "element 'face' 0", "vertex index 3 outside the 3 vertices");
  test::write_file(dir / "a.ply", ascii + face + "end_header\n1 2 3\n4 5 6\n7 8 9\n3 0 1\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:13", "shorter than its length 3");
  test::write_file(dir / "a.ply", ascii + face + "end_header\n1 2 3\n4 5 6\n7 8 9\n");
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "a.ply"), "a.ply:13", "file ends inside element 'face'");
  test::write_file(dir / "a.ply", ascii + face + "end_header\n1 2 3\n4 5 6\n7 8 9\n3 0 1 2\n");
  EXPECT_EQ(read_ply(dir / "a.ply").size(), 3u);

  const std::string xyz = doubles({1, 2, 3, 4, 5, 6, 7, 8, 9});
  test::write_file(dir / "b.ply", binary_ply(kXyzDouble, xyz + doubles({10, 11, 12})));
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "b.ply"), "b.ply", "more data than the elements its header declares (3 vertices)");
  test::write_file(dir / "b.ply", binary_ply(kXyzDouble, xyz + "\n"));
  EXPECT_EQ(read_ply(dir / "b.ply").size(), 3u);
  auto triangle = [](std::int32_t a, std::int32_t b, std::int32_t c) {
    std::string out(1, '\x03');
    for (const std::int32_t i : {a, b, c}) out += std::string(reinterpret_cast<const char*>(&i), 4);
    return out;
  };
  test::write_file(dir / "b.ply", binary_ply(kXyzDouble + face, xyz + triangle(0, 1, 5)));
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "b.ply"), "b.ply", "element 'face' 0", "vertex index 5 outside the 3 vertices");
  test::write_file(dir / "b.ply", binary_ply(kXyzDouble + face, xyz + triangle(0, -1, 2)));
  PITLAB_EXPECT_INPUT_ERROR(read_ply(dir / "b.ply"), "b.ply", "vertex index -1");
  test::write_file(dir / "b.ply", binary_ply(kXyzDouble + face, xyz + triangle(0, 1, 2)));
  EXPECT_EQ(read_ply(dir / "b.ply").size(), 3u);
}

TEST(Ply, FailedWriteLeavesNothingBehind) {
  TempDir dir;
  PointCloud c;
  c.positions = {{1, 2, 3}};
  c.fields.push_back({"bad name", {1.0}, ValueType::Float32});
  EXPECT_THROW(write_ply(dir / "out.ply", c), Error);
  EXPECT_TRUE(dir.entries().empty());
  c.fields[0].values.push_back(2.0);  // attribute length mismatch
  c.fields[0].name = "ok";
  EXPECT_THROW(write_ply(dir / "out.ply", c), Error);
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace pitlab
