# The `mocap` CLI: one file per subcommand (cmd_*.cpp), each registering itself.
#
# Two executables, so that the commands that need no model start without LibTorch (about 290
# shared libraries): `mocap` holds every subcommand that libmocap serves, and hands the model
# subcommands (cmd_style_*.cpp: train, eval, transfer, generate, classify) over to `mocap-style`
# beside it, as git does with git-NAME. `mocap-style` holds those alone and links libstyle.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
set(CORE_SOURCES ${CLI_SOURCES})
list(FILTER CORE_SOURCES EXCLUDE REGEX "cmd_style_[^/]*\\.cpp$")
set(STYLE_SOURCES ${CLI_SOURCES})
list(FILTER STYLE_SOURCES INCLUDE REGEX "cmd_style_[^/]*\\.cpp$")

function(mocap_cli_target name output)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
                         ${CMAKE_CURRENT_SOURCE_DIR}/cli_kit.cpp
                         ${CMAKE_CURRENT_SOURCE_DIR}/batch.cpp)
  set_target_properties(${name} PROPERTIES OUTPUT_NAME ${output}
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PRIVATE ${STB_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE mocap::mocap CLI11::CLI11 nlohmann_json::nlohmann_json
                        mocap_warnings)
endfunction()

mocap_cli_target(mocap_cli mocap ${CORE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/style_stubs.cpp)
if(TARGET style)
  mocap_cli_target(mocap_style mocap-style ${STYLE_SOURCES})
  target_link_libraries(mocap_style PRIVATE style::style)
  target_compile_definitions(mocap_style PRIVATE MOCAP_STYLE_BINARY=1)
  target_compile_definitions(mocap_cli PRIVATE MOCAP_WITH_TORCH=1)
  # Whatever runs `mocap` may hand over to `mocap-style`: build both together.
  add_dependencies(mocap_cli mocap_style)
endif()
install(TARGETS mocap_cli RUNTIME DESTINATION bin)
if(TARGET mocap_style)
  install(TARGETS mocap_style RUNTIME DESTINATION bin)
endif()
