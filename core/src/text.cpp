#include "pitlab/core/text.hpp"

#include <cctype>

namespace pitlab {

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string lower_extension(const std::filesystem::path& path) { return to_lower(path.extension().string()); }

}  // namespace pitlab
