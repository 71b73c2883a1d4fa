# estimators: depends on core only (it must run on real survey data). No sources yet: an INTERFACE
# target until the first one lands.
add_library(pitlab_estimators INTERFACE)
add_library(pitlab::estimators ALIAS pitlab_estimators)
target_link_libraries(pitlab_estimators INTERFACE pitlab::core)
