# The CMake helpers of the workspace's packages, found with the package: find_package(catkin REQUIRED COMPONENTS
# kt_common ...) includes this file (catkin_package(CFG_EXTRAS) of kt_common), in a workspace built as one CMake tree
# and in a per-package (isolated) build alike.

# kt_package_defaults(): the compile settings of every package of the workspace. C++17; Release unless a build type
# is given; warnings; position-independent code everywhere, since the packages' libraries are shared and their
# static helpers end up in the nodelet libraries.
macro(kt_package_defaults)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-Wall -Wextra)
endmacro()

# kt_import_package_libraries(<package> <library>...): for each <library>, one of the libraries <package> exports
# (its catkin_package(LIBRARIES ...); <package> found as a catkin component), an imported target <package>::<library>
# to link: the library with the package's include directories. It stands for the library's target when the workspace
# is one CMake tree and for its file in a per-package build. A library the package does not export is an error, so
# that no package links another's internals. In a per-package build the library file alone does not bring the
# libraries it is built on; the package lists them as <package>_<library>_DEPENDS (<package>::<library> names, in
# its CFG_EXTRAS), and they are imported and linked with it.
function(kt_import_package_libraries package)
  foreach(library IN LISTS ARGN)
    set(found "")
    foreach(item IN LISTS ${package}_LIBRARIES)
      if(item STREQUAL library OR item MATCHES "/lib${library}\\.(so|a)$")
        set(found ${item})
        break()
      endif()
    endforeach()
    if(NOT found)
      message(FATAL_ERROR "${PROJECT_NAME}: package '${package}' exports no library '${library}' (its "
                          "catkin_package(LIBRARIES ...): ${${package}_LIBRARIES}); is '${package}' a component of "
                          "find_package(catkin ...)?")
    endif()
    if(NOT TARGET ${package}::${library})
      add_library(${package}::${library} INTERFACE IMPORTED)
      set(link ${found})
      foreach(dependency IN LISTS ${package}_${library}_DEPENDS)
        string(REPLACE "::" ";" names "${dependency}")
        kt_import_package_libraries(${names})
        list(APPEND link ${dependency})
      endforeach()
      set_target_properties(${package}::${library} PROPERTIES INTERFACE_LINK_LIBRARIES "${link}"
                            INTERFACE_INCLUDE_DIRECTORIES "${${package}_INCLUDE_DIRS}")
    endif()
  endforeach()
endfunction()

# kt_package_executable(<variable> <package> <executable>): the path of an executable of another package in its
# devel or install space (catkin's lib/<package>/), for tests that run it as a process.
function(kt_package_executable variable package executable)
  get_filename_component(path "${${package}_DIR}/../../../lib/${package}/${executable}" ABSOLUTE)
  set(${variable} ${path} PARENT_SCOPE)
endfunction()

# kt_install_package_libraries(<library>...): installs the libraries the package exports and its headers,
# include/<package>/, where catkin's configuration of an installed package looks for them.
function(kt_install_package_libraries)
  install(TARGETS ${ARGN} ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
          LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
endfunction()

# Shared by the test helpers below: LIBRARIES linked, INCLUDE_DIRS (the package's private headers), DEFINITIONS
# compiled in, and TOOLS: executables the test runs as processes, each passed as the definition
# KT_<NAME>_BINARY="<path>" (kt_forward -> KT_FORWARD_BINARY); a tool of this package is its target, built before the
# test; <package>/<executable> names another package's executable.
function(_kt_test_target_settings target)
  cmake_parse_arguments(arg "" "" "LIBRARIES;INCLUDE_DIRS;DEFINITIONS;TOOLS" ${ARGN})
  target_link_libraries(${target} ${arg_LIBRARIES})
  target_include_directories(${target} PRIVATE ${arg_INCLUDE_DIRS})
  if(catkin_EXPORTED_TARGETS)  # the generated headers (messages) of the packages it uses
    add_dependencies(${target} ${catkin_EXPORTED_TARGETS})
  endif()
  if(arg_DEFINITIONS)
    target_compile_definitions(${target} PRIVATE ${arg_DEFINITIONS})
  endif()
  foreach(tool IN LISTS arg_TOOLS)
    if(tool MATCHES "^([^/]+)/([^/]+)$")
      set(executable ${CMAKE_MATCH_2})
      kt_package_executable(path ${CMAKE_MATCH_1} ${executable})
    else()
      set(executable ${tool})
      set(path "$<TARGET_FILE:${tool}>")
      add_dependencies(${target} ${tool})
    endif()
    string(TOUPPER "${executable}" name)
    target_compile_definitions(${target} PRIVATE ${name}_BINARY="${path}")
  endforeach()
endfunction()

# kt_add_gtest(<name> <source>... [LIBRARIES ...] [INCLUDE_DIRS ...] [DEFINITIONS ...] [TOOLS ...]):
# a gtest of the package (catkin_add_gtest: built by the `tests` target, run by ctest and run_tests) with gtest's
# main().
function(kt_add_gtest name)
  cmake_parse_arguments(arg "" "" "LIBRARIES;INCLUDE_DIRS;DEFINITIONS;TOOLS" ${ARGN})
  catkin_add_gtest(${name} ${arg_UNPARSED_ARGUMENTS})
  if(NOT TARGET ${name})  # no gtest: catkin has said so
    return()
  endif()
  _kt_test_target_settings(${name} LIBRARIES ${arg_LIBRARIES} GTest::gtest_main INCLUDE_DIRS ${arg_INCLUDE_DIRS}
                           DEFINITIONS ${arg_DEFINITIONS} TOOLS ${arg_TOOLS})
endfunction()

# kt_add_rostest_node(<name> <source>... [LIBRARIES ...] [INCLUDE_DIRS ...] [DEFINITIONS ...] [TOOLS ...]): the gtest
# node of a rostest (it has its own main(), which starts ROS): built by the `tests` target only, with the package's
# catkin libraries.
function(kt_add_rostest_node name)
  cmake_parse_arguments(arg "" "" "LIBRARIES;INCLUDE_DIRS;DEFINITIONS;TOOLS" ${ARGN})
  add_executable(${name} EXCLUDE_FROM_ALL ${arg_UNPARSED_ARGUMENTS})
  _kt_test_target_settings(${name} LIBRARIES ${arg_LIBRARIES} ${catkin_LIBRARIES} GTest::gtest
                           INCLUDE_DIRS ${arg_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS} DEFINITIONS ${arg_DEFINITIONS}
                           TOOLS ${arg_TOOLS})
  if(TARGET tests)
    add_dependencies(tests ${name})
  endif()
endfunction()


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

# kt_add_fuzz_target(<name> <iterations> [LIBRARIES <library>...] [ENVIRONMENT <VAR=value>...]): in a sanitizer
# build (-DKT_SANITIZE=ON, tools/sanitize.sh), the fuzz run fuzz_<name> of the package: test/fuzz/fuzz_<name>.cpp
# over kt_common's fuzz driver (kt_common/testing/fuzz_driver.hpp), the seeds of test/fuzz/corpus/<name>/ and a fixed
# number of mutations from a fixed seed, as a ctest test that any finding fails; built by the kt_fuzz_targets target.
# ENVIRONMENT replaces the sanitizers' default options: a single block over 64 MiB is an ASan error (a report, not a
# nullptr), leaks are findings, UBSan reports through abort() so that the driver can name the input.
function(kt_add_fuzz_target name iterations)
  cmake_parse_arguments(arg "" "" "LIBRARIES;ENVIRONMENT" ${ARGN})
  if(NOT arg_ENVIRONMENT)
    set(arg_ENVIRONMENT
        "ASAN_OPTIONS=allocator_may_return_null=0:max_allocation_size_mb=64:hard_rss_limit_mb=2048:detect_leaks=1"
        "UBSAN_OPTIONS=print_stacktrace=1:abort_on_error=1")
  endif()
  if(NOT TARGET kt_fuzz_targets)
    add_custom_target(kt_fuzz_targets)
  endif()
  set(folder ${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz)
  add_executable(fuzz_${name} EXCLUDE_FROM_ALL ${folder}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} ${arg_LIBRARIES} kt_common::kt_common)
  add_dependencies(kt_fuzz_targets fuzz_${name})
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} --corpus ${folder}/corpus/${name} --iterations ${iterations} --seed 1 --timeout-ms 5000
                   --max-alloc-mb 64 --findings ${CMAKE_BINARY_DIR}/fuzz_findings)
  set_tests_properties(fuzz_${name} PROPERTIES ENVIRONMENT "${arg_ENVIRONMENT}")
endfunction()
