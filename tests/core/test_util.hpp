// Shared test helpers: a per-test temporary directory and file helpers.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "pitlab/core/error.hpp"

namespace pitlab::test {

// A fresh, empty directory removed when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Names of the entries in the directory (to check that no temporary or partial file is left).
  std::vector<std::string> entries() const;

 private:
  std::filesystem::path path_;
};

void write_file(const std::filesystem::path& path, const std::string& content);
std::string read_file(const std::filesystem::path& path);
std::filesystem::path data_path(const std::string& name);  // tests/data/<name>

// Expects `statement` to throw pitlab::InputError whose message contains every string in `parts`.
#define PITLAB_EXPECT_INPUT_ERROR(statement, ...)                                              \
  do {                                                                                         \
    try {                                                                                      \
      statement;                                                                               \
      ADD_FAILURE() << "expected pitlab::InputError from " #statement;                         \
    } catch (const pitlab::InputError& e) {                                                    \
      for (const std::string& part : std::initializer_list<std::string>{__VA_ARGS__})          \
        EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(part));                        \
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "not one line: " << e.what(); \
    }                                                                                          \
  } while (0)

// A vector of one draw per axis, drawn z, y, x (core/rng.hpp: draws as arguments of one call were
// in the compiler's order; this is the order gcc gave the suite's data, so its realizations stand).
template <class Dx, class Dy, class Dz, class G>
Eigen::Vector3d draws(Dx& dx, Dy& dy, Dz& dz, G& g) {
  const double z = dz(g), y = dy(g), x = dx(g);
  return {x, y, z};
}
template <class Dx, class Dy, class G>
Eigen::Vector2d draws(Dx& dx, Dy& dy, G& g) {
  const double y = dy(g), x = dx(g);
  return {x, y};
}

}  // namespace pitlab::test
