# Fuzz targets (see fuzz_target.hpp and docs/fuzzing.md). Two builds of the same sources:
#  - SWATCHD_FUZZ=ON (clang, own build directory, tests/fuzz/run.sh): fuzz_<target>, libFuzzer
#    with ASan + UBSan; every library is compiled with -fsanitize=fuzzer-no-link (root CMakeLists).
#  - the normal test build: fuzz_replay_<target> (replay_main.cpp), run by ctest over the checked-in
#    corpus and regressions, and fuzz_make_corpus, the seed generator.
set(SWATCHD_FUZZ_TARGETS gltf_json glb multipart options environment texture)

# The glTF/GLB/PNG builders of tests/support, without gtest (the fuzz build has no test suite).
add_library(swatchd_fuzz_fixtures STATIC ${CMAKE_SOURCE_DIR}/tests/support/gltf_fixtures.cpp
                                         fuzz_resources.cpp)
target_include_directories(swatchd_fuzz_fixtures PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swatchd_fuzz_fixtures PUBLIC swatchd_api nlohmann_json::nlohmann_json
                      PRIVATE swatchd_warnings)

set(SWATCHD_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(SWATCHD_FUZZ_REGRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)

foreach(target ${SWATCHD_FUZZ_TARGETS})
  if(SWATCHD_FUZZ)
    add_executable(fuzz_${target} ${target}_fuzz.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${target})
  else()
    add_executable(fuzz_replay_${target} ${target}_fuzz.cpp replay_main.cpp)
    set(exe fuzz_replay_${target})
    set(inputs ${SWATCHD_FUZZ_CORPUS}/${target})
    if(EXISTS ${SWATCHD_FUZZ_REGRESSIONS}/${target})
      list(APPEND inputs ${SWATCHD_FUZZ_REGRESSIONS}/${target})
    endif()
    add_test(NAME fuzz_replay.${target} COMMAND fuzz_replay_${target} ${inputs})
    set_tests_properties(fuzz_replay.${target} PROPERTIES TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE swatchd_server swatchd_fuzz_fixtures swatchd_warnings)
endforeach()

if(NOT SWATCHD_FUZZ)
  add_executable(fuzz_make_corpus make_corpus.cpp)
  target_link_libraries(fuzz_make_corpus PRIVATE swatchd_fuzz_fixtures PkgConfig::OIIO
                        swatchd_warnings)
  # The checked-in seeds are exactly what the generator writes (regenerate: run.sh corpus).
  add_test(NAME fuzz_corpus_is_generated
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:fuzz_make_corpus>
                   -DCORPUS=${SWATCHD_FUZZ_CORPUS} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/corpus_check
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_corpus.cmake)
endif()
