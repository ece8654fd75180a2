cmake_minimum_required(VERSION 3.25)
project(swatchd VERSION 0.1.0 LANGUAGES CXX)
# Every executable of the build finds libswatchd-oiio.so (server/oiio_codecs.hpp) here.
set(CMAKE_BUILD_RPATH ${CMAKE_BINARY_DIR})

# Every option carries the project prefix.
option(SWATCHD_BUILD_TESTS "Build the test suite (ctest)" ON)
option(SWATCHD_BUILD_BENCH "Build the benchmark programs (not part of ctest)" ON)
option(SWATCHD_WERROR "Treat warnings as errors" OFF)
option(SWATCHD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SWATCHD_TSAN "Build with ThreadSanitizer (deploy/test-sanitizers.sh tsan)" OFF)
option(SWATCHD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, own build dir)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# Warnings live in one INTERFACE target that every project target links.
add_library(swatchd_warnings INTERFACE)
target_compile_options(swatchd_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
# GCC 12 warns -Wrestrict inside libstdc++ for `"literal" + std::string` at -O2 (GCC bug 105329,
# a false positive); it would break every -Werror build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(swatchd_warnings INTERFACE -Wno-restrict)
endif()
if(SWATCHD_WERROR)  # CI builds with it (.ci/run)
  target_compile_options(swatchd_warnings INTERFACE -Werror)
endif()
if(SWATCHD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SWATCHD_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# Fuzzing: every library gets coverage instrumentation + ASan + UBSan (UB aborts, so the fuzzer
# sees it); only the fuzz_<target> executables link libFuzzer (tests/fuzz/CMakeLists.txt).
if(SWATCHD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SWATCHD_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Precompiled headers: each target parses its heavy third-party headers (vulkan_raii.hpp,
# nlohmann/json.hpp, gtest, httplib, OpenImageIO) once instead of once per source file. On by
# default when no compiler launcher is set (CI builds a clean clone without ccache); off with one,
# because ccache does not cache a source that uses a precompiled header without its pch
# sloppiness settings, and those builds are mostly cache hits anyway. Only the targets where it
# pays: gcc 12 Release, per source file, vulkan_raii.hpp saves 6-9 s, httplib + OpenImageIO 2-5 s,
# against 16-25 s to precompile once; nlohmann/json.hpp and gtest alone save under 1 s a file,
# about what their precompiling costs in swatchd_api and test_api, which therefore go without.
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(SWATCHD_PCH_DEFAULT OFF)
else()
  set(SWATCHD_PCH_DEFAULT ON)
endif()
option(SWATCHD_PCH "Precompile the heavy third-party headers per target" ${SWATCHD_PCH_DEFAULT})
# swatchd_precompile(TARGET HEADER...): TARGET's sources see HEADERs precompiled (SWATCHD_PCH).
function(swatchd_precompile target)
  if(NOT SWATCHD_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE ${ARGN})
  # GCC 12's false positives inside libstdc++'s inlined std::string code, the family of the
  # -Wrestrict one above (GCC bugs 105329, 105545), move with its inlining decisions, which a
  # precompiled header changes: with one, the same sources that build clean without it raise
  # -Wstringop-overflow, -Wstringop-overread (a memchr bound of 2^63 + 2 in api/uri_policy.cpp)
  # and -Warray-bounds ("pointer overflow" in a `"literal" + std::string` of compute/environment.cpp
  # and tests/support/gltf_fixtures.cpp), which would break the -Werror build. Builds without
  # SWATCHD_PCH (every ccache build) keep the three checks.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-stringop-overflow -Wno-stringop-overread
                                             -Wno-array-bounds)
  endif()
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(glslang CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(glm REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 of the result cache's keys
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(LIBWEBP REQUIRED IMPORTED_TARGET libwebp)  # format=webp (server/image_io_webp.cpp)
pkg_check_modules(LIBHEIF REQUIRED IMPORTED_TARGET libheif)  # format=avif (server/image_io_avif.cpp)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)  # SWATCHD_REDIS_URL (server/redis_client.cpp)
# prometheus-cpp's core (registry, metric types, text serializer) only: GET /metrics is served by
# our own HTTP server, so neither its civetweb exposer nor its push client is linked.
pkg_check_modules(PROMETHEUS REQUIRED IMPORTED_TARGET prometheus-cpp-core)

# ---- api/: the public contract (no HTTP, no Vulkan) -------------------------------------------
file(GLOB SWATCHD_API_SOURCES CONFIGURE_DEPENDS api/*.cpp)
add_library(swatchd_api STATIC ${SWATCHD_API_SOURCES})
target_include_directories(swatchd_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swatchd_api PUBLIC nlohmann_json::nlohmann_json PRIVATE swatchd_warnings)

# ---- compute/: Vulkan renderer; shaders embedded at build time -----------------------------------
file(GLOB SWATCHD_SHADER_FILES CONFIGURE_DEPENDS compute/shaders/*.comp compute/shaders/*.glsl)
set(SWATCHD_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
string(REPLACE ";" "|" SWATCHD_SHADER_LIST "${SWATCHD_SHADER_FILES}")
add_custom_command(
  OUTPUT ${SWATCHD_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SWATCHD_EMBEDDED_SHADERS} "-DFILES=${SWATCHD_SHADER_LIST}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${SWATCHD_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding compute/shaders into the binary" VERBATIM)
# The sheen albedo table (compute/sheen_albedo.hpp), computed at build time by a host program.
add_executable(swatchd_sheen_albedo compute/generators/sheen_albedo.cpp)
target_include_directories(swatchd_sheen_albedo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swatchd_sheen_albedo PRIVATE swatchd_warnings)
set(SWATCHD_SHEEN_ALBEDO ${CMAKE_CURRENT_BINARY_DIR}/generated/sheen_albedo_table.cpp)
add_custom_command(
  OUTPUT ${SWATCHD_SHEEN_ALBEDO}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND swatchd_sheen_albedo ${SWATCHD_SHEEN_ALBEDO}
  DEPENDS swatchd_sheen_albedo
  COMMENT "Computing the sheen albedo table" VERBATIM)
file(GLOB SWATCHD_COMPUTE_SOURCES CONFIGURE_DEPENDS compute/*.cpp)
add_library(swatchd_compute STATIC ${SWATCHD_COMPUTE_SOURCES} ${SWATCHD_EMBEDDED_SHADERS}
                                   ${SWATCHD_SHEEN_ALBEDO})
target_include_directories(swatchd_compute PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(swatchd_compute PRIVATE VULKAN_HPP_NO_CONSTRUCTORS VULKAN_HPP_NO_SPACESHIP_OPERATOR)
target_link_libraries(swatchd_compute
  PUBLIC swatchd_api
  PRIVATE Vulkan::Vulkan glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          glm::glm Threads::Threads swatchd_warnings)
swatchd_precompile(swatchd_compute <vulkan/vulkan_raii.hpp> <nlohmann/json.hpp>)
# Debian builds glslang without RTTI, so UBSan's vptr check, which needs the typeinfo of the
# classes it checks, cannot link against glslang::TShader and TProgram. With other sanitizer
# flags than its target's, it cannot share the target's precompiled header either.
if(SWATCHD_SANITIZE OR SWATCHD_FUZZ)
  set_source_files_properties(compute/shader_compiler.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr
                              SKIP_PRECOMPILE_HEADERS ON)
endif()

# ---- server/: HTTP service, CLI, encoding -----------------------------------------------------
file(GLOB SWATCHD_STATIC_FILES CONFIGURE_DEPENDS server/static/*)
set(SWATCHD_EMBEDDED_STATIC ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_static.cpp)
string(REPLACE ";" "|" SWATCHD_STATIC_LIST "${SWATCHD_STATIC_FILES}")
add_custom_command(
  OUTPUT ${SWATCHD_EMBEDDED_STATIC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SWATCHD_EMBEDDED_STATIC} "-DFILES=${SWATCHD_STATIC_LIST}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_static.cmake
  DEPENDS ${SWATCHD_STATIC_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_static.cmake
  COMMENT "Embedding server/static (the upload page) into the binary" VERBATIM)
file(GLOB SWATCHD_SERVER_SOURCES CONFIGURE_DEPENDS server/*.cpp)
list(REMOVE_ITEM SWATCHD_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/server/main.cpp)
add_library(swatchd_server STATIC ${SWATCHD_SERVER_SOURCES} ${SWATCHD_EMBEDDED_STATIC})
target_include_directories(swatchd_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swatchd_server
  PUBLIC swatchd_api swatchd_compute PkgConfig::HTTPLIB Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE OpenSSL::Crypto PkgConfig::LIBDEFLATE PkgConfig::LIBWEBP PkgConfig::LIBHEIF
          PkgConfig::PROMETHEUS PkgConfig::HIREDIS swatchd_warnings)
swatchd_precompile(swatchd_server <nlohmann/json.hpp> <httplib.h>)

# OpenImageIO's codecs as a module loaded on first use (server/oiio_codecs.hpp): linked into
# swatchd, its ~250 libraries cost every process (serve, each worker) ~0.35 s before main.
# Every executable finds it by its run path: the build folder here, lib/swatchd once installed.
add_library(swatchd_oiio MODULE server/oiio/codecs.cpp)
set_target_properties(swatchd_oiio PROPERTIES OUTPUT_NAME swatchd-oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(swatchd_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swatchd_oiio PRIVATE PkgConfig::OIIO glm::glm nlohmann_json::nlohmann_json
                      swatchd_warnings)
install(TARGETS swatchd_oiio LIBRARY DESTINATION lib/swatchd)
add_dependencies(swatchd_server swatchd_oiio)
target_compile_definitions(swatchd_server PRIVATE SWATCHD_VERSION="${PROJECT_VERSION}")

add_executable(swatchd server/main.cpp)
target_link_libraries(swatchd PRIVATE swatchd_server swatchd_warnings)
set_target_properties(swatchd PROPERTIES INSTALL_RPATH "$ORIGIN/../lib/swatchd")
install(TARGETS swatchd RUNTIME DESTINATION bin)

# The seed (server/cli_seed.hpp): after each link, the new binary computes what its workers need
# before they are ready into <build>/swatchd-seed, installed as share/swatchd/seed, so that a
# first start (a fresh container, a scale-up) reads it instead of computing it: about 1 s of
# lavapipe on 2 cores. Its files are keyed on the binary's build id (strip keeps it) and on the
# device and driver, and ignored anywhere they do not match. Off for sanitizer builds (slow, and
# nothing ships from them).
if(SWATCHD_SANITIZE OR SWATCHD_TSAN OR SWATCHD_FUZZ)
  set(SWATCHD_SEED_DEFAULT OFF)
else()
  set(SWATCHD_SEED_DEFAULT ON)
endif()
option(SWATCHD_SEED "Compute the workers' start-up files at build time (needs Vulkan)"
       ${SWATCHD_SEED_DEFAULT})
if(SWATCHD_SEED)
  set(SWATCHD_SEED_DIR ${CMAKE_BINARY_DIR}/swatchd-seed)
  add_custom_command(TARGET swatchd POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${SWATCHD_SEED_DIR}
    COMMAND ${CMAKE_COMMAND} -E env SWATCHD_PIPELINE_CACHE_DIR=none MESA_SHADER_CACHE_DISABLE=true
            $<TARGET_FILE:swatchd> seed ${SWATCHD_SEED_DIR}
    COMMENT "Seeding the workers' start-up files (swatchd seed)" VERBATIM)
  install(DIRECTORY ${SWATCHD_SEED_DIR}/ DESTINATION share/swatchd/seed)
endif()

if(SWATCHD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SWATCHD_BUILD_TESTS OR SWATCHD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SWATCHD_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
