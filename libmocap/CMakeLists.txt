# libmocap: BVH I/O, skeleton, motion, retargeting, features, windows, IK, glTF, NumPy files.
# Knows nothing of torch. Sources are globbed so that each concept is one .cpp beside its header.
file(GLOB MOCAP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/detail/*.cpp)
add_library(mocap STATIC ${MOCAP_SOURCES})
add_library(mocap::mocap ALIAS mocap)
target_include_directories(mocap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(mocap SYSTEM PRIVATE ${FAST_FLOAT_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(mocap PUBLIC Eigen3::Eigen Threads::Threads
                      PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                              mocap_warnings)
target_compile_features(mocap PUBLIC cxx_std_17)
