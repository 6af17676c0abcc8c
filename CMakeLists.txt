cmake_minimum_required(VERSION 3.22)
project(fusionmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FUSIONMAP_BUILD_TESTS "Build the unit tests" ON)
option(FUSIONMAP_BUILD_BENCH "Build the benchmarks" ON)
option(FUSIONMAP_ROS "Build the ROS 1 node fusionmap_node (Debian's roscpp; see src/ros/)" OFF)
# Unity builds: each target's sources compiled in batches of 8 per translation unit, so that the
# heavy headers (Eigen, OpenCV, Ceres, CLI11) are parsed and their templates instantiated once per
# batch, not once per file: a clean build does about 40 % less compile work.
option(FUSIONMAP_UNITY_BUILD "Compile each target's sources in batches (CMake unity builds)" ON)
set(CMAKE_UNITY_BUILD ${FUSIONMAP_UNITY_BUILD})
option(FUSIONMAP_FUZZ "Build the libFuzzer targets with ASan and UBSan (clang; see scripts/fuzz.sh)" OFF)
if(FUSIONMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FUSIONMAP_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every library instrumented for coverage and checked by the sanitizers; UBSan findings abort.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(BZip2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres 2 REQUIRED)
find_package(SQLite3 REQUIRED)

if(FUSIONMAP_ROS)
  # catkin's CMake runs Python; the first python3 on PATH may not be Debian's, which has catkin_pkg.
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for catkin's CMake")
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for catkin's CMake")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

# Where the built-in scenarios and reference configs live, so the CLI finds them from any working directory.
set(FUSIONMAP_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(src)
if(FUSIONMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FUSIONMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(FUSIONMAP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
