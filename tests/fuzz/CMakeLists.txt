# libFuzzer targets (issue 28), built only with -DPITLAB_FUZZ=ON by clang (scripts/fuzz), each
# linked with -fsanitize=fuzzer on libraries compiled with -fsanitize=address,undefined and
# fuzzer-no-link (the build's CMAKE_CXX_FLAGS, set by scripts/fuzz).
set(PITLAB_FUZZ_TARGETS ply cloud_csv cloud_xyz gcp_csv polygon_csv polygon_geojson image_list colmap yaml gates helmert_pairs odm_coords)
add_custom_target(pitlab_fuzz_all)
foreach(t IN LISTS PITLAB_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE PITLAB_FUZZ_${t})
  target_link_libraries(fuzz_${t} PRIVATE pitlab::core pitlab::validation)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(pitlab_fuzz_all fuzz_${t})
endforeach()
# The Helmert pairs reader (estimators/helmert_io.cpp, which needs nothing of estimators but a
# header) is compiled into its target rather than building the whole estimators library sanitized.
target_sources(fuzz_helmert_pairs PRIVATE ${PROJECT_SOURCE_DIR}/estimators/src/helmert_io.cpp)
target_include_directories(fuzz_helmert_pairs PRIVATE ${PROJECT_SOURCE_DIR}/estimators/include)
