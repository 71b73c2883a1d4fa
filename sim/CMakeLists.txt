# sim: see README.md. No sources yet: an INTERFACE target until the first one lands.
add_library(pitlab_sim INTERFACE)
add_library(pitlab::sim ALIAS pitlab_sim)
target_link_libraries(pitlab_sim INTERFACE pitlab::core)
