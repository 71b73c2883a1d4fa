find_package(benchmark REQUIRED)
add_executable(pitlab_bench georef_bench.cpp helmert_bench.cpp io_bench.cpp scene_bench.cpp sim_bench.cpp)
target_link_libraries(pitlab_bench PRIVATE pitlab_warnings pitlab::core pitlab::scenes pitlab::sim pitlab::estimators benchmark::benchmark)
