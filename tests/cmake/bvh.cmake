# BVH command-line tests (exit codes, messages, pipes) and the Blender oracle.
# The CLI binary is needed by these and by tests/mocap/bvh_cli_test.cpp.
add_dependencies(mocap_tests mocap_cli)
set(_bvh_cli $<TARGET_FILE:mocap_cli>)
set(_bvh_tmp ${CMAKE_BINARY_DIR}/test-tmp/bvh-cli)
file(MAKE_DIRECTORY ${_bvh_tmp})
file(WRITE ${_bvh_tmp}/good.bvh
     "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n1 2 3 0 0 0\n4 5 6 90 0 0\n")
file(WRITE ${_bvh_tmp}/bad.bvh
     "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n1\nx\n")

function(bvh_cli_test name regex)
  add_test(NAME ${name} COMMAND ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "${regex}" TIMEOUT 60)
endfunction()

# Exit codes are asserted by wrapping in sh: the regex sees "rc=N".
bvh_cli_test(bvh_cli_info_ok "joints +1 .*frames +2 at 2 fps.*rc=0"
             sh -c "${_bvh_cli} info ${_bvh_tmp}/good.bvh && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_info_json "\"frames\": 2,.*\"height\": 10.*rc=0"
             sh -c "${_bvh_cli} info --json ${_bvh_tmp}/good.bvh && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_info_quiet_bad_file "^mocap: [^\n]*bad.bvh:11:1: motion row 2: expected a number, found 'x'\nrc=1\n$"
             sh -c "${_bvh_cli} info --quiet ${_bvh_tmp}/good.bvh ${_bvh_tmp}/bad.bvh 2>&1 && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_info_quiet_ok "^rc=0\n$"
             sh -c "${_bvh_cli} info --quiet ${_bvh_tmp}/good.bvh ${_bvh_tmp}/good.bvh 2>&1 && echo rc=0 || echo rc=$?")
# A shorter file after a longer one (the reused FK buffer once kept the longer one's frames, and
# the file dropped out of the output with exit 0).
file(WRITE ${_bvh_tmp}/good3.bvh
     "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n1 2 3 0 0 0\n4 5 6 90 0 0\n4 5 6 90 0 0\n")
bvh_cli_test(bvh_cli_info_longer_then_shorter "frames +3 at 2 fps.*frames +2 at 2 fps.*rc=0"
             sh -c "${_bvh_cli} info ${_bvh_tmp}/good3.bvh ${_bvh_tmp}/good.bvh && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_info_missing_file "cannot open.*rc=1"
             sh -c "${_bvh_cli} info ${_bvh_tmp}/none.bvh 2>&1 && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_info_usage "rc=2" sh -c "${_bvh_cli} info 2>&1 && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_positions_stdin "^\\{\"frames\":\\[2\\],\"joints\":\\{\"Hips\":\\[\\[4.0,5.0,6.0\\]\\],\"Hips_end\":\\[\\[-6.0[0-9]*,5.0[0-9]*,6.0\\]\\]\\}\\}\nrc=0"
             sh -c "cat ${_bvh_tmp}/good.bvh | ${_bvh_cli} positions - --frames 2 --json && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_positions_bad_frame "outside 1..2.*rc=2"
             sh -c "${_bvh_cli} positions ${_bvh_tmp}/good.bvh --frames 3 2>&1 && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_convert_pipe "Hips_end\":\\[\\[-6.0[0-9]*,5.0[0-9]*,6.0\\]\\]"
             sh -c "${_bvh_cli} convert ${_bvh_tmp}/good.bvh - --order XYZ --frames 2:2 | ${_bvh_cli} positions - --json")
bvh_cli_test(bvh_cli_convert_bad_order "rc=2"
             sh -c "${_bvh_cli} convert ${_bvh_tmp}/good.bvh - --order XXY 2>&1 && echo rc=0 || echo rc=$?")
bvh_cli_test(bvh_cli_help_has_example "Examples:" ${_bvh_cli} convert --help)

# Blender's BVH importer as an oracle (labelled oracle; skips with 77 without blender).
find_program(MOCAP_BLENDER blender)
set(_bvh_c ${MOCAP_SHARED_DATA_DIR}/corpus)
set(_bvh_b ${MOCAP_BANDAI_DIR})
set(_bvh_oracle_files
    ${_bvh_c}/bvh_python_20tab/test_freebvh.bvh ${_bvh_c}/bvh_python_20tab/test_mocapbank.bvh
    ${_bvh_c}/bvh11/131_01.bvh ${_bvh_c}/bvh11/sample.bvh ${_bvh_c}/ammr/BVH_Xsens__S02_Trial01.bvh
    ${_bvh_c}/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh ${_bvh_c}/fairmotion/sinusoidal.bvh
    ${_bvh_c}/assimp/Boxing_Toes.bvh ${_bvh_c}/zzzark_semi_mst/content__walk.bvh
    ${_bvh_c}/deep_motion_editing/data__xia_test__angry_13_000.bvh
    ${_bvh_b}/dataset-2_walk_normal_001.bvh ${_bvh_b}/dataset-2_raise-up-both-hands_active_001.bvh
    ${_bvh_b}/dataset-2_run_active_001.bvh ${_bvh_b}/dataset-2_wave-left-hand_active_001.bvh
    ${_bvh_b}/dataset-2_walk-turn-right_normal_001.bvh)
# FBX and COLLADA in (issue 15): Blender writes each of these clips as FBX and COLLADA, and the
# reader must give back the BVH's world positions (scene_blender_oracle.py says within what).
set(_scene_oracle_files
    ${_bvh_c}/bvh_python_20tab/test_freebvh.bvh ${_bvh_c}/bvh11/131_01.bvh
    ${_bvh_c}/ammr/BVH_Xsens__S02_Trial01.bvh ${_bvh_c}/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh
    ${_bvh_c}/fairmotion/sinusoidal.bvh ${_bvh_c}/zzzark_semi_mst/content__walk.bvh
    ${_bvh_c}/deep_motion_editing/data__xia_test__angry_13_000.bvh
    ${_bvh_b}/dataset-2_walk_normal_001.bvh ${_bvh_b}/dataset-2_raise-up-both-hands_active_001.bvh)
if(MOCAP_BLENDER)
  add_test(NAME bvh_blender_oracle
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cmake/blender_oracle.sh bvh_blender_oracle.py
                   ${MOCAP_BLENDER} ${_bvh_cli} ${_bvh_oracle_files})
  add_test(NAME scene_blender_oracle
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cmake/blender_oracle.sh scene_blender_oracle.py
                   ${MOCAP_BLENDER} ${_bvh_cli} ${_bvh_tmp}/scene-oracle ${_scene_oracle_files})
  add_test(NAME retarget_blender_oracle
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cmake/retarget_blender_oracle.sh ${MOCAP_BLENDER}
                   ${_bvh_cli} ${_bvh_tmp}/retarget-oracle ${_bvh_b}/dataset-2_walk_active_001.bvh
                   ${_bvh_c}/assimp/01_01.bvh ${_bvh_c}/bvh_python_20tab/test_freebvh.bvh
                   ${_bvh_c}/ammr/BVH_Xsens__S02_Trial01.bvh)
else()
  add_test(NAME bvh_blender_oracle COMMAND sh -c "echo 'blender not found: BVH oracle skipped'; exit 77")
  add_test(NAME retarget_blender_oracle
           COMMAND sh -c "echo 'blender not found: retarget oracle skipped'; exit 77")
  add_test(NAME scene_blender_oracle
           COMMAND sh -c "echo 'blender not found: FBX and COLLADA oracle skipped'; exit 77")
endif()
set_tests_properties(bvh_blender_oracle scene_blender_oracle retarget_blender_oracle
                     PROPERTIES LABELS oracle SKIP_RETURN_CODE 77 TIMEOUT 600)

# info --activity: a skeleton the retargeter cannot map is a failed file that says why; a real
# wave reads as one (skips without the Bandai clips).
bvh_cli_test(bvh_cli_info_activity_unmappable "good.bvh: .*\\(--activity\\)\nrc=1"
             sh -c "${_bvh_cli} info --activity ${_bvh_tmp}/good.bvh 2>&1 >/dev/null && echo rc=0 || echo rc=$?")
add_test(NAME bvh_cli_info_activity_wave
         COMMAND sh -c "f='${MOCAP_BANDAI_DIR}/dataset-2_wave-left-hand_elderly_003.bvh'; [ -f \"$f\" ] || { echo 'Bandai clips not found: skipped'; exit 77; }; ${_bvh_cli} info --activity --json \"$f\" && echo rc=0")
set_tests_properties(bvh_cli_info_activity_wave PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "\"label\": \"wave-left\".*rc=0")
