# mavnav's ROS 1 nodes: a thin adapter over the library (planner, simulator and task judge over
# topics). Nothing under include/ or src/ sees ROS; everything ROS lives here.
#
# Built from the top-level project (MAVNAV_ROS=AUTO|ON) or on its own, e.g. inside a catkin
# workspace (package.xml), where it builds the library from the parent folder first. Debian's ROS
# ships pkg-config files for roscpp and header-only messages, so no catkin is needed to link.
cmake_minimum_required(VERSION 3.25)
if(NOT TARGET mavnav_core)
  project(mavnav_ros VERSION 0.1.0 LANGUAGES CXX)
  set(MAVNAV_ROS OFF CACHE STRING "" FORCE)  # the parent project must not add this folder again
  set(MAVNAV_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_CURRENT_BINARY_DIR}/mavnav)
  # Imported targets are local to the folder that found them.
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  # Inside a catkin workspace (catkin_make / catkin build pass CATKIN_DEVEL_PREFIX).
  if(DEFINED CATKIN_DEVEL_PREFIX)
    find_package(catkin REQUIRED)
    catkin_package()
  endif()
  set(MAVNAV_ROS_REQUIRED ON)
endif()

find_package(PkgConfig)
set(MAVNAV_ROS_PROBLEM "")
if(PkgConfig_FOUND)
  pkg_check_modules(MAVNAV_ROSCPP IMPORTED_TARGET roscpp rosconsole roscpp_serialization rostime)
  if(NOT MAVNAV_ROSCPP_FOUND)
    set(MAVNAV_ROS_PROBLEM "pkg-config finds no roscpp (Debian: libroscpp-dev)")
  endif()
else()
  set(MAVNAV_ROS_PROBLEM "pkg-config is missing")
endif()
# The messages are header-only; one header per package proves it is installed.
foreach(header std_msgs/String.h geometry_msgs/PoseStamped.h nav_msgs/GetPlan.h
               sensor_msgs/PointCloud2.h trajectory_msgs/MultiDOFJointTrajectory.h
               visualization_msgs/MarkerArray.h rosgraph_msgs/Clock.h tf2_msgs/TFMessage.h)
  string(MAKE_C_IDENTIFIER ${header} header_var)
  find_path(MAVNAV_ROS_${header_var} ${header})
  if(NOT MAVNAV_ROS_${header_var} AND NOT MAVNAV_ROS_PROBLEM)
    set(MAVNAV_ROS_PROBLEM "${header} is missing (Debian: lib<package>-dev)")
  endif()
endforeach()
if(MAVNAV_ROS_PROBLEM)
  if(MAVNAV_ROS_REQUIRED)
    message(FATAL_ERROR "MAVNAV_ROS=ON: ${MAVNAV_ROS_PROBLEM}")
  endif()
  message(STATUS "mavnav ROS nodes skipped: ${MAVNAV_ROS_PROBLEM}")
  return()
endif()
message(STATUS "mavnav ROS nodes: building ros/ (roscpp ${MAVNAV_ROSCPP_roscpp_VERSION})")

# Two halves, because ROS 1's message headers do not compile as C++20 (std::allocator<void>::
# rebind) and the library's headers need C++20: core/ is the library side (C++20, no ROS),
# adapter/ and the nodes the ROS side (C++17, no library header). They meet in core/'s headers,
# which use only the standard library and Eigen (core/planner_core.hpp).
file(GLOB MAVNAV_ROS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(mavnav_ros_core STATIC ${MAVNAV_ROS_CORE_SOURCES})
target_include_directories(mavnav_ros_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mavnav_ros_core PUBLIC Eigen3::Eigen
                      PRIVATE mavnav_core mavnav_warnings nlohmann_json::nlohmann_json)
target_compile_definitions(mavnav_ros_core PRIVATE
                           MAVNAV_DATA_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/..")
file(GLOB MAVNAV_ROS_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/adapter/*.cpp)
add_library(mavnav_ros_adapter STATIC ${MAVNAV_ROS_ADAPTER_SOURCES})
target_link_libraries(mavnav_ros_adapter PUBLIC mavnav_ros_core PkgConfig::MAVNAV_ROSCPP
                      PRIVATE mavnav_warnings)
set_target_properties(mavnav_ros_adapter PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)

# roslaunch finds a node as <prefix>/lib/<package>/<type> for each catkin prefix (a folder with a
# .catkin marker) on CMAKE_PREFIX_PATH: the build tree's devel/ is one, without catkin.
set(MAVNAV_ROS_DEVEL ${CMAKE_CURRENT_BINARY_DIR}/devel)
file(MAKE_DIRECTORY ${MAVNAV_ROS_DEVEL}/lib/mavnav_ros)
file(TOUCH ${MAVNAV_ROS_DEVEL}/.catkin)
foreach(node planner sim task)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${node}_node.cpp)
    continue()
  endif()
  add_executable(mavnav_${node}_node ${CMAKE_CURRENT_SOURCE_DIR}/src/${node}_node.cpp)
  target_link_libraries(mavnav_${node}_node PRIVATE mavnav_ros_adapter mavnav_warnings)
  set_target_properties(mavnav_${node}_node PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF
                        RUNTIME_OUTPUT_DIRECTORY ${MAVNAV_ROS_DEVEL}/lib/mavnav_ros)
  install(TARGETS mavnav_${node}_node RUNTIME DESTINATION lib/mavnav_ros)
endforeach()
install(DIRECTORY launch rviz DESTINATION share/mavnav_ros)

if(MAVNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Goal-to-trajectory latency over the topics vs direct calls (docs/ros.md, "Benchmark"); run by
# hand under ros/tests/ros_harness.py, not in ctest (no timing in tests).
add_executable(mavnav_ros_latency_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/latency_bench.cpp)
target_link_libraries(mavnav_ros_latency_bench PRIVATE mavnav_ros_adapter mavnav_warnings)
set_target_properties(mavnav_ros_latency_bench PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
