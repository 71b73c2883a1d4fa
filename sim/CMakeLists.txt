# sim: simulated flights (cameras, plans, noise), POV-Ray rendering, image effects, dataset export.
add_library(pitlab_sim STATIC
  src/camera_model.cpp
  src/flight.cpp
  src/illumination.cpp
  src/images.cpp
  src/noise.cpp
  src/raycast.cpp
  src/render.cpp
  src/survey.cpp
)
add_library(pitlab::sim ALIAS pitlab_sim)
target_include_directories(pitlab_sim PUBLIC include)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
target_link_libraries(pitlab_sim PUBLIC pitlab::core opencv_core PRIVATE nlohmann_json::nlohmann_json pitlab_warnings TBB::tbb opencv_imgproc opencv_imgcodecs PkgConfig::EXIV2)
target_include_directories(pitlab_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
