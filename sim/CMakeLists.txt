# sim: simulated flights (cameras, plans, noise), POV-Ray rendering, image effects, dataset export.
add_library(pitlab_sim STATIC
  src/camera_model.cpp
  src/flight.cpp
  src/noise.cpp
  src/render.cpp
)
add_library(pitlab::sim ALIAS pitlab_sim)
target_include_directories(pitlab_sim PUBLIC include)
target_link_libraries(pitlab_sim PUBLIC pitlab::core PRIVATE pitlab_warnings TBB::tbb)
