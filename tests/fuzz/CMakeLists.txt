# libFuzzer targets (issue 28), built only with -DPITLAB_FUZZ=ON by clang (scripts/fuzz), each
# linked with -fsanitize=fuzzer on libraries compiled with -fsanitize=address,undefined and
# fuzzer-no-link (the build's CMAKE_CXX_FLAGS, set by scripts/fuzz).
set(PITLAB_FUZZ_TARGETS ply cloud_csv cloud_xyz gcp_csv polygon_csv polygon_geojson image_list colmap yaml gates)
add_custom_target(pitlab_fuzz_all)
foreach(t IN LISTS PITLAB_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE PITLAB_FUZZ_${t})
  target_link_libraries(fuzz_${t} PRIVATE pitlab::core pitlab::validation)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  add_dependencies(pitlab_fuzz_all fuzz_${t})
endforeach()
