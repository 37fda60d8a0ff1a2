# libstyle's evaluation metrics (libstyle/src/metrics.cpp, their plots in plot.cpp)
# are pure Eigen + std::thread: they
# build and test without torch, as their own test program, and go into bench_metrics the same
# way (bench/CMakeLists.txt). The test lives in tests/style_metrics/ so that the style_tests glob does not take it too.
set(MOCAP_METRICS_SOURCE ${CMAKE_SOURCE_DIR}/libstyle/src/metrics.cpp
                         ${CMAKE_SOURCE_DIR}/libstyle/src/plot.cpp)
add_executable(metrics_tests ${CMAKE_CURRENT_SOURCE_DIR}/style_metrics/metrics_test.cpp
                             ${MOCAP_METRICS_SOURCE})
target_include_directories(metrics_tests PRIVATE ${CMAKE_SOURCE_DIR}/libstyle/include)
target_include_directories(metrics_tests SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(metrics_tests PRIVATE mocap::mocap mocap_test_support GTest::gtest_main
                      Threads::Threads mocap_warnings)
gtest_discover_tests(metrics_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
