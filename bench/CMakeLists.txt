# Google Benchmark programs (docs/PERFORMANCE.md). Not built under the sanitizers.
find_package(benchmark REQUIRED)

add_executable(wb_bench bench_blade_element.cpp)
target_sources(wb_bench PRIVATE bench_control.cpp) # seed 003 pitch control (docs/CONTROL.md)
target_sources(wb_bench PRIVATE bench_flight.cpp) # trim, derivatives, free flight (docs/FLIGHT.md)
target_link_libraries(wb_bench PRIVATE wb_study benchmark::benchmark wb_warnings)

# wb_bench_cfd: the Navier-Stokes step per cell (engine/cfd, docs/PERFORMANCE.md "CFD")
add_executable(wb_bench_cfd bench_cfd.cpp)
target_link_libraries(wb_bench_cfd PRIVATE wb_fsi benchmark::benchmark wb_warnings)
# wb_cfd_cylinder: the wingbeat half of the Re = 100 cylinder against OpenFOAM
# (bench/cfd_cylinder/compare.sh)
add_executable(wb_cfd_cylinder cfd_cylinder/wingbeat_cylinder.cpp)
target_link_libraries(wb_cfd_cylinder PRIVATE wb_cfd wb_warnings)

# wb_seed001_hover: seed 001's flexible-versus-rigid hover from the 2D strip (recorded
# validation, docs/CFD.md "Flexible wing")
add_executable(wb_seed001_hover flexible_wing/wingbeat_seed001.cpp)
target_link_libraries(wb_seed001_hover PRIVATE wb_flight wb_warnings)

# wb_load: HTTP load test of wingbeat-server (bench/load.sh)
find_path(WB_BENCH_HTTPLIB_INCLUDE httplib.h REQUIRED)
find_library(WB_BENCH_HTTPLIB_LIBRARY cpp-httplib REQUIRED)
find_package(Threads REQUIRED)
add_executable(wb_load load_client.cpp)
target_include_directories(wb_load SYSTEM PRIVATE ${WB_BENCH_HTTPLIB_INCLUDE})
target_link_libraries(wb_load PRIVATE ${WB_BENCH_HTTPLIB_LIBRARY} nlohmann_json::nlohmann_json
  Threads::Threads wb_warnings)

add_executable(wb_bench_service bench_service.cpp)
target_link_libraries(wb_bench_service PRIVATE wbs_workers benchmark::benchmark wb_warnings)

# wb_bench_render: plot rendering (engine/render)
add_executable(wb_bench_render bench_render.cpp)
target_link_libraries(wb_bench_render PRIVATE wb_report benchmark::benchmark wb_warnings)

# precompiled headers of the engine (engine/CMakeLists.txt; docs/PERFORMANCE.md "Build time")
# (not wb_bench_render: the PCH brings out a false libstdc++ -Wstringop-overflow there, as
# for study/spec.cpp)
foreach(t wb_bench wb_bench_service)
  target_precompile_headers(${t} REUSE_FROM wb_pch_study)
endforeach()
foreach(t wb_bench_cfd wb_cfd_cylinder)
  target_precompile_headers(${t} REUSE_FROM wb_cfd)
endforeach()
