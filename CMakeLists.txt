cmake_minimum_required(VERSION 3.25)
project(FIRES VERSION 0.1 LANGUAGES C CXX)

# FIRES: fast interactive reverse engineering. See README.md and docs/.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FIRES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIRES_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FIRES_BUILD_BENCHMARKS "Build tools/bench and tools/experiments (no test needs them)" ON)

# Every binary lands in build/bin (docs/architecture.md §5).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
if(FIRES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12's -Wmaybe-uninitialized reports false positives inside libstdc++ (<regex>,
  # std::function) once sanitizer instrumentation is on; the Release build keeps the warning.
  add_compile_options(-Wno-maybe-uninitialized)
  # -O1 -g1 after the build type's flags (the last level wins): half the compile time of -O2 -g
  # (measured 46 s vs 94 s CPU on mesh_validation.cpp), and line tables are all a sanitizer
  # report needs. This build exists to run the tests, so its compile time is CI time.
  add_compile_options(-O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(FIRES_SANITIZE=1)
endif()

# Dependencies: all from Debian 12 packages (tools/setup.sh installs them).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(cppzmq REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(doctest REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(FlatBuffers REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BLUEZ REQUIRED IMPORTED_TARGET bluez)
pkg_check_modules(LIBV4L2 REQUIRED IMPORTED_TARGET libv4l2)

include(CTest)
include(tools/cmake/fires.cmake)

# Core layers, in dependency order.
add_subdirectory(msgs)
add_subdirectory(yaml)
add_subdirectory(args)
add_subdirectory(graph)
if(EXISTS ${CMAKE_SOURCE_DIR}/geometry/CMakeLists.txt)
  add_subdirectory(geometry)
endif()
add_subdirectory(motion)
add_subdirectory(vision)
add_subdirectory(render)
if(EXISTS ${CMAKE_SOURCE_DIR}/geometry/CMakeLists.txt)
  add_subdirectory(sketch)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/firmware-sim/CMakeLists.txt)
  add_subdirectory(firmware-sim)
endif()

# Nodes and tools are discovered, so adding one never edits this file.
fires_add_subdirectories(nodes)
fires_add_subdirectories(tools)
add_subdirectory(tests)
