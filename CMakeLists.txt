cmake_minimum_required(VERSION 3.22)
project(polibot LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
include(cmake/polibot_resources.cmake)
# Java jars (LCM types for lcm-spy, the SpyCheck test driver) live with the other shared files.
set(POLIBOT_JAVA_DIR ${POLIBOT_STAGE_SHARE_DIR}/java)
file(MAKE_DIRECTORY ${POLIBOT_JAVA_DIR})

option(POLIBOT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
add_compile_options(-Wall -Wextra -Werror)
# Every test's TIMEOUT is multiplied by POLIBOT_TEST_TIMEOUT_FACTOR (cmake/polibot.cmake). The
# sanitizer build (`make test-asan`: Debug, -O0) runs the simulator-heavy tests 20-75x slower than
# RelWithDebInfo (measured 2026-12-24: closed-loop site 1.5 s -> over 60 s, planner hostile
# 1.75 s -> 132 s), so there the factor is 10: a timeout guards against a hang, not speed.
if(POLIBOT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  set(POLIBOT_TEST_TIMEOUT_FACTOR 10)
else()
  set(POLIBOT_TEST_TIMEOUT_FACTOR 1)
endif()
# libFuzzer targets (tests/fuzz, clang only): every library is built with coverage instrumentation
# and ASan/UBSan; tests/fuzz links the fuzz executables with -fsanitize=fuzzer. Driven by
# tools/fuzz/run_fuzz.sh (`make fuzz`, and the bounded smoke test that `make test` runs).
option(POLIBOT_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(POLIBOT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies, found the standard way ---------------------------------------------------
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(GDAL REQUIRED)
find_package(ompl REQUIRED)
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(Java REQUIRED COMPONENTS Development)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
# Double precision Bullet only: never mix bullet and bullet-float64 in one binary.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_path(LIBLINEAR_INCLUDE_DIR NAMES linear.h PATH_SUFFIXES liblinear REQUIRED)
find_library(LIBLINEAR_LIBRARY NAMES linear REQUIRED)
add_library(polibot_liblinear INTERFACE)
target_include_directories(polibot_liblinear SYSTEM INTERFACE ${LIBLINEAR_INCLUDE_DIR})
target_link_libraries(polibot_liblinear INTERFACE ${LIBLINEAR_LIBRARY})
add_library(polibot_ompl INTERFACE)
target_include_directories(polibot_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(polibot_ompl INTERFACE ${OMPL_LIBRARIES})
add_library(polibot_opencv INTERFACE)
target_include_directories(polibot_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(polibot_opencv INTERFACE ${OpenCV_LIBS})

find_program(PYTHON3 python3 REQUIRED)
# Optional compiler cache for developers (not needed to build or run the product).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
find_program(UNSHARE unshare)

enable_testing()
include(GoogleTest)
include(cmake/polibot.cmake)

# The source tree, for test binaries only (compile definition POLIBOT_SOURCE_DIR; never for a
# binary that is installed: those find their files at run time, see resources.hpp).
set(POLIBOT_SOURCE_DIR ${CMAKE_SOURCE_DIR})

# Stack-wide configuration and data shipped with the product.
polibot_config(params/world.yaml tools/deploy/rover_stack.yaml)
polibot_share(DEST data FILES data/README.md data/thesis-reference.json)
foreach(_class CONCRETE DIRT_ROAD PLOUGHED UNPLOUGHED)
  file(GLOB _runs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/data/vulpi/${_class}/*.csv)
  polibot_share(DEST data/vulpi/${_class} FILES ${_runs})
endforeach()
polibot_share(DEST data/vulpi FILES data/vulpi/README.md)

add_subdirectory(lcmtypes)
add_subdirectory(firmware)
add_subdirectory(onboard)
add_subdirectory(sim)
add_subdirectory(tools)
add_subdirectory(tests)
include(cmake/polibot_install.cmake)
