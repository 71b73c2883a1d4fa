#include "pitlab/core/odm_io.hpp"

#include <fmt/format.h>

#include <cctype>
#include <exception>
#include <sstream>
#include <string>

#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"

namespace pitlab {

OdmFrame read_odm_coords(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError({path.string()}, "missing: not an OpenDroneMap project (no odm_georeferencing/coords.txt)");
  std::istringstream in(read_file(path));
  std::string line1, line2;
  std::getline(in, line1);
  std::getline(in, line2);
  std::istringstream l1(line1);
  std::string datum, proj, zone;
  if (!(l1 >> datum >> proj >> zone) || datum != "WGS84" || proj != "UTM" || zone.size() < 2)
    throw InputError({path.string(), 1}, fmt::format("expected 'WGS84 UTM <zone><N|S>', got '{}'", line1));
  const char hemi = static_cast<char>(std::toupper(static_cast<unsigned char>(zone.back())));
  int z = 0;
  try {
    z = std::stoi(zone.substr(0, zone.size() - 1));
  } catch (const std::exception&) {
    z = 0;
  }
  if (z < 1 || z > 60 || (hemi != 'N' && hemi != 'S')) throw InputError({path.string(), 1}, fmt::format("'{}' is not a UTM zone (1-60 and N or S)", zone));
  OdmFrame f;
  f.frame = Frame::utm(z, hemi == 'N');
  std::istringstream l2(line2);
  if (!(l2 >> f.offset.x() >> f.offset.y()) || !f.offset.allFinite())
    throw InputError({path.string(), 2}, fmt::format("expected the easting and northing offset, got '{}'", line2));
  return f;
}

}  // namespace pitlab
