cmake_minimum_required(VERSION 3.16)
project(kt_inverse)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_inverse_runtime
  DEPENDS EIGEN3
)

# ---- runtime (Eigen only) ----
# kt_inverse_runtime: model configuration, the weights file (docs/kt_weights_format.md) and the Eigen inference of
# the GPT (window and stream) and the FFNN. No ROS, no libtorch.
add_library(kt_inverse_runtime
  src/model_config.cpp
  src/weights_file.cpp
)
target_include_directories(kt_inverse_runtime PUBLIC include ${EIGEN3_INCLUDE_DIRS})

# ---- trainer (libtorch) ----
# helper-T: kt_train goes here.

# ---- benchmarks ----

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_kt_inverse_weights test/test_weights_file.cpp)
  if(TARGET test_kt_inverse_weights)
    target_link_libraries(test_kt_inverse_weights kt_inverse_runtime GTest::gtest_main)
  endif()
endif()

install(TARGETS kt_inverse_runtime
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
