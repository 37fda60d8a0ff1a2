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
                      PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json assimp::assimp
                              mocap_warnings)
target_compile_features(mocap PUBLIC cxx_std_17)

# The viewer page inlines three.js from the project's own `npm install` in tools/ (scripts/deps.sh)
# unless --three, $MOCAP_THREE_DIR or an installed share/mocap/three says otherwise.
set(MOCAP_THREE_DIR "${CMAKE_SOURCE_DIR}/tools/node_modules/three")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/viewer.cpp PROPERTIES
                            COMPILE_DEFINITIONS "MOCAP_THREE_DIR_DEFAULT=\"${MOCAP_THREE_DIR}\"")
if(EXISTS "${MOCAP_THREE_DIR}/build/three.module.min.js")
  foreach(f build/three.core.min.js build/three.module.min.js package.json LICENSE
            examples/jsm/utils/BufferGeometryUtils.js examples/jsm/loaders/GLTFLoader.js
            examples/jsm/controls/OrbitControls.js)
    get_filename_component(d "${f}" DIRECTORY)
    install(FILES "${MOCAP_THREE_DIR}/${f}" DESTINATION "share/mocap/three/${d}")
  endforeach()
endif()
