find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source folder; every *.cpp under tests/<folder>/ (subfolders mirror
# the sources' rooms, e.g. tests/io/cli/) belongs to it. Test helpers are included relative to
# tests/<folder>/.
function(relrad_test_suite folder library)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE ${library} GTest::gtest_main)
  target_include_directories(test_${folder} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
  target_compile_definitions(test_${folder} PRIVATE
    RELRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RELRAD_BINARY="$<TARGET_FILE:relrad>")
  if(folder STREQUAL "io")
    add_dependencies(test_${folder} relrad)
  endif()
  # Further arguments are test properties of every test of the suite (e.g. LABELS browser).
  set(properties TIMEOUT 600 ${ARGN})
  gtest_discover_tests(test_${folder} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

relrad_test_suite(mesh relrad_mesh)
relrad_test_suite(radiosity relrad_radiosity)
relrad_test_suite(view relrad_view)
relrad_test_suite(io relrad_io)
# The EXR header tests write images in-process, through the image module
# (io/formats/image/image_module.hpp), whose undefined symbols resolve against the executable as
# they do in relrad: so test_io exports its symbols and holds all of relrad_view and relrad_io.
# They read the files back with OpenImageIO itself.
target_link_libraries(test_io PRIVATE PkgConfig::OIIO)
target_link_options(test_io PRIVATE "LINKER:--whole-archive" "$<TARGET_FILE:relrad_io>"
                    "$<TARGET_FILE:relrad_view>" "LINKER:--no-whole-archive")
set_target_properties(test_io PROPERTIES ENABLE_EXPORTS ON)
add_dependencies(test_io relrad_image)

# Reference points and accuracy measures (tests/support), shared by bench_accuracy and the
# accuracy tests in tests/accuracy.
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(relrad_reference STATIC ${support_sources})
target_include_directories(relrad_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(relrad_reference PUBLIC relrad_io)
relrad_test_suite(accuracy relrad_reference)

if(RELRAD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Benchmarks print figures; they are built here but run by hand (see README), never as tests.
# reference_tracer.cpp is a part of make_reference, not a program of its own.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
list(FILTER bench_sources EXCLUDE REGEX "/reference_tracer\\.cpp$")
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE relrad_io)
  if(name MATCHES "^(bench_accuracy|make_self_reference)$")
    target_link_libraries(${name} PRIVATE relrad_reference)
  endif()
  target_compile_definitions(${name} PRIVATE RELRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_sources(make_reference PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench/reference_tracer.cpp)

# Browser tests (tests/web/): the exported viewer in headless Chromium with software WebGL2.
# Labelled "browser"; they need Debian's chromium (.ci/run installs it) and fail without it.
# The example scenes are solved and exported once, by a fixture, for all of them.
relrad_test_suite(web relrad_io LABELS browser FIXTURES_REQUIRED web_examples)
if(TARGET test_web)
  # The browser tests read relrad's PNGs and Chromium's screenshots with OpenImageIO directly
  # (relrad itself loads it as a module, io/formats/image/image_module.hpp).
  target_link_libraries(test_web PRIVATE PkgConfig::OIIO)
  add_dependencies(test_web relrad)
  add_test(NAME web_solve_examples
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/solve_examples.sh $<TARGET_FILE:relrad>
                   ${PROJECT_SOURCE_DIR}/examples web_work
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(web_solve_examples PROPERTIES FIXTURES_SETUP web_examples LABELS browser
                                                     TIMEOUT 600)
endif()
