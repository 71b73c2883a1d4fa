find_package(benchmark REQUIRED)
add_executable(pitlab_bench clouds_bench.cpp georef_bench.cpp helmert_bench.cpp io_bench.cpp scene_bench.cpp sim_bench.cpp)
target_link_libraries(pitlab_bench PRIVATE pitlab_warnings pitlab::core pitlab::scenes pitlab::sim pitlab::estimators benchmark::benchmark)

# The issue-8 epoch pair as files for the peer tools, and the scorer of their transforms.
add_executable(pit_pair_tool pit_pair_tool.cpp)
target_link_libraries(pit_pair_tool PRIVATE pitlab_warnings pitlab::core pitlab::scenes pitlab::estimators spdlog::spdlog)

# Peer ICPs for bench/icp_vs_peers.sh, built when their Debian packages are installed
# (scripts/install-deps --peers). They are benchmarks of other libraries, not part of pitlab.
add_subdirectory(peers)
