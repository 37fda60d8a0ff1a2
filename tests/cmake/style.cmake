# The style suite tests libstyle's private modules too (gradient reversal, the fused LSTM
# against torch::nn::LSTM), so its torch test files see torch and libstyle/src.
if(TARGET style_tests)
  target_include_directories(style_tests SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_include_directories(style_tests PRIVATE ${CMAKE_SOURCE_DIR}/libstyle/src)
  target_link_libraries(style_tests PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
endif()

# `mocap` starts without LibTorch: it links none of torch's libraries, and hands the model
# commands over to mocap-style (their help comes from there).
if(TARGET mocap_style)
  add_test(NAME cli_mocap_links_no_torch
           COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -q 'libtorch\\|libc10'"
                   sh $<TARGET_FILE:mocap_cli>)
  add_test(NAME cli_model_commands_hand_over
           COMMAND sh -c "\"$1\" train --help | grep -q -- '--preset' && \"$1\" eval --help | grep -q -- '--clip-pairs'"
                   sh $<TARGET_FILE:mocap_cli>)
  set_tests_properties(cli_mocap_links_no_torch cli_model_commands_hand_over PROPERTIES LABELS cli)
endif()
