# dem2d: the reference solver (rigid discs, Moreau-Jean, bipotential Gauss-Seidel).
cmake_minimum_required(VERSION 3.18)
project(dem2d VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2 plus FMA/AVX2 of this machine class would break bit-identity across hosts: keep
# the portable x86-64 baseline; no -ffast-math (NaN detection must keep working).
# -ffp-contract=off: no fused multiply-add either where a function enables AVX-512 (which
# brings FMA), so that its lanes round as the scalar ones (contact_kernel_avx512.cpp).
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -ffp-contract=off)

find_package(tomlplusplus REQUIRED)   # Debian libtomlplusplus-dev (compiled library)
find_package(GTest REQUIRED)          # Debian libgtest-dev
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # Debian libssl-dev: run.json's SHA-256
find_package(nlohmann_json 3 REQUIRED)  # Debian nlohmann-json3-dev: run.json
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # Debian libeigen3-dev: Newton's sparse algebra
# SuiteSparse's KLU (Debian libsuitesparse-dev, no CMake config there): Newton's sparse LU.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu amd colamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib} ${lib} REQUIRED)
  list(APPEND KLU_LIBRARIES ${SUITESPARSE_${lib}})
endforeach()
# GLPK (Debian libglpk-dev) has no CMake config: the LP of the infeasibility certificate.
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)

# scenes/schema.toml is the one source of truth: embedded into the binary at build time,
# regenerated whenever the file changes.
set(SCHEMA_FILE ${CMAKE_CURRENT_SOURCE_DIR}/../scenes/schema.toml)
set(SCHEMA_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/schema_text.cpp)
add_custom_command(
  OUTPUT ${SCHEMA_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${SCHEMA_FILE} -DOUT=${SCHEMA_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_schema.cmake
  DEPENDS ${SCHEMA_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_schema.cmake
  COMMENT "Embedding scenes/schema.toml")

# Version line: project version plus the git commit when there is one (configure time).
execute_process(COMMAND git -C ${CMAKE_CURRENT_SOURCE_DIR} rev-parse --short HEAD
                OUTPUT_VARIABLE DEM2D_GIT ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT DEM2D_GIT)
  set(DEM2D_GIT "no-commit")
endif()
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

# src/core: the physics library; src/io: the formats (scene, schema, grains, run output,
# fc2d dumps); src/tools: the dem2d commands (run, pack, tile, local-solve, bench-step).
set(SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${SRC}/core/*.cpp ${SRC}/io/*.cpp ${SRC}/tools/*.cpp)
list(REMOVE_ITEM CORE_SOURCES ${SRC}/tools/main.cpp)
add_library(dem2d_core STATIC ${CORE_SOURCES} ${SCHEMA_CPP})
# Unity batches: each batch parses toml++, Eigen, nlohmann-json and GoogleTest once instead of
# once per file, which halves a clean build on 2 cores (the build is a third of a fresh
# `make test`). Results are bit-identical (ISO C++ mode: no FP contraction across inlining).
# -DDEM2D_UNITY_BUILD=OFF for one object per file while editing.
option(DEM2D_UNITY_BUILD "compile sources in unity batches (faster clean builds)" ON)
set_target_properties(dem2d_core PROPERTIES UNITY_BUILD ${DEM2D_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 16)
target_include_directories(dem2d_core PUBLIC ${SRC}/core ${SRC}/io ${SRC}/tools
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(dem2d_core PUBLIC tomlplusplus::tomlplusplus Eigen3::Eigen
                      nlohmann_json::nlohmann_json OpenSSL::Crypto)
target_include_directories(dem2d_core PRIVATE ${GLPK_INCLUDE_DIR})
target_link_libraries(dem2d_core PRIVATE ${GLPK_LIBRARY})
target_include_directories(dem2d_core PUBLIC ${KLU_INCLUDE_DIR})
target_link_libraries(dem2d_core PUBLIC ${KLU_LIBRARIES})

add_executable(dem2d ${SRC}/tools/main.cpp)
target_link_libraries(dem2d PRIVATE dem2d_core)

enable_testing()
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.cpp)
add_executable(dem2d_tests ${TEST_SOURCES})
set_target_properties(dem2d_tests PROPERTIES UNITY_BUILD ${DEM2D_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 12)
target_link_libraries(dem2d_tests PRIVATE dem2d_core GTest::gtest GTest::gtest_main)
include(GoogleTest)
# Tests read scenes/verification/*.toml: they run from the repository root.
gtest_discover_tests(dem2d_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/.. DISCOVERY_TIMEOUT 60)

# Checks against the Python side of the repository (Debian's interpreter, see README).
set(DEM2D_PYTHON /usr/bin/python3 CACHE FILEPATH "interpreter of the comparison package")
if(EXISTS ${DEM2D_PYTHON})
  foreach(check validator_diff check_run_output invalid_scenes_check)
    add_test(NAME python.${check}
             COMMAND ${DEM2D_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/${check}.py $<TARGET_FILE:dem2d>
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/..)
  endforeach()
endif()

# Fuzzing the scene and grains loaders (issue 14). ctest replays the corpus through the
# target (no libFuzzer needed); `make fuzz` configures a clang build with DEM2D_FUZZ=ON
# and runs libFuzzer with AddressSanitizer (leaks included) on the loaders' sources.
add_executable(fuzz_replay fuzz/fuzz_loaders.cpp)
target_compile_definitions(fuzz_replay PRIVATE FUZZ_REPLAY)
target_link_libraries(fuzz_replay PRIVATE dem2d_core)
file(GLOB FUZZ_CORPUS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/*)
add_test(NAME fuzz.replay_corpus COMMAND fuzz_replay ${FUZZ_CORPUS})
option(DEM2D_FUZZ "build the libFuzzer target fuzz_loaders (needs clang)" OFF)
if(DEM2D_FUZZ)
  set(LOADER_SOURCES scene.cpp grains_csv.cpp schema.cpp toml_node.cpp pyfmt.cpp sha256.cpp)
  list(TRANSFORM LOADER_SOURCES PREPEND ${SRC}/io/)
  add_executable(fuzz_loaders fuzz/fuzz_loaders.cpp ${LOADER_SOURCES} ${SRC}/core/grid.cpp ${SCHEMA_CPP})
  target_include_directories(fuzz_loaders PRIVATE ${SRC}/core ${SRC}/io ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_options(fuzz_loaders PRIVATE -g -fsanitize=fuzzer,address)
  target_link_options(fuzz_loaders PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(fuzz_loaders PRIVATE tomlplusplus::tomlplusplus OpenSSL::Crypto)
endif()
