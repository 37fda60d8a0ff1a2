# Every dependency comes from a Debian 12 package (scripts/deps.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(TinyGLTF REQUIRED)
# assimp (libassimp-dev): reading FBX, glTF and COLLADA clips (mocap/scene.h). FBX alone is a
# large binary format with many exporter dialects; a well-kept importer beats writing one.
find_package(assimp REQUIRED)
# fast_float: header-only, the fastest correct text-to-double conversion (libfast-float-dev).
find_path(FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
# stb_image_write for PNG output (libstb-dev).
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)
if(MOCAP_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()
if(MOCAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
