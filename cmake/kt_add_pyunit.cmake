# kt_add_pyunit(<script.py> [WORKING_DIRECTORY dir])
#
# Registers a Python unittest script as a catkin test, the way catkin_add_gtest registers a gtest: it runs under
# `run_tests` and ctest, and writes JUnit XML to ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-<name>.xml.
# The script must end with `rosunit.unitrun(<package>, <name>, <TestCase>)`, which takes the result file from the
# --gtest_output=xml:<file> argument. (Debian's catkin_add_nosetests would need python3-nose, which this
# workspace does not otherwise need; rosunit comes with rostest.)
function(kt_add_pyunit script)
  cmake_parse_arguments(_pyunit "" "WORKING_DIRECTORY" "" ${ARGN})
  get_filename_component(_name ${script} NAME_WE)
  get_filename_component(_path ${script} ABSOLUTE)
  if(NOT EXISTS ${_path})
    message(FATAL_ERROR "kt_add_pyunit: no such file: ${_path}")
  endif()
  if(NOT _pyunit_WORKING_DIRECTORY)
    set(_pyunit_WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  set(_xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-${_name}.xml)
  catkin_run_tests_target("pyunit" ${_name} "pyunit-${_name}.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${_path} --gtest_output=xml:${_xml}"
    WORKING_DIRECTORY ${_pyunit_WORKING_DIRECTORY})
endfunction()
