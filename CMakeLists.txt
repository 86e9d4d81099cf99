cmake_minimum_required(VERSION 3.25)
project(flotilla VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# The whole stack is found here so later work only adds code (all Debian 12 packages).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Torch REQUIRED)
# cblas_sgemm for the learner's MLP passes; Debian's alternatives make it OpenBLAS at run time.
find_package(BLAS REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# libxsmm's JIT kernels for the learner's narrow matrix products (learner/small_gemm.cc).
pkg_check_modules(XSMM REQUIRED IMPORTED_TARGET libxsmm)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenSSL REQUIRED)  # DDS Security material checks (common/dds/security.cc)
find_package(spdlog REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)

# Warnings apply to our own code; imported targets' headers are SYSTEM includes.
set(FLOTILLA_WARNINGS -Wall -Wextra -Wpedantic)
option(FLOTILLA_FUZZ "link the tests/fuzz targets with libFuzzer (clang; see deploy/run.sh fuzz)" OFF)
# No fused multiply-add contraction anywhere: the golden-hash determinism tests compare the
# simulator's results bit for bit across builds and machines.
add_compile_options(-ffp-contract=off)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(policy)
add_subdirectory(actor)
add_subdirectory(learner)
add_subdirectory(tools)
# The libraries the Python module links into its shared object are position independent;
# without semantic interposition they inline as in the executables.
foreach(lib flotilla_idl flotilla_common flotilla_sim flotilla_sim_image flotilla_policy)
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
endforeach()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(python)
