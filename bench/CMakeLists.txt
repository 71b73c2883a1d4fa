find_package(benchmark REQUIRED)
find_package(TBB REQUIRED)
add_executable(pitlab_bench clouds_bench.cpp georef_bench.cpp helmert_bench.cpp io_bench.cpp m3c2_bench.cpp scene_bench.cpp sim_bench.cpp)
target_link_libraries(pitlab_bench PRIVATE pitlab_warnings pitlab::core pitlab::scenes pitlab::sim pitlab::estimators benchmark::benchmark TBB::tbb)
target_compile_definitions(pitlab_bench PRIVATE PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The issue-8 epoch pair as files for the peer tools, and the scorer of their transforms.
add_executable(pit_pair_tool pit_pair_tool.cpp)
target_link_libraries(pit_pair_tool PRIVATE pitlab_warnings pitlab::core pitlab::scenes pitlab::estimators spdlog::spdlog)
target_compile_definitions(pit_pair_tool PRIVATE PITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Peer ICPs for bench/icp_vs_peers.sh, built when their Debian packages are installed
# (scripts/install-deps --peers). They are benchmarks of other libraries, not part of pitlab.
add_subdirectory(peers)
