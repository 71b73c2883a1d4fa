# estimators: what a survey does with its data. Depends on core only, so that it runs on real
# survey data as well as on simulated data.
add_library(pitlab_estimators STATIC
  src/helmert.cpp
)
add_library(pitlab::estimators ALIAS pitlab_estimators)
target_include_directories(pitlab_estimators PUBLIC include)
target_link_libraries(pitlab_estimators PUBLIC pitlab::core PRIVATE pitlab_warnings)
