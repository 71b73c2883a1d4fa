// Small text helpers shared by the readers and the CLI.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace pitlab {

// ASCII lower case (file extensions, keywords); other bytes unchanged.
std::string to_lower(std::string_view s);
// A path's extension in lower case, with its dot (".ply"), empty when it has none.
std::string lower_extension(const std::filesystem::path& path);

}  // namespace pitlab
