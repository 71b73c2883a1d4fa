// Option and record parsing helpers shared by the subcommands.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "command.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::cli {

Frame frame_option(const std::string& text, const char* option) {
  try {
    return Frame::parse(text);
  } catch (const std::invalid_argument& e) {
    throw Error(std::string(option) + ": " + e.what());
  }
}

Eigen::MatrixXd square_matrix(const nlohmann::json& a, int n, const std::filesystem::path& path, const char* field) {
  const auto size = static_cast<std::size_t>(n);
  if (!a.is_array() || a.size() != size) throw InputError({path.string(), 0, 0, field}, fmt::format("not a {0} x {0} array", n));
  Eigen::MatrixXd m(n, n);
  for (std::size_t r = 0; r < size; ++r) {
    if (!a[r].is_array() || a[r].size() != size) throw InputError({path.string(), 0, 0, field}, fmt::format("not a {0} x {0} array", n));
    for (std::size_t k = 0; k < size; ++k) {
      if (!a[r][k].is_number()) throw InputError({path.string(), 0, 0, field}, "not a number");
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = a[r][k].get<double>();
    }
  }
  return m;
}

}  // namespace pitlab::cli
