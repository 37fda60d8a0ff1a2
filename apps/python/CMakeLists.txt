# The `mocap` Python module (pybind11 from Debian's pybind11-dev), for Debian's /usr/bin/python3.
# Built into build/python/; `cmake --install` puts it in that Python's site directory for the
# install prefix (/usr/local/lib/python3/dist-packages on Debian), with its type stubs.
if(MOCAP_SANITIZE OR MOCAP_FUZZ)
  return()  # an instrumented module does not load into an uninstrumented python3
endif()
# Debian's python3 (with python3-numpy), not another one earlier on PATH.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module: skipped (needs python3-dev and pybind11-dev; scripts/deps.sh)")
  return()
endif()

set(MOCAP_PYTHON ${Python3_EXECUTABLE} CACHE INTERNAL "the Python the module is built for")
pybind11_add_module(mocap_python MODULE ${CMAKE_CURRENT_SOURCE_DIR}/module.cpp)
set_target_properties(mocap_python PROPERTIES OUTPUT_NAME mocap
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(mocap_python PRIVATE mocap::mocap mocap_warnings)
# The static libraries go into a shared module.
set_target_properties(mocap PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(TARGET style)
  set_target_properties(style PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(mocap_python PRIVATE style::style)
  target_compile_definitions(mocap_python PRIVATE MOCAP_PY_WITH_STYLE=1)
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/mocap.pyi ${CMAKE_BINARY_DIR}/python/mocap.pyi COPYONLY)

if(NOT MOCAP_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import site, sysconfig; p = '${CMAKE_INSTALL_PREFIX}'; s = [d for d in site.getsitepackages() if d.startswith(p + '/')]; print(s[0] if s else sysconfig.get_path('platlib', 'posix_prefix', vars={'base': p, 'platbase': p}))"
    OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(MOCAP_PYTHON_INSTALL_DIR "${_site}" CACHE PATH "where cmake --install puts the mocap module")
endif()
# Relative to the prefix where it is under it, so that `cmake --install --prefix P` moves it.
set(_dest "${MOCAP_PYTHON_INSTALL_DIR}")
string(FIND "${_dest}" "${CMAKE_INSTALL_PREFIX}/" _at)
if(_at EQUAL 0)
  string(LENGTH "${CMAKE_INSTALL_PREFIX}/" _n)
  string(SUBSTRING "${_dest}" ${_n} -1 _dest)
endif()
install(TARGETS mocap_python LIBRARY DESTINATION ${_dest})
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/mocap.pyi DESTINATION ${_dest})
