# libFuzzer harnesses (FTIMU_FUZZ=ON, clang only; docs/RELIABILITY.md). Each harness
# links only the library sources its parser needs, compiled here with the fuzzer's
# coverage and ASan+UBSan (the flags are global, see the top-level CMakeLists.txt):
# building all of ftimu_io (daemon, Asio, spdlog) with clang would take the corpus
# replay in CI past its time budget for no extra coverage.
set(src ${CMAKE_SOURCE_DIR}/src)

function(ftimu_fuzz_lib name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC Eigen3::Eigen PRIVATE ftimu_warnings)
  if(NOT FTIMU_EIGEN_SIMD)
    target_compile_definitions(${name} PUBLIC EIGEN_DONT_VECTORIZE)
  endif()
endfunction()

ftimu_fuzz_lib(ftimu_fuzz_frames ${src}/core/protocol/mavlink.cpp ${src}/core/protocol/native_frame.cpp)
# The configuration: YAML binding plus every section's validate().
file(GLOB_RECURSE config_sources ${src}/core/*config.cpp)
ftimu_fuzz_lib(ftimu_fuzz_config ${src}/io/formats/config_loader.cpp ${src}/io/formats/yaml_config.cpp
               ${src}/core/config/setting_checks.cpp ${config_sources})
target_link_libraries(ftimu_fuzz_config PUBLIC yaml-cpp)
# profile.cpp builds attitudes from Euler angles (core/estimation/rotation.cpp).
ftimu_fuzz_lib(ftimu_fuzz_scenario ${src}/io/sim/sim_scenario.cpp ${src}/sim/scenario.cpp
               ${src}/sim/fault.cpp ${src}/sim/profile.cpp ${src}/core/estimation/rotation.cpp)
target_link_libraries(ftimu_fuzz_scenario PUBLIC yaml-cpp)
# csv.cpp writes through output_target (where an output goes) and tmp_cleanup.
ftimu_fuzz_lib(ftimu_fuzz_csv ${src}/io/formats/csv.cpp ${src}/io/formats/output_target.cpp
               ${src}/io/common/tmp_cleanup.cpp)
target_link_libraries(ftimu_fuzz_csv PUBLIC ZLIB::ZLIB)

# The ingress path: frames → samples → plausibility gate → attitude filter.
file(GLOB estimation_sources ${src}/core/estimation/*.cpp)
ftimu_fuzz_lib(ftimu_fuzz_ingress ${src}/core/protocol/mavlink.cpp ${src}/core/fdir/sensor_feed.cpp
               ${estimation_sources})

# fuzz_<name>.cpp → executable fuzz_<name>, corpus fuzz/corpus/<name>/.
foreach(pair mavlink:frames native_frame:frames config:config scenario:scenario csv:csv
             ingress:ingress)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 name)
  list(GET pair 1 lib)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ftimu_fuzz_${lib} ftimu_warnings)
  # The fuzzer's main() is linked into the harness only, not into the libraries.
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The binary seeds (tools/fuzz seeds): not a fuzzer, an ordinary program.
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE ftimu_fuzz_frames ftimu_fuzz_scenario ftimu_warnings)
