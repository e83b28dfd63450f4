cmake_minimum_required(VERSION 3.25)
project(relrad VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RELRAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RELRAD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RELRAD_TESTS "Build the tests and benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(RELRAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RELRAD_FUZZ)
  # Coverage instrumentation for every library; only tests/fuzz targets link libFuzzer's main.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RELRAD_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian 12 packages. CGAL must be found last (it prepends its own Find modules).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED CONFIG)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOCore IOXML)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED CONFIG)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CGAL REQUIRED)

set(RELRAD_VERSION ${PROJECT_VERSION})

# The CIE 1931 2-degree colour-matching functions (1 nm, 360-830 nm) are compiled in from the
# CSV kept beside the spectra code, so the binary needs no data files at run time.
set(CIE_CSV ${CMAKE_CURRENT_SOURCE_DIR}/radiosity/data/cie1931_2deg_1nm.csv)
set(CIE_INC ${CMAKE_CURRENT_BINARY_DIR}/generated/cie1931_table.inc)
file(STRINGS ${CIE_CSV} cie_lines)
list(POP_FRONT cie_lines)
set(cie_body "")
foreach(line IN LISTS cie_lines)
  string(APPEND cie_body "{${line}},\n")
endforeach()
file(CONFIGURE OUTPUT ${CIE_INC} CONTENT "${cie_body}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CIE_CSV})

# The browser viewer (view/web/: HTML and plain WebGL2 JavaScript, no third-party code) is
# compiled in as byte arrays, so `relrad export` writes it without the source tree.
set(WEB_FILES index.html viewer.js renderer.js colour.js colour_check.html)
set(WEB_INC ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.inc)
set(web_arrays "")
set(web_table "")
set(web_index 0)
foreach(name IN LISTS WEB_FILES)
  set(web_file ${CMAKE_CURRENT_SOURCE_DIR}/view/web/${name})
  file(READ ${web_file} web_hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," web_hex "${web_hex}")
  string(APPEND web_arrays "const unsigned char web_asset_${web_index}[] = {${web_hex}};\n")
  string(APPEND web_table "  {\"${name}\", web_asset_${web_index}},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${web_file})
  math(EXPR web_index "${web_index} + 1")
endforeach()
file(CONFIGURE OUTPUT ${WEB_INC}
     CONTENT "${web_arrays}const WebAsset assets[] = {\n${web_table}};\n")

# A library is every *.cpp under its folder, subfolders included (io/ groups its code by role:
# cli/, formats/<format>/, guards/); io/cli/main/ holds the executable's main, not library code.
function(relrad_library name)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "/io/cli/main/")
  # The OpenImageIO half of image writing is the module relrad_image, below.
  list(FILTER sources EXCLUDE REGEX "/io/formats/image/image_(file|module)\\.cpp$")
  add_library(relrad_${name} STATIC ${sources})
  target_include_directories(relrad_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(relrad_${name} PUBLIC RELRAD_VERSION="${RELRAD_VERSION}")
endfunction()

# Core: mesh <- radiosity <- view. Only io touches files and formats.
relrad_library(mesh)
target_link_libraries(relrad_mesh PUBLIC Eigen3::Eigen OpenMeshCore OpenMeshTools embree TBB::tbb
                                  PRIVATE CGAL::CGAL)
relrad_library(radiosity)
target_link_libraries(relrad_radiosity PUBLIC relrad_mesh)
relrad_library(view)
target_link_libraries(relrad_view PUBLIC relrad_radiosity)
relrad_library(io)
target_link_libraries(relrad_io PUBLIC relrad_view nlohmann_json::nlohmann_json CLI11::CLI11
                                       VTK::CommonCore VTK::CommonDataModel VTK::IOCore VTK::IOXML)

# Image writing through OpenImageIO is a module that relrad loads when it first writes an image
# (io/formats/image/image_module.hpp): OpenImageIO's ~260 shared libraries cost 0.3 s of every
# start otherwise. Its other symbols come from the executable (ENABLE_EXPORTS); its own functions
# bind inside it (-Bsymbolic-functions), not to relrad's loaders of the same name.
add_library(relrad_image MODULE io/formats/image/image_file.cpp io/formats/image/image_module.cpp)
target_include_directories(relrad_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(relrad_image PRIVATE RELRAD_VERSION="${RELRAD_VERSION}")
target_link_libraries(relrad_image PRIVATE PkgConfig::OIIO nlohmann_json::nlohmann_json
                                           Eigen3::Eigen OpenMeshCore embree TBB::tbb)
target_link_options(relrad_image PRIVATE -Wl,-Bsymbolic-functions)
target_compile_definitions(relrad_io PRIVATE RELRAD_IMAGE_MODULE="$<TARGET_FILE:relrad_image>")

add_executable(relrad io/cli/main/relrad_main.cpp)
target_link_libraries(relrad PRIVATE relrad_io)
set_target_properties(relrad PROPERTIES ENABLE_EXPORTS ON)
add_dependencies(relrad relrad_image)

if(RELRAD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
