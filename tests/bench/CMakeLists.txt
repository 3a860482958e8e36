find_package(benchmark REQUIRED)
# pagmo2 only for the optimiser comparisons (issues 4 and 16); nothing else links it.
find_package(pagmo REQUIRED)
# Every tests/bench/bench_*.cpp is a benchmark program (not a ctest test: benchmarks report figures).
file(GLOB TRAJSWARM_BENCHMARKS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(bench_source ${TRAJSWARM_BENCHMARKS})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE trajswarm_core benchmark::benchmark Threads::Threads
    fcl ${OROCOS_KDL_LIBRARY} ${KDL_PARSER_LIBRARY} urdfdom::urdfdom_model)
endforeach()
target_link_libraries(bench_pagmo_comparison PRIVATE Pagmo::pagmo)
target_link_libraries(bench_anchors PRIVATE Pagmo::pagmo)
