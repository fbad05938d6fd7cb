cmake_minimum_required(VERSION 3.18)
project(doac VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

option(DOAC_BUILD_TESTS "Build unit tests" ON)
option(DOAC_BUILD_BENCH "Build Google Benchmark targets" ON)
# Unity (jumbo) builds: each library and the doac binary compile their .cc
# files DOAC_UNITY_BATCH at a time in one translation unit, so the heavy
# headers (libtorch, OpenCV, nlohmann/json, CLI11) are parsed once per batch
# instead of once per file (README, "Performance": the first build's time).
# Tests stay one translation unit per file. File-local names must not
# collide within a folder (apps/doac/command.h).
option(DOAC_UNITY_BUILD "Compile libraries and the doac binary as unity sources" ON)
set(DOAC_UNITY_BATCH 8 CACHE STRING "source files per unity translation unit")

# libtorch: Debian's libtorch-dev by default. For a CUDA build point
# CMAKE_PREFIX_PATH at another libtorch, e.g. the one inside a pip PyTorch:
#   -DCMAKE_PREFIX_PATH=$(python3 -c 'import torch;print(torch.utils.cmake_prefix_path)')
find_package(Torch REQUIRED)

# One thread pool for all of perception. Debian's libtorch calls OpenBLAS for
# its GEMMs and libgomp (OpenMP) for everything else. The default OpenBLAS
# (libopenblas0-pthread) brings its own worker threads, which spin against
# ATen's OpenMP threads on a small machine; the OpenMP build of OpenBLAS
# (libopenblas0-openmp) runs its GEMMs on ATen's own OpenMP threads. When it
# is installed every doac binary finds it first, through an RPATH (not
# RUNPATH: it must also apply to libtorch's own dependencies). The measurements
# are in docs/models.md; `doac bench` reports which BLAS a process uses.
set(DOAC_OPENBLAS_OPENMP_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-openmp"
    CACHE PATH "folder of the OpenMP OpenBLAS build that doac binaries load first (empty = the system default)")
if(DOAC_OPENBLAS_OPENMP_DIR AND EXISTS "${DOAC_OPENBLAS_OPENMP_DIR}/libblas.so.3")
  message(STATUS "doac: OpenBLAS from ${DOAC_OPENBLAS_OPENMP_DIR} (OpenMP threads)")
  add_link_options(LINKER:--disable-new-dtags)
  list(APPEND CMAKE_BUILD_RPATH "${DOAC_OPENBLAS_OPENMP_DIR}")
  list(APPEND CMAKE_INSTALL_RPATH "${DOAC_OPENBLAS_OPENMP_DIR}")
else()
  message(WARNING "doac: libopenblas0-openmp is not installed: perception runs on the "
                  "system BLAS, whose threads compete with libtorch's (scripts/setup.sh installs it)")
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui features2d flann
             calib3d)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

if(DOAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# doac_library(NAME DIR DEPS...): one static library per src/ folder, made of
# every *.cc there except *_test.cc, plus one test binary of its *_test.cc.
function(doac_library name dir)
  file(GLOB _all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
  set(_srcs)
  set(_tests)
  foreach(f ${_all})
    if(f MATCHES "_test\\.cc$")
      list(APPEND _tests ${f})
    else()
      list(APPEND _srcs ${f})
    endif()
  endforeach()
  if(NOT _srcs)
    # A folder still being written: an empty library keeps the tree building.
    set(_srcs ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cc)
    file(WRITE ${_srcs} "// empty\n")
  endif()
  add_library(${name} STATIC ${_srcs})
  if(DOAC_UNITY_BUILD)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${DOAC_UNITY_BATCH})
  endif()
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARGN})
  if(DOAC_BUILD_TESTS AND _tests)
    add_executable(${name}_test ${_tests})
    target_link_libraries(${name}_test PRIVATE ${name} GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name}_test PRIVATE
      DOAC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      DOAC_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 120
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endif()
endfunction()

# Layers, bottom up. Only perception and train see torch headers.
doac_library(doac_core src/core yaml-cpp nlohmann_json::nlohmann_json Eigen3::Eigen
             Threads::Threads)
doac_library(doac_mavlink src/mavlink doac_core)
doac_library(doac_arsdk src/arsdk doac_core)
# DJI drones through the WildBridge app: HTTP commands, TCP telemetry, UDP discovery.
doac_library(doac_wildbridge src/wildbridge doac_core)
doac_library(doac_tracking src/tracking doac_core)
doac_library(doac_mission src/mission doac_tracking doac_core)
doac_library(doac_media src/media doac_core ${OpenCV_LIBS} PkgConfig::EXIV2)
find_package(OpenMP REQUIRED)  # SetThreadIntraOpThreads: the OpenMP runtime libtorch uses
doac_library(doac_perception src/perception doac_core ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
target_link_libraries(doac_perception PRIVATE ${TORCH_LIBRARIES})
target_precompile_headers(doac_perception PRIVATE <torch/script.h>)
doac_library(doac_sim src/sim doac_mission doac_media doac_core ${OpenCV_LIBS})
doac_library(doac_vehicle src/vehicle doac_mavlink doac_core)
# The simulator behind doac's vehicle interfaces (SimVehicle, SimAutopilot,
# simulated plants); the production vehicle library above never links it.
doac_library(doac_simlink src/simlink doac_sim doac_vehicle doac_mavlink doac_core)
# Its MAVLink tests fly the vehicle against the simulated autopilot.
if(TARGET doac_vehicle_test)
  target_link_libraries(doac_vehicle_test PRIVATE doac_simlink)
endif()
target_link_libraries(doac_vehicle PUBLIC doac_arsdk doac_wildbridge)
target_link_libraries(doac_simlink PUBLIC doac_arsdk doac_wildbridge)
doac_library(doac_train src/train doac_perception doac_core ${OpenCV_LIBS})
target_link_libraries(doac_train PRIVATE ${TORCH_LIBRARIES})
target_precompile_headers(doac_train REUSE_FROM doac_perception)
# The one mission loop (replay, simulation, SITL, live flight).
doac_library(doac_run src/run doac_simlink doac_vehicle doac_sim doac_mission doac_media
             doac_perception doac_core)
doac_library(doac_eval src/eval doac_run doac_simlink doac_vehicle doac_sim doac_mission
             doac_media doac_perception doac_core)

# Tests in perception/train build TorchScript fixtures, so they see torch too.
foreach(t doac_perception_test doac_train_test)
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE ${TORCH_LIBRARIES})
  endif()
endforeach()

# Video archives on a cluster: `doac batch` (docs/batch.md).
doac_library(doac_batch src/batch doac_eval doac_perception doac_media doac_core)

# The operator's live web view, review page and ground-station messages.
doac_library(doac_ui src/ui doac_run doac_mission doac_media doac_mavlink doac_core
             ${OpenCV_LIBS} PkgConfig::HTTPLIB)
# The operator's web pages (src/ui/web), compiled into doac_ui.
set(DOAC_WEB_FILES live.html review.html common.js style.css)
set(DOAC_WEB_NAMES kLiveHtml kReviewHtml kCommonJs kStyleCss)
list(TRANSFORM DOAC_WEB_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/ui/web/)
string(REPLACE ";" "|" _web_files "${DOAC_WEB_FILES}")
string(REPLACE ";" "|" _web_names "${DOAC_WEB_NAMES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/doac_web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/doac_web_assets.cc
          -DNAMESPACE=doac::ui -DFILES=${_web_files} -DNAMES=${_web_names}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${DOAC_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake VERBATIM)
target_sources(doac_ui PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/doac_web_assets.cc)
# Exports for re-identification: `doac export` (docs/export.md).
pkg_check_modules(XLSXWRITER REQUIRED IMPORTED_TARGET xlsxwriter)
doac_library(doac_export src/export doac_media doac_core PkgConfig::XLSXWRITER)
# Telling individuals apart by their coats: `doac identify` (docs/identify.md).
# Its appearance service answers the mission's on-board questions (mission/appearance.h).
# --model runs an embedding model through perception's torch-free Embedder.
doac_library(doac_identify src/identify doac_export doac_mission doac_perception doac_media
             doac_core ${OpenCV_LIBS})
# The simulator's re-ID metric (eval/reid_sim.h) identifies with it, and the
# mission loop asks its appearance service (identify/appearance_service.h).
target_link_libraries(doac_eval PUBLIC doac_identify)
target_link_libraries(doac_run PUBLIC doac_identify)
foreach(t doac_eval_test doac_run_test)  # exports of sim, replay and fly runs
  if(TARGET ${t})
    target_link_libraries(${t} PRIVATE doac_export)
  endif()
endforeach()

# The one CLI: every apps/doac/*.cc registers its own subcommand.
file(GLOB DOAC_APP_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/doac/*.cc)
add_executable(doac ${DOAC_APP_SRCS})
if(DOAC_UNITY_BUILD)
  set_target_properties(doac PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${DOAC_UNITY_BATCH})
endif()
target_link_libraries(doac PRIVATE doac_eval doac_run doac_simlink doac_train doac_vehicle doac_perception
                      doac_media doac_sim doac_mission doac_mavlink doac_core
                      CLI11::CLI11 ${TORCH_LIBRARIES})
target_link_libraries(doac PRIVATE doac_batch)
target_link_libraries(doac PRIVATE doac_simlink doac_arsdk)
target_link_libraries(doac PRIVATE doac_ui)
target_link_libraries(doac PRIVATE doac_export)
target_link_libraries(doac PRIVATE doac_identify)

# MAVLink interoperability with node-mavlink (npm, pinned); skipped (77) without node/npm.
if(DOAC_BUILD_TESTS)
  add_test(NAME mavlink_interop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/mavlink_interop/run.sh $<TARGET_FILE:doac>
                   ${CMAKE_CURRENT_BINARY_DIR}/mavlink_interop)
  set_tests_properties(mavlink_interop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  # Layering: no library includes apps/, evaluation none of the flight code,
  # torch only in perception and train (tests/layers/check.sh).
  add_test(NAME layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/layers/check.sh)
  # Every fuzz target (fuzz/), built with clang + libFuzzer + ASan/UBSan and
  # run briefly from its seeds; long runs: fuzz/run.sh SECONDS.
  add_test(NAME fuzz_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/smoke.sh
                                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz 3000)
  set_tests_properties(fuzz_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  # The live and review pages in headless chromium against `doac sim --ui`;
  # skipped (77) without chromium, chromium-driver or python3-selenium.
  add_test(NAME ui_browser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/ui/browser_test.py $<TARGET_FILE:doac>
                   ${CMAKE_CURRENT_BINARY_DIR}/ui_browser)
  # It times the operator's Hold (zero velocity within a second of the click): alone,
  # since a suite running beside it on two cores measures the suite, not the Hold.
  set_tests_properties(ui_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL ON)
  # `doac batch` on a real one-node Slurm it starts itself (never skipped).
  add_test(NAME slurm_batch
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/slurm/run.sh $<TARGET_FILE:doac>
                   ${CMAKE_CURRENT_BINARY_DIR}/slurm_batch)
  set_tests_properties(slurm_batch PROPERTIES TIMEOUT 300 RUN_SERIAL ON)
endif()

# ARSDK (Parrot Anafi) interoperability with node-bebop (npm, pinned); skipped (77) without
# node/npm.
if(DOAC_BUILD_TESTS)
  add_test(NAME arsdk_interop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/arsdk_interop/run.sh $<TARGET_FILE:doac>
                   ${CMAKE_CURRENT_BINARY_DIR}/arsdk_interop)
  set_tests_properties(arsdk_interop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# WildBridge interoperability: an independent Python client (python3-requests) flies the
# emulator, `doac sim-vehicle --wildbridge`; skipped (77) without python3-requests.
if(DOAC_BUILD_TESTS)
  add_test(NAME wildbridge_interop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/wildbridge/interop_client.py
                   $<TARGET_FILE:doac> ${CMAKE_CURRENT_BINARY_DIR}/wildbridge_interop)
  set_tests_properties(wildbridge_interop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

if(DOAC_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB DOAC_BENCH_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cc)
    foreach(b ${DOAC_BENCH_SRCS})
      get_filename_component(bn ${b} NAME_WE)
      add_executable(${bn} ${b})
      target_link_libraries(${bn} PRIVATE doac_identify doac_batch doac_eval doac_perception doac_media doac_sim
                            doac_mission doac_core benchmark::benchmark ${TORCH_LIBRARIES})
      target_compile_definitions(${bn} PRIVATE DOAC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endforeach()
  endif()
endif()

# The command line as a user meets it, and the docs check (tests/cli): they
# run the built doac.
if(DOAC_BUILD_TESTS)
  file(GLOB DOAC_CLI_TEST_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cli/*.cc)
  add_executable(doac_cli_test ${DOAC_CLI_TEST_SRCS})
  target_link_libraries(doac_cli_test PRIVATE doac_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(doac_cli_test PRIVATE
    DOAC_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" DOAC_BIN="$<TARGET_FILE:doac>")
  add_dependencies(doac_cli_test doac)
  # Tests that time a safety reaction across processes (kill -9 to a zero stick within
  # 0.5 s) run alone; the rest in parallel.
  set(DOAC_TIMED_CLI_TESTS "*KillNine*")
  gtest_discover_tests(doac_cli_test DISCOVERY_TIMEOUT 120 TEST_FILTER "-${DOAC_TIMED_CLI_TESTS}"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  gtest_discover_tests(doac_cli_test DISCOVERY_TIMEOUT 120 TEST_FILTER "${DOAC_TIMED_CLI_TESTS}"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES RUN_SERIAL ON)
endif()
