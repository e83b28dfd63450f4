# libFuzzer targets (clang, ASan + UBSan): configure with -DRELRAD_FUZZ=ON; .ci/fuzz runs them.
# Each target's seed corpus is tests/fuzz/corpus/<target without "fuzz_">.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzz_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE relrad_io)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE RELRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
