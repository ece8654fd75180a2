find_package(GTest REQUIRED)
include(GoogleTest)

# Where the read-only third-party assets live; tests that need them skip with a message when absent.
get_filename_component(SWATCHD_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# Fixtures the tests generate themselves (glTF / GLB / multipart builders, image helpers).
file(GLOB SWATCHD_TEST_SUPPORT CONFIGURE_DEPENDS support/*.cpp)
add_library(swatchd_test_support STATIC ${SWATCHD_TEST_SUPPORT})
target_include_directories(swatchd_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swatchd_test_support PUBLIC swatchd_api nlohmann_json::nlohmann_json GTest::gtest
                      PRIVATE swatchd_warnings)
# Only build_paths.cpp knows where the tree and the binaries are (tests/support/build_paths.hpp).
set_source_files_properties(support/build_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "SWATCHD_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";SWATCHD_BINARY=\"$<TARGET_FILE:swatchd>\";SWATCHD_FAKE_WORKER=\"$<TARGET_FILE:swatchd_fake_worker>\"")

# One executable per folder under test, mirroring api/, compute/, server/. ENVIRONMENT holds one
# variable only: gtest_discover_tests splits a list value into separate properties (CMake
# issues 17812, 23120), so more are set by the tests themselves (server/hermetic_cache_test.cpp).
function(swatchd_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE ${ARGN} swatchd_test_support GTest::gtest_main swatchd_warnings)
  gtest_discover_tests(test_${folder}
    DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SWATCHD_SHARED_DIR=${SWATCHD_SHARED_DIR}"
               TIMEOUT 600)
endfunction()

swatchd_test_folder(api swatchd_api)
swatchd_test_folder(compute swatchd_compute)
swatchd_test_folder(server swatchd_server)
swatchd_precompile(test_compute <gtest/gtest.h> <nlohmann/json.hpp> <vulkan/vulkan_raii.hpp>)
swatchd_precompile(test_server <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h> <OpenImageIO/imageio.h>)
# image_io_formats_test reads WebP and AVIF back with the libraries' own decoders, and the
# texture and e2e tests write and read images with OpenImageIO itself.
target_link_libraries(test_server PRIVATE PkgConfig::LIBWEBP PkgConfig::LIBHEIF PkgConfig::OIIO)
set_source_files_properties(server/hermetic_cache_test.cpp PROPERTIES
  COMPILE_DEFINITIONS SWATCHD_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
# tests/server/cli_health_test.cpp runs the built binary (`swatchd health`); the worker pool
# tests start real processes: a worker over the fake renderer (no GPU), and `swatchd worker`
# itself for the tests with the real renderer and the fault injections.
add_executable(swatchd_fake_worker server/fake_worker.cpp)
target_link_libraries(swatchd_fake_worker PRIVATE swatchd_server swatchd_warnings)
add_dependencies(test_server swatchd swatchd_fake_worker)

# docs/architecture.md's file map is generated from the files' own header comments.
add_test(NAME docs_file_map COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/file_map.sh --check)
# No tracked file is a byte copy of a third-party input under ../shared/assets.
add_test(NAME no_shared_copies
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/no_shared_copies.sh ${SWATCHD_SHARED_DIR})
