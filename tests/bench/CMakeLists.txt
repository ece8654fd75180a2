# Benchmarks: built on request, never part of ctest.
file(GLOB SWATCHD_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
foreach(src ${SWATCHD_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE swatchd_server PkgConfig::OIIO swatchd_warnings)
endforeach()
