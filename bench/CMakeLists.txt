find_package(benchmark REQUIRED)
find_package(PkgConfig)
# Google Benchmark programs: bench/bench_<name>.cpp -> mavnav_bench_<name>.
file(GLOB MAVNAV_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
find_library(DYNAMICEDT3D_LIBRARY dynamicedt3d)
foreach(source ${MAVNAV_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REPLACE "bench_" "" name ${name})
  if(name IN_LIST MAVNAV_SKIP_MODULES)
    continue()
  endif()
  add_executable(mavnav_bench_${name} ${source})
  target_link_libraries(mavnav_bench_${name} PRIVATE mavnav_core mavnav_warnings
                        benchmark::benchmark)
  target_compile_definitions(mavnav_bench_${name} PRIVATE
    MAVNAV_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    MAVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "edt" AND DYNAMICEDT3D_LIBRARY)
    target_link_libraries(mavnav_bench_${name} PRIVATE ${DYNAMICEDT3D_LIBRARY})
    target_compile_definitions(mavnav_bench_${name} PRIVATE MAVNAV_HAVE_DYNAMICEDT3D=1)
  endif()
endforeach()
