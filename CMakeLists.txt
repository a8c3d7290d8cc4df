cmake_minimum_required(VERSION 3.25)
project(wingbeat VERSION 0.1.0 LANGUAGES CXX)

# wingbeat: flapping (insect) flight simulation engine and service.
# Layers (engine/): core <- model <- kinematics <- aero <- energetics <- study <- cli.
# Each layer is one static library linking only leftward; scripts/check-layers.sh (a test)
# fails a wrong-direction include.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WB_WERROR "Treat warnings as errors in wingbeat's own code" ON)
option(WB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WB_BUILD_BENCH "Build Google Benchmark programs" ON)
option(WB_BUILD_TESTS "Build GoogleTest suites" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_path(VALIJSON_INCLUDE_DIR valijson/validator.hpp REQUIRED)

add_library(wb_warnings INTERFACE)
target_compile_options(wb_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wno-restrict $<$<BOOL:${WB_WERROR}>:-Werror>)
# -Wno-restrict: GCC 12 false positive in std::string concatenation (GCC bug 105329)
if(WB_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside libstdc++ (std::regex, used by
  # valijson) when instrumenting; they are not in our code
  target_compile_options(wb_warnings INTERFACE -Wno-maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# LLVM's lld links the ~30 programs faster than GNU ld, most under the sanitizers
# (docs/PERFORMANCE.md "Build time"; scripts/setup.sh installs it); GNU ld where it is missing
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld WB_HAVE_LLD)
if(WB_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# precompiled headers (engine/CMakeLists.txt; docs/PERFORMANCE.md "Build time")
set(WB_PCH_STD <algorithm> <array> <cmath> <complex> <functional> <map> <memory> <optional>
  <span> <string> <string_view> <vector>)
set(WB_PCH_ENGINE <Eigen/Dense> ${WB_PCH_STD})
set(WB_PCH_STUDY <Eigen/Dense> <nlohmann/json.hpp> ${WB_PCH_STD})

set(WB_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(engine)
add_subdirectory(server)

if(WB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WB_BUILD_BENCH AND NOT WB_SANITIZE)
  add_subdirectory(bench)
endif()
