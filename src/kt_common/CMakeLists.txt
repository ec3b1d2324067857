cmake_minimum_required(VERSION 3.16)
project(kt_common)

find_package(catkin REQUIRED)
include(cmake/kt_common-extras.cmake)  # what the other packages get through find_package
kt_package_defaults()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_common
  CFG_EXTRAS kt_common-extras.cmake
)

# kt_common: ROS-free, Eigen-free; POSIX, the standard library and CLI11 (header-only, inside cli.cpp only).
add_library(kt_common SHARED
  src/cli.cpp
  src/csv_reader.cpp
  src/numbers.cpp
  src/output_file.cpp
  src/png_image.cpp
)
target_include_directories(kt_common PUBLIC include)
# In a sanitizer build (tools/sanitize.sh) also the fuzz driver of every package's fuzz runs (kt_add_fuzz_target);
# it calls the sanitizers' interface, which only such a build has.
if(KT_SANITIZE)
  target_sources(kt_common PRIVATE src/fuzz_driver.cpp)
endif()
find_package(PNG REQUIRED)  # png_image.cpp: the OSMesa snapshots' PNG files
target_link_libraries(kt_common PRIVATE PNG::PNG)
find_package(CLI11 REQUIRED)  # Debian's libcli11-dev
target_link_libraries(kt_common PRIVATE CLI11::CLI11)

if(CATKIN_ENABLE_TESTING)
  kt_add_gtest(test_output_file test/test_output_file.cpp LIBRARIES kt_common)
  # The PNG round trip, writing through the output-file rules, what readPng refuses (zlib: a crafted header's CRC).
  kt_add_gtest(test_png_image test/test_png_image.cpp LIBRARIES kt_common ZLIB::ZLIB)
  kt_add_gtest(test_csv_reader test/test_csv_reader.cpp LIBRARIES kt_common)
  kt_add_gtest(test_cli test/test_cli.cpp LIBRARIES kt_common)
  kt_add_gtest(test_quantile test/test_quantile.cpp LIBRARIES kt_common)
endif()

kt_install_package_libraries(kt_common)
