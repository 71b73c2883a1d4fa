// Option parsing helpers shared by the subcommands.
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

}  // namespace pitlab::cli
