# Distributed training as real processes: agreement with one process, a killed peer, a hung
# peer (tests/dist_processes.sh). Needs the model subcommands (torch).
if(TARGET style)
  add_test(NAME dist_processes
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_processes.sh $<TARGET_FILE:mocap_cli>
                   ${CMAKE_BINARY_DIR}/test-tmp/dist)
  set_tests_properties(dist_processes PROPERTIES LABELS "e2e" TIMEOUT 300)
endif()
