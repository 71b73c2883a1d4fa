# validation: estimates compared with truth (accuracy statistics, pose accuracy, accuracy gates).
add_library(pitlab_validation STATIC
  src/accuracy.cpp
  src/gates.cpp
  src/dense_score.cpp
  src/doming.cpp
  src/poses.cpp
  src/surface.cpp
)
add_library(pitlab::validation ALIAS pitlab_validation)
target_include_directories(pitlab_validation PUBLIC include)
target_link_libraries(pitlab_validation PUBLIC pitlab::core PRIVATE pitlab_warnings TBB::tbb)
