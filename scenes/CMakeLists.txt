# scenes: see README.md. No sources yet: an INTERFACE target until the first one lands.
add_library(pitlab_scenes INTERFACE)
add_library(pitlab::scenes ALIAS pitlab_scenes)
target_link_libraries(pitlab_scenes INTERFACE pitlab::core)
