# glTF export oracles: the Khronos glTF-Validator and three.js in headless Chromium judge files
# written by gltf_export_tool (a test-only program over the public API). Both need Node.js and
# `npm install` in tools/ (scripts/deps.sh --oracles); the viewer check also needs Chromium.
# Missing tools make the tests skip (exit code 77) with a message, never fail.
add_executable(gltf_export_tool ${CMAKE_CURRENT_SOURCE_DIR}/gltf_export_tool.cpp)
target_link_libraries(gltf_export_tool PRIVATE mocap::mocap mocap_warnings)
set_target_properties(gltf_export_tool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(MOCAP_NODE node)
set(MOCAP_TOOLS_DIR ${CMAKE_SOURCE_DIR}/tools)
set(MOCAP_GLTF_OUT ${CMAKE_BINARY_DIR}/test-tmp/gltf-oracle)
if(MOCAP_NODE)
  set(_gltf_node ${MOCAP_NODE})
else()
  # No node: a stand-in that says why and reports "skipped".
  set(_gltf_node sh -c "echo 'node not found: glTF oracle skipped'; exit 77" --)
endif()

add_test(NAME gltf_validator
         COMMAND ${_gltf_node} ${MOCAP_TOOLS_DIR}/validate.mjs
                 --exporter $<TARGET_FILE:gltf_export_tool> --out ${MOCAP_GLTF_OUT}/validator
                 --bandai-sample 24 --bandai ${MOCAP_BANDAI_DIR} ${MOCAP_SHARED_DATA_DIR}/corpus)
set_tests_properties(gltf_validator PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 300)

add_test(NAME gltf_viewer
         COMMAND ${_gltf_node} ${MOCAP_TOOLS_DIR}/viewer_check.mjs
                 --exporter $<TARGET_FILE:gltf_export_tool> --out ${MOCAP_GLTF_OUT}/viewer
                 ${MOCAP_SHARED_DATA_DIR}/corpus/zzzark_semi_mst/content__walk.bvh
                 ${MOCAP_SHARED_DATA_DIR}/corpus/assimp/01_01.bvh
                 ${MOCAP_BANDAI_DIR}/dataset-2_walk_normal_001.bvh)
set_tests_properties(gltf_viewer PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 300
                     RUN_SERIAL TRUE)

# gltf_test.cpp reads the exports back with tinygltf.
target_link_libraries(mocap_tests PRIVATE TinyGLTF::TinyGLTF)

# `mocap view`'s page in headless Chromium, opened from disk with the network refused: it loads
# without console errors, plays and pauses, and its scrubber moves every figure (screenshots
# under test-tmp/view).
add_test(NAME mocap_view
         COMMAND ${_gltf_node} ${MOCAP_TOOLS_DIR}/view_check.mjs
                 --mocap $<TARGET_FILE:mocap_cli> --out ${CMAKE_BINARY_DIR}/test-tmp/view
                 ${MOCAP_BANDAI_DIR}/dataset-2_walk_normal_001.bvh
                 ${MOCAP_BANDAI_DIR}/dataset-2_raise-up-both-hands_elderly_001.bvh
                 ${MOCAP_SHARED_DATA_DIR}/corpus/assimp/01_01.bvh)
set_tests_properties(mocap_view PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 300
                     RUN_SERIAL TRUE)

# `mocap convert --onto` on the real characters of ../shared/data/characters (and one the project
# makes): no validator finding the character lacked, the new animation plays in three.js, and
# the Fox is refused with nothing written (tools/onto_check.mjs).
set(_chars ${MOCAP_SHARED_DATA_DIR}/characters)
set(_maps ${CMAKE_SOURCE_DIR}/samples/maps)
add_test(NAME mocap_onto
         COMMAND ${_gltf_node} ${MOCAP_TOOLS_DIR}/onto_check.mjs
                 --mocap $<TARGET_FILE:mocap_cli> --out ${CMAKE_BINARY_DIR}/test-tmp/onto
                 --clip ${MOCAP_BANDAI_DIR}/dataset-2_walk_normal_001.bvh --make
                 ${_chars}/Mannequiny.glb
                 ${_chars}/CesiumMan.glb=${_maps}/cesium-man.json
                 ${_chars}/RiggedFigure.glb=${_maps}/rigged-figure.json
                 ${_chars}/RobotExpressive.glb=${_maps}/robot-expressive.json
                 --refuse ${_chars}/Fox.glb)
set_tests_properties(mocap_onto PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 300
                     RUN_SERIAL TRUE)

# The same outputs imported by Blender 3.4's glTF importer: one armature, the new action, and the
# joints where the project's reader of the file puts them (tests/cmake/onto_blender_oracle.py).
find_program(MOCAP_BLENDER blender)
if(MOCAP_BLENDER AND TARGET mocap_python)
  add_test(NAME onto_blender_oracle
           COMMAND ${MOCAP_BLENDER} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/cmake/onto_blender_oracle.py --
                   $<TARGET_FILE:mocap_cli> ${CMAKE_BINARY_DIR}/python
                   ${CMAKE_BINARY_DIR}/test-tmp/onto-blender
                   ${MOCAP_BANDAI_DIR}/dataset-2_walk_normal_001.bvh
                   ${_chars}/Mannequiny.glb
                   ${_chars}/CesiumMan.glb=${_maps}/cesium-man.json
                   ${_chars}/RiggedFigure.glb=${_maps}/rigged-figure.json
                   ${_chars}/RobotExpressive.glb=${_maps}/robot-expressive.json)
else()
  add_test(NAME onto_blender_oracle
           COMMAND sh -c "echo 'blender or the Python module not found: --onto Blender oracle skipped'; exit 77")
endif()
set_tests_properties(onto_blender_oracle PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 300)
