# The `mocap` CLI: one binary, one file per subcommand (cmd_*.cpp), each registering itself.
# Subcommands that need libstyle live in cmd_style_*.cpp and build only with MOCAP_WITH_TORCH.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT TARGET style)
  list(FILTER CLI_SOURCES EXCLUDE REGEX "cmd_style_[^/]*\\.cpp$")
endif()
add_executable(mocap_cli ${CLI_SOURCES})
set_target_properties(mocap_cli PROPERTIES OUTPUT_NAME mocap RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(mocap_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(mocap_cli SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(mocap_cli PRIVATE mocap::mocap CLI11::CLI11 nlohmann_json::nlohmann_json
                      mocap_warnings)
if(TARGET style)
  target_link_libraries(mocap_cli PRIVATE style::style)
  target_compile_definitions(mocap_cli PRIVATE MOCAP_WITH_TORCH=1)
endif()
