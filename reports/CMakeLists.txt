# reports: see README.md. No sources yet: an INTERFACE target until the first one lands.
add_library(pitlab_reports INTERFACE)
add_library(pitlab::reports ALIAS pitlab_reports)
target_link_libraries(pitlab_reports INTERFACE pitlab::core)
