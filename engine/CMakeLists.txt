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

add_executable(wingbeat cli/main.cpp)
target_link_libraries(wingbeat PRIVATE wb_study wb_warnings)
# `wingbeat render` execs wingbeat-render (next to wingbeat): the simulation binary does not
# load OSMesa, LLVM, FreeType or libpng
add_executable(wingbeat-render cli/render_main.cpp)
target_link_libraries(wingbeat-render PRIVATE wb_report wb_warnings)
add_dependencies(wingbeat wingbeat-render)
