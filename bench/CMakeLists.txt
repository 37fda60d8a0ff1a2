# Benchmarks: each bench_*.cpp is a program; scripts beside them run the peers in the same run.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mocap::mocap mocap_warnings)
  target_include_directories(${name} SYSTEM PRIVATE ${FAST_FLOAT_INCLUDE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
# libstyle's metrics are plain Eigen: their benchmark builds with or without torch.
if(TARGET bench_metrics)
  target_sources(bench_metrics PRIVATE ${CMAKE_SOURCE_DIR}/libstyle/src/metrics.cpp
                                       ${CMAKE_SOURCE_DIR}/libstyle/src/plot.cpp)
  target_include_directories(bench_metrics PRIVATE ${CMAKE_SOURCE_DIR}/libstyle/include)
  target_include_directories(bench_metrics SYSTEM PRIVATE ${STB_INCLUDE_DIR})
endif()
