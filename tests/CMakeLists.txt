# Test suites. Unit tests per library (globbed), plus one .cmake file per area under
# tests/cmake/ for tests that drive the CLI or an outside tool (labelled, skipping cleanly).
include(GoogleTest)

set(MOCAP_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "the shared data folder")
set(MOCAP_BANDAI_DIR "${CMAKE_SOURCE_DIR}/build/data/Bandai-Namco-Research-Motiondataset-2/data"
    CACHE PATH "unpacked Bandai-Namco dataset-2 clips (scripts/unpack-data.sh)")

add_library(mocap_test_support STATIC support/test_support.cpp support/sinusoid_windows.cpp)
target_include_directories(mocap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mocap_test_support PUBLIC mocap::mocap GTest::gtest
                      PRIVATE nlohmann_json::nlohmann_json mocap_warnings)
target_compile_definitions(mocap_test_support PRIVATE
  MOCAP_SHARED_DATA_DIR="${MOCAP_SHARED_DATA_DIR}" MOCAP_BANDAI_DIR="${MOCAP_BANDAI_DIR}"
  MOCAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MOCAP_BINARY_DIR="${CMAKE_BINARY_DIR}")

file(GLOB MOCAP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mocap/*.cpp)
add_executable(mocap_tests ${MOCAP_TEST_SOURCES})
target_link_libraries(mocap_tests PRIVATE mocap_test_support GTest::gtest_main mocap_warnings
                      nlohmann_json::nlohmann_json)
target_include_directories(mocap_tests SYSTEM PRIVATE ${FAST_FLOAT_INCLUDE_DIR})
gtest_discover_tests(mocap_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

if(TARGET style)
  file(GLOB STYLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/style/*.cpp)
  if(STYLE_TEST_SOURCES)
    add_executable(style_tests ${STYLE_TEST_SOURCES})
    target_link_libraries(style_tests PRIVATE style::style mocap_test_support GTest::gtest_main
                          mocap_warnings)
    gtest_discover_tests(style_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS style)
  endif()
endif()

file(GLOB TEST_AREA_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake)
foreach(f ${TEST_AREA_FILES})
  include(${f})
endforeach()
