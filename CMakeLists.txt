cmake_minimum_required(VERSION 3.22)
project(ftimu VERSION 0.1.0 LANGUAGES CXX)

# Release is what ships and what the benchmarks measure.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FTIMU_SANITIZE_ADDRESS "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FTIMU_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
# The test suite: ON (Catch2 required), OFF, or AUTO (default: built when Catch2 is
# installed, so that `tools/demo`, whose bootstrap installs no Catch2, configures).
set(FTIMU_BUILD_TESTS AUTO CACHE STRING "Build the Catch2 test suite: ON, OFF or AUTO (if Catch2 is found)")
set_property(CACHE FTIMU_BUILD_TESTS PROPERTY STRINGS ON OFF AUTO)
option(FTIMU_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; ASan+UBSan; docs/RELIABILITY.md)" OFF)
option(FTIMU_EIGEN_SIMD "Let Eigen use explicit SIMD (slower for the filter on x86-64; measure on your target)" OFF)
# Packages and CI build for generic x86-64 (the target's CPU is not known); a build that
# runs only where it is built may use that CPU's instructions (FMA, AVX2). Fused
# multiply-adds change the filter's last bits, not its decisions (tests/test_golden.cpp).
option(FTIMU_NATIVE "Build for this machine's CPU (-march=native); never for packages" OFF)

if(FTIMU_SANITIZE_ADDRESS AND FTIMU_SANITIZE_THREAD)
  message(FATAL_ERROR "ASan and TSan cannot be combined; pick one")
endif()
if(FTIMU_SANITIZE_ADDRESS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(FTIMU_SANITIZED=1)
endif()
if(FTIMU_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(FTIMU_SANITIZED=1)
endif()

if(FTIMU_NATIVE)
  add_compile_options(-march=native)
endif()

if(FTIMU_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FTIMU_FUZZ needs clang's libFuzzer (compiler here: "
                        "${CMAKE_CXX_COMPILER_ID}); configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(Debian: apt install clang libclang-rt-14-dev), or use tools/fuzz")
  endif()
  if(FTIMU_SANITIZE_ADDRESS OR FTIMU_SANITIZE_THREAD)
    message(FATAL_ERROR "FTIMU_FUZZ brings its own ASan+UBSan; leave FTIMU_SANITIZE_* off")
  endif()
  # Coverage instrumentation and sanitizers on every translation unit; the fuzzer's
  # main() only on the harnesses (fuzz/CMakeLists.txt). UBSan findings abort, so
  # libFuzzer sees them as crashes and keeps the input.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(FTIMU_SANITIZED=1)
endif()

# Install locations (bin, share/doc/ftimu, /etc when the prefix is /usr): cmake/install.cmake.
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# Strict warnings on our own code only (third-party headers come in as SYSTEM).
add_library(ftimu_warnings INTERFACE)
target_compile_options(ftimu_warnings INTERFACE -Wall -Wextra -Werror -Wpedantic -Wshadow)
if(FTIMU_SANITIZE_ADDRESS OR FTIMU_SANITIZE_THREAD)
  # GCC 12's sanitizer instrumentation makes -Wmaybe-uninitialized fire inside
  # libstdc++ (<regex>, <functional>) on code it cannot see through; the Release
  # build keeps the warning as an error.
  target_compile_options(ftimu_warnings INTERFACE -Wno-maybe-uninitialized)
endif()
if(FTIMU_SANITIZE_THREAD)
  # GCC 12 warns (-Wtsan) that TSan does not model the std::atomic_thread_fence in
  # Boost.Asio's fenced_block; it is a note about possible false positives inside
  # Asio, not about our code, and our own synchronisation uses no standalone fences.
  target_compile_options(ftimu_warnings INTERFACE -Wno-tsan)
endif()

# A layer's static library from the sources under src/<layer>/ and its sub-folders
# (globbed, so a new file needs no edit here; the folders are the README's
# architecture: core/{estimation,fdir,protocol,config}, io/{daemon,replay,formats,
# sim,common}).
function(ftimu_layer name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${dir}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_compile_definitions(${name} PRIVATE FTIMU_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ftimu_warnings)
endfunction()

# Layer 1, core: pure (no I/O, no threads, no allocation on the step path).
ftimu_layer(ftimu_core core)
target_link_libraries(ftimu_core PUBLIC Eigen3::Eigen)
# Eigen's explicit SIMD is off by default: at the filter's sizes (3-13) GCC assembles
# vectors from scalar stores and reloads them as 16-byte packets, and the failed
# store-to-load forwarding costs more than the packets save (ftimu-bench-ukf, side by
# side in docs/BENCHMARKS.md). PUBLIC, so every translation unit that sees our Eigen
# types agrees on one Eigen configuration.
if(NOT FTIMU_EIGEN_SIMD)
  target_compile_definitions(ftimu_core PUBLIC EIGEN_DONT_VECTORIZE)
endif()

# Layer 2, sim: flights, sensor-error models, fault injection.
ftimu_layer(ftimu_sim sim)
target_link_libraries(ftimu_sim PUBLIC ftimu_core)

# Layer 3, io: files, YAML, sockets, serial ports.
ftimu_layer(ftimu_io io)
target_link_libraries(ftimu_io PUBLIC ftimu_core ftimu_sim yaml-cpp ZLIB::ZLIB Boost::boost
                      spdlog::spdlog Threads::Threads)

# The umbrella library `ftimu` that applications link.
add_library(ftimu INTERFACE)
target_link_libraries(ftimu INTERFACE ftimu_core ftimu_sim ftimu_io)

# Layer 4, apps: every tools/<name>/ with a main.cpp is one executable <name>.
file(GLOB FTIMU_TOOL_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*)
foreach(dir ${FTIMU_TOOL_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/main.cpp)
    get_filename_component(tool ${dir} NAME)
    file(GLOB tool_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    add_executable(${tool} ${tool_sources})
    target_link_libraries(${tool} PRIVATE ftimu ftimu_warnings)
    # The benchmarks stay in the build tree (docs/BENCHMARKS.md runs them there):
    # they measure this build, not an installed system.
    if(NOT tool MATCHES "^ftimu-bench-")
      install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endif()
endforeach()

set(FTIMU_TESTS OFF)
if(FTIMU_BUILD_TESTS STREQUAL "AUTO")
  find_package(Catch2 2 QUIET)
  if(Catch2_FOUND)
    set(FTIMU_TESTS ON)
  else()
    message(STATUS "Catch2 not found: the test suite is not built (tools/bootstrap test installs it)")
  endif()
elseif(FTIMU_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  set(FTIMU_TESTS ON)
endif()

if(FTIMU_TESTS)
  enable_testing()
  include(Catch)
  file(GLOB FTIMU_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(ftimu_tests ${FTIMU_TEST_SOURCES})
  target_link_libraries(ftimu_tests PRIVATE ftimu Catch2::Catch2 ftimu_warnings)
  target_compile_definitions(ftimu_tests PRIVATE
    FTIMU_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    FTIMU_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # The executables the suite spawns (tests/process.hpp tool_path): building the
  # suite alone, as the sanitizer builds of tools/test do, must build them too.
  add_dependencies(ftimu_tests ftimud ftimu-replay ftimu-sim ftimu-sub ftimu-eval ftimu-tune)
  # The end-to-end tests run the daemon in real time and measure its timing: they
  # run one at a time, with no other test competing for the two cores of CI.
  # `--warn NoTests`: a ctest entry whose name no longer selects its Catch test (a ';'
  # in a test name splits it into two entries) fails instead of passing empty.
  catch_discover_tests(ftimu_tests TEST_SPEC "~[daemon_e2e]~[ftimud]" TEST_LIST ftimu_unit_tests
    EXTRA_ARGS --warn NoTests
    PROPERTIES ENVIRONMENT "FTIMU_BINARY_DIR=${CMAKE_BINARY_DIR}")
  catch_discover_tests(ftimu_tests TEST_SPEC "[daemon_e2e],[ftimud]" TEST_LIST ftimu_e2e_tests
    EXTRA_ARGS --warn NoTests
    PROPERTIES ENVIRONMENT "FTIMU_BINARY_DIR=${CMAKE_BINARY_DIR}" RUN_SERIAL TRUE)
  # The MAVLink output checked by an independent decoder, the npm package
  # node-mavlink, vendored in tests/node_mavlink/vendor (no npm, no network; its
  # README). Without Node.js the script exits 77: skipped. It runs ftimud in real
  # time, so serially like the end-to-end tests.
  add_test(NAME "mavlink output decoded by node-mavlink"
    COMMAND ${CMAKE_SOURCE_DIR}/tests/node_mavlink/run.sh $<TARGET_FILE:ftimud>
            ${CMAKE_BINARY_DIR}/node_mavlink)
  set_tests_properties("mavlink output decoded by node-mavlink" PROPERTIES
    RUN_SERIAL TRUE TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS "e2e;node")
endif()

if(FTIMU_FUZZ)
  add_subdirectory(fuzz)
endif()

# `cmake --install`, the systemd unit, udev rules and the .deb (CPack).
include(cmake/install.cmake)
