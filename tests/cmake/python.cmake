# The Python module's suite (tests/python, unittest) with the Python it was built for (Debian's
# /usr/bin/python3), against the CLI's own outputs, the Bandai clips where unpacked, and the
# BVH corpus where present.
if(TARGET mocap_python)
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                   MOCAP_BIN=$<TARGET_FILE:mocap_cli> MOCAP_BANDAI_DIR=${MOCAP_BANDAI_DIR}
                   MOCAP_CORPUS_DIR=${MOCAP_SHARED_DATA_DIR}/corpus
                   ${MOCAP_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -v)
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 300)
endif()
