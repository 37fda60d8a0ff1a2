# The main job end to end on the synthetic samples (issue 7), with a fixed step count so the
# result does not depend on the machine's speed. Needs the model subcommands (torch).
if(TARGET style)
  add_test(NAME demo_end_to_end
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_check.sh $<TARGET_FILE:mocap_cli>
                   ${CMAKE_BINARY_DIR}/test-tmp/demo 800)
  set_tests_properties(demo_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 900)
endif()
