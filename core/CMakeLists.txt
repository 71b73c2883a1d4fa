# core: data types, frames, file I/O, config, shared helpers. Everything else builds on it.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE PITLAB_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT PITLAB_GIT_REVISION)
  set(PITLAB_GIT_REVISION "unknown")
endif()
configure_file(include/pitlab/core/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/pitlab/core/version.hpp @ONLY)

add_library(pitlab_core STATIC
  src/atomic_file.cpp
  src/camera.cpp
  src/cloud_io.cpp
  src/config.cpp
  src/csv.cpp
  src/error.cpp
  src/frame.cpp
  src/gcp.cpp
  src/bundler_io.cpp
  src/colmap_io.cpp
  src/metashape_io.cpp
  src/opensfm_io.cpp
  src/gcp_io.cpp
  src/image_list.cpp
  src/las.cpp
  src/log.cpp
  src/odm_io.cpp
  src/orientation.cpp
  src/mesh_io.cpp
  src/ply.cpp
  src/point_cloud.cpp
  src/polygon.cpp
  src/polygon_io.cpp
  src/process.cpp
  src/proj_crs.cpp
  src/progress.cpp
  src/quote.cpp
  src/raster_io.cpp
  src/ray_caster.cpp
  src/rng.cpp
  src/text.cpp
  src/utc.cpp
)
add_library(pitlab::core ALIAS pitlab_core)
target_include_directories(pitlab_core PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(pitlab_core
  PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt CGAL::CGAL nlohmann_json::nlohmann_json
  PRIVATE pitlab_warnings ${GeographicLib_LIBRARIES} spdlog::spdlog GDAL::GDAL PROJ::proj)
target_include_directories(pitlab_core SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
