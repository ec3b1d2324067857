# The catkin packages of this repository (kt_msgs, kt_cosserat_sim, kt_bringup, ...). Added by the root
# CMakeLists.txt, in both of its modes. catkin_workspace() (catkin's cmake/catkin_workspace.cmake) searches
# CMAKE_CURRENT_SOURCE_DIR -- this folder -- for package.xml files, orders the packages by their dependencies and
# add_subdirectory()s each one. A new package needs no line here: a folder with package.xml + CMakeLists.txt is enough.
#
# Note for the "cloned into another workspace" case: CATKIN_WHITELIST_PACKAGES / CATKIN_BLACKLIST_PACKAGES of the
# outer catkin_make apply here too, so a whitelist there must name our packages as well as kt_soft_limb.
catkin_workspace()
