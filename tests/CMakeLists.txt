# One GoogleTest executable per folder (tests/<layer>/*_test.cpp mirrors engine/<layer>/).
# Unity builds: each test executable compiles as a few translation units, so GoogleTest,
# nlohmann-json and cpp-httplib are parsed once per batch rather than once per file (the
# suite's build time is most of its 20-minute budget; docs/PERFORMANCE.md "Build").
set(CMAKE_UNITY_BUILD ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)
find_package(GTest REQUIRED)
include(GoogleTest)

# validation cases: a library shared by the validation test and the report generator
file(GLOB WB_CASE_GROUPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_cases.cpp)
add_library(wb_validation STATIC validation/cases.cpp ${WB_CASE_GROUPS})
target_link_libraries(wb_validation PUBLIC wb_study PRIVATE wb_warnings)
target_include_directories(wb_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# the engine's precompiled header (engine/CMakeLists.txt). Not for the test executables nor
# validation_report: with a GCC 12 PCH, false -Warray-bounds / -Wstringop-overflow reports
# inside libstdc++'s std::string (inlined into our code, suppressed as a system header
# without the PCH) stop 4 of their unity files (docs/PERFORMANCE.md "Build time").
target_precompile_headers(wb_validation REUSE_FROM wb_pch_study)

add_executable(validation_report validation/report_main.cpp)
target_link_libraries(validation_report PRIVATE wb_validation wb_warnings)
target_compile_definitions(validation_report PRIVATE
  WB_RECORDED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/validation/recorded")

# The test executables are defined longest compile first (server/http, server/queue, flight,
# study, ...): Ninja starts ready jobs in the order of their definition, so the last jobs of
# the build are short ones and both cores stay busy to the end (docs/PERFORMANCE.md "Build
# time").

# the service: queue and store unit tests (in process), and HTTP, security and crash tests
# against the real wingbeat-server binary on an ephemeral port
find_path(WB_HTTPLIB_INCLUDE httplib.h REQUIRED)
find_library(WB_HTTPLIB_LIBRARY cpp-httplib REQUIRED)
foreach(dir http queue resilience)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/${dir}/*_test.cpp)
  if(srcs)
    add_executable(test_server_${dir} ${srcs})
    target_link_libraries(test_server_${dir} PRIVATE wbs_workers GTest::gtest GTest::gtest_main
      wb_warnings)
    target_include_directories(test_server_${dir} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/server
      ${CMAKE_CURRENT_SOURCE_DIR})
    target_include_directories(test_server_${dir} SYSTEM PRIVATE ${WB_HTTPLIB_INCLUDE})
    target_compile_definitions(test_server_${dir} PRIVATE
      WB_SERVER_PATH="$<TARGET_FILE:wingbeat-server>"
      WB_CLI_PATH="$<TARGET_FILE:wingbeat>")
    add_dependencies(test_server_${dir} wingbeat-server wingbeat)
    gtest_discover_tests(test_server_${dir} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
foreach(t test_server_http test_server_resilience)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE ${WB_HTTPLIB_LIBRARY})
  endif()
endforeach()

foreach(dir flight study report render fsi structure aero kinematics cli model cfd core energetics
    validation)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(srcs)
    add_executable(test_${dir} ${srcs})
    target_link_libraries(test_${dir} PRIVATE wb_validation wb_report GTest::gtest GTest::gtest_main
      wb_warnings)
    target_compile_definitions(test_${dir} PRIVATE
      WB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      WB_CLI_PATH="$<TARGET_FILE:wingbeat>")
    add_dependencies(test_${dir} wingbeat)
    gtest_discover_tests(test_${dir} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# dependency direction of the engine layers (DESIGN.md)
add_test(NAME engine_layers COMMAND ${WB_SOURCE_DIR}/scripts/check-layers.sh)

# the browser front end (web/): playwright-core drives Debian's Chromium headless against a
# real server on an ephemeral port (tests/web/README.md); needs `npm ci --prefix tests/web`
# (scripts/setup.sh runs it)
find_program(WB_NODE node REQUIRED)
add_test(NAME web_browser COMMAND ${WB_NODE} ${WB_SOURCE_DIR}/tests/web/run.mjs
         $<TARGET_FILE:wingbeat-server> $<TARGET_FILE:wingbeat> ${WB_SOURCE_DIR}/web)
set_tests_properties(web_browser PROPERTIES TIMEOUT 300)
