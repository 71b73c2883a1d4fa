# validation: see README.md. No sources yet: an INTERFACE target until the first one lands.
add_library(pitlab_validation INTERFACE)
add_library(pitlab::validation ALIAS pitlab_validation)
target_link_libraries(pitlab_validation INTERFACE pitlab::core)
