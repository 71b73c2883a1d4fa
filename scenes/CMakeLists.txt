# scenes: procedural ground-truth worlds, their exact volumes, targets and truth files.
add_library(pitlab_scenes STATIC
  src/haul_ramp.cpp
  src/mesh_builder.cpp
  src/open_pit.cpp
  src/pool.cpp
  src/povray.cpp
  src/rock_face.cpp
  src/scene.cpp
  src/sun.cpp
  src/surface.cpp
  src/targets.cpp
)
add_library(pitlab::scenes ALIAS pitlab_scenes)
target_include_directories(pitlab_scenes PUBLIC include)
target_link_libraries(pitlab_scenes PUBLIC pitlab::core nlohmann_json::nlohmann_json PRIVATE pitlab_warnings TBB::tbb)
