cmake_minimum_required(VERSION 3.16)
project(kt_cosserat_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp kt_msgs geometry_msgs visualization_msgs tf2_ros tf2_msgs)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_cosserat_model
  CATKIN_DEPENDS kt_msgs geometry_msgs
  DEPENDS EIGEN3
)

# ---- ROS-free model library (Eigen only) ----
add_library(kt_cosserat_model
  src/forward_solver.cpp
  src/lie_group.cpp
  src/limb_parameters.cpp
  src/rod_solution.cpp
  src/section_equilibrium.cpp
  src/shooting_solver.cpp
  src/tapered_rod.cpp
  src/two_stage_solver.cpp
)
target_include_directories(kt_cosserat_model PUBLIC include ${EIGEN3_INCLUDE_DIRS})

# ---- command-line tools ----

# ---- simulated-limb node ----

# ---- benchmarks ----

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_cosserat_model
    test/test_analytic_arc.cpp
  )
  # Debian's catkin_add_gtest links GTest::gtest only (no main()): gtest_main supplies it.
  target_link_libraries(test_cosserat_model kt_cosserat_model GTest::gtest_main)
endif()

install(TARGETS kt_cosserat_model
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
