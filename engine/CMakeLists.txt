# One static library per layer; each links only the layers to its left (DESIGN.md). All
# layers share the include root engine/, so the direction of includes is enforced by
# scripts/check-layers.sh (the engine_layers test), not by the link graph.
function(wb_layer name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX ".*/main\\.cpp$")
  if(NOT srcs) # a layer whose code is all in headers so far
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/empty_${name}.cpp "// empty layer ${name}\n")
    set(srcs ${CMAKE_CURRENT_BINARY_DIR}/empty_${name}.cpp)
  endif()
  add_library(wb_${name} STATIC ${srcs})
  target_include_directories(wb_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(wb_${name} PRIVATE wb_warnings)
endfunction()

find_package(PkgConfig REQUIRED)
wb_layer(core)
target_link_libraries(wb_core PUBLIC Eigen3::Eigen)
wb_layer(model)
target_link_libraries(wb_model PUBLIC wb_core)
wb_layer(kinematics)
target_link_libraries(wb_kinematics PUBLIC wb_model)
wb_layer(aero)
target_link_libraries(wb_aero PUBLIC wb_kinematics)
# incompressible Navier-Stokes on Cartesian grids (2D and 3D), immersed bodies: FFTW for the
# pressure Poisson solve (serial 1D plans run by our own OpenMP threads), OpenMP threads for
# the stencils
find_package(OpenMP REQUIRED)
pkg_check_modules(WB_FFTW REQUIRED IMPORTED_TARGET fftw3)
wb_layer(cfd)
target_link_libraries(wb_cfd PUBLIC wb_aero OpenMP::OpenMP_CXX PRIVATE PkgConfig::WB_FFTW)
# structures (hinge, beams, cantilever analysis) and their coupling to the aerodynamics
wb_layer(structure)
target_link_libraries(wb_structure PUBLIC wb_cfd)
wb_layer(fsi)
target_link_libraries(wb_fsi PUBLIC wb_structure)
# rigid-body flight dynamics, trim, stability derivatives, closed-loop control and fitting
wb_layer(flight)
target_link_libraries(wb_flight PUBLIC wb_fsi)
wb_layer(energetics)
target_link_libraries(wb_energetics PUBLIC wb_flight)
include(${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake)
wb_embed_documents(${CMAKE_CURRENT_BINARY_DIR}/generated/embedded.cpp)
wb_layer(study)
target_sources(wb_study PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded.cpp)
target_link_libraries(wb_study PUBLIC wb_energetics nlohmann_json::nlohmann_json)
target_include_directories(wb_study SYSTEM PRIVATE ${VALIJSON_INCLUDE_DIR})
target_compile_definitions(wb_study PRIVATE WB_SCHEMA_DIR="${WB_SOURCE_DIR}/schemas"
  WB_VERSION="${PROJECT_VERSION}")

# off-screen plots: OSMesa (software OpenGL), FreeType text, libpng output (engine/render)
pkg_check_modules(WB_GFX REQUIRED IMPORTED_TARGET osmesa freetype2 libpng)
wb_layer(render)
target_link_libraries(wb_render PUBLIC wb_core PRIVATE PkgConfig::WB_GFX)
# result documents and sweep tables -> figures
wb_layer(report)
target_link_libraries(wb_report PUBLIC wb_render wb_study)

# Precompiled headers (docs/PERFORMANCE.md "Build time"). Every engine source includes
# core/types.hpp, that is <Eigen/Dense>: about 2 s of parsing per file. One PCH per set of
# compile flags, shared with REUSE_FROM: wb_core's (no OpenMP) for the layers below wb_cfd and
# render; wb_cfd's (-fopenmp, from its public OpenMP link) up to energetics; wb_pch_study's
# (-fopenmp, with nlohmann-json) for study, report, the programs and the service. The lists
# are in the top-level CMakeLists.txt.
target_precompile_headers(wb_core PRIVATE ${WB_PCH_ENGINE})
foreach(t wb_model wb_kinematics wb_aero wb_render)
  target_precompile_headers(${t} REUSE_FROM wb_core)
endforeach()
target_precompile_headers(wb_cfd PRIVATE ${WB_PCH_ENGINE})
foreach(t wb_structure wb_fsi wb_flight wb_energetics)
  target_precompile_headers(${t} REUSE_FROM wb_cfd)
endforeach()
# wb_pch_study only builds that PCH: GCC refuses a PCH built with -D macros that the user does
# not define (wb_study's WB_SCHEMA_DIR), and the PCH must not be built with them. spec.cpp
# compiles without it: with the PCH, GCC 12 reports a false -Wstringop-overflow inside
# libstdc++ (std::string::replace inlined from valijson) that is suppressed in a system header.
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/pch_study.cpp
  CONTENT "// generated: the translation unit that builds wb_study's precompiled header\n")
add_library(wb_pch_study OBJECT ${CMAKE_CURRENT_BINARY_DIR}/generated/pch_study.cpp)
target_link_libraries(wb_pch_study PRIVATE wb_energetics nlohmann_json::nlohmann_json
  wb_warnings)
target_precompile_headers(wb_pch_study PRIVATE ${WB_PCH_STUDY})
foreach(t wb_study wb_report)
  target_precompile_headers(${t} REUSE_FROM wb_pch_study)
endforeach()
set_source_files_properties(study/spec.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

# Unity groups (docs/PERFORMANCE.md "Build time"): files that share heavy templates (nlohmann-json
# in study, Eigen's QR and eigen-solvers in flight) compile as one translation unit each, so
# those templates are instantiated and optimised once per group instead of once per file.
# Files whose file-local helpers share a name (study's fmt(), integer_in() and number_in();
# flight's kFlip) are in different groups; a file without a group compiles alone.
function(wb_unity_groups target)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set(group "")
  foreach(item ${ARGN})
    if(item MATCHES "^group:")
      string(REGEX REPLACE "^group:" "${target}_" group "${item}")
    else()
      set_source_files_properties(${item} PROPERTIES UNITY_GROUP ${group})
    endif()
  endforeach()
endfunction()
wb_unity_groups(wb_study
  group:1 study/cfd_run.cpp study/flight_spec.cpp study/chordwise_run.cpp study/analysis_json.cpp
  group:2 study/cfd_spec.cpp study/flight_run.cpp study/hinge_run.cpp
  group:3 study/flexible_wing_run.cpp study/control_run.cpp study/bending_run.cpp
  group:4 study/flexible_wing_spec.cpp study/run.cpp study/result_io.cpp study/cycle_series.cpp)
wb_unity_groups(wb_flight
  group:1 flight/pitch_control.cpp flight/least_squares.cpp flight/trim.cpp flight/dde.cpp
  group:2 flight/modes.cpp flight/stability.cpp flight/rigid_body.cpp
  group:3 flight/cycle_average.cpp flight/passive_coefficients.cpp)

add_executable(wingbeat cli/main.cpp)
target_link_libraries(wingbeat PRIVATE wb_study wb_warnings)
# `wingbeat render` execs wingbeat-render (next to wingbeat): the simulation binary does not
# load OSMesa, LLVM, FreeType or libpng
add_executable(wingbeat-render cli/render_main.cpp)
target_link_libraries(wingbeat-render PRIVATE wb_report wb_warnings)
add_dependencies(wingbeat wingbeat-render)
target_precompile_headers(wingbeat REUSE_FROM wb_pch_study)
target_precompile_headers(wingbeat-render REUSE_FROM wb_pch_study)
