# libstyle: the sequence models (SVAE, SAAE, Model1, Model2, classifiers) on LibTorch, training,
# checkpoints, transfer and evaluation. Torch stays inside this library's .cpp files.
file(GLOB STYLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT STYLE_SOURCES)
  return()
endif()
add_library(style STATIC ${STYLE_SOURCES})
add_library(style::style ALIAS style)
target_include_directories(style PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(style SYSTEM PRIVATE ${STB_INCLUDE_DIR})
# Torch's headers are not warning-clean under -Wshadow -Wpedantic: include them as SYSTEM.
target_include_directories(style SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(style PUBLIC mocap::mocap PRIVATE ${TORCH_LIBRARIES}
                      nlohmann_json::nlohmann_json mocap_warnings)
# src/dist.cpp uses c10d's Gloo process group (mocap train --distributed): Torch's targets
# define USE_C10D_GLOO, and the gloo headers it includes come from libgloo-dev.

# The Model2 training-step benchmark (bench/model2_step.sh runs it beside the PyTorch peer).
# It lives here, not in bench/CMakeLists.txt, because it needs torch and libstyle's internals.
set(STYLE_BENCH ${CMAKE_SOURCE_DIR}/bench/style/bench_model2_step.cpp)
if(EXISTS ${STYLE_BENCH})
  add_executable(bench_model2_step ${STYLE_BENCH})
  target_include_directories(bench_model2_step PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_include_directories(bench_model2_step SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(bench_model2_step PRIVATE style ${TORCH_LIBRARIES} mocap_warnings)
  set_target_properties(bench_model2_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
