# The style suite tests libstyle's private modules too (gradient reversal, the fused LSTM
# against torch::nn::LSTM), so its torch test files see torch and libstyle/src.
if(TARGET style_tests)
  target_include_directories(style_tests SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_include_directories(style_tests PRIVATE ${CMAKE_SOURCE_DIR}/libstyle/src)
  target_link_libraries(style_tests PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
endif()
