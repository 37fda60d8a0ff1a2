# libFuzzer targets (MOCAP_FUZZ=ON, clang only). Instrument the library too, e.g.:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DMOCAP_FUZZ=ON \
#     -DMOCAP_SANITIZE=ON -DMOCAP_WITH_TORCH=OFF -DMOCAP_BUILD_TESTS=OFF \
#     -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
#   cmake --build build-fuzz --target bvh_fuzz
#   build-fuzz/bin/bvh_fuzz -dict=fuzz/bvh.dict CORPUS_DIR ../shared/data/corpus/*/
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MOCAP_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
endif()
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mocap::mocap mocap_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
