find_package(GTest REQUIRED)

# Conversions and checks of the ROS side, without a master.
add_executable(mavnav_ros_messages_tests test_messages.cpp)
target_link_libraries(mavnav_ros_messages_tests PRIVATE mavnav_ros_adapter mavnav_warnings
                      GTest::gtest_main)
set_target_properties(mavnav_ros_messages_tests PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
add_test(NAME ros_messages COMMAND mavnav_ros_messages_tests)

# The library-side checks the node tests apply (C++20, no ROS).
add_library(mavnav_ros_map_check STATIC map_check.cpp)
target_include_directories(mavnav_ros_map_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mavnav_ros_map_check PUBLIC Eigen3::Eigen PRIVATE mavnav_core mavnav_warnings)
target_compile_definitions(mavnav_ros_map_check PRIVATE
                           MAVNAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")

# Node tests: each runs against its own rosmaster on a free port (ros_harness.py), which also stops
# every process it started.
set(MAVNAV_ROS_HARNESS ${CMAKE_CURRENT_SOURCE_DIR}/ros_harness.py)
set(MAVNAV_POWER_PLANT ${CMAKE_CURRENT_SOURCE_DIR}/../../data/euroc_power_plant_2015.bt)
add_executable(mavnav_ros_planner_tests test_planner_node.cpp)
target_link_libraries(mavnav_ros_planner_tests PRIVATE mavnav_ros_adapter mavnav_ros_map_check
                      mavnav_warnings GTest::gtest)
set_target_properties(mavnav_ros_planner_tests PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
add_test(NAME ros_planner_node
         COMMAND ${MAVNAV_ROS_HARNESS} --timeout 300
                 --node "$<TARGET_FILE:mavnav_planner_node> __name:=planner _map:=${MAVNAV_POWER_PLANT}"
                 --node "$<TARGET_FILE:mavnav_planner_node> __name:=planner __ns:=/empty _cloud_padding:=2.0"
                 --node "$<TARGET_FILE:mavnav_planner_node> __name:=planner __ns:=/tight _budget_ms:=0.01 _map:=${MAVNAV_POWER_PLANT}"
                 -- $<TARGET_FILE:mavnav_ros_planner_tests>)
set_tests_properties(ros_planner_node PROPERTIES TIMEOUT 400 LABELS ros)

# The closed loop: ros/launch/task.launch (simulator, planner and task nodes over topics) flies the
# task; the result is checked beside `mavnav fly` (check_task_result.py).
foreach(task t4.3 t4.2)
  set(result ${CMAKE_CURRENT_BINARY_DIR}/task_${task}.json)
  set(extra "")
  set(bag_arg "")
  if(task STREQUAL "t4.2")
    # t4.2 also records the flight (task.launch bag:=) and checks the bag's topics.
    set(bag ${CMAKE_CURRENT_BINARY_DIR}/task_${task}.bag)
    set(extra "--sensor-failure --bag ${bag}")
    set(bag_arg "bag:=${bag}")
  endif()
  add_test(NAME ros_task_${task}
           COMMAND ${MAVNAV_ROS_HARNESS} --timeout 400 --
                   sh -c "rm -f ${result} ${bag} && roslaunch ${CMAKE_CURRENT_SOURCE_DIR}/../launch/task.launch task:=${task} result:=${result} timeout:=300 ${bag_arg} && ${CMAKE_CURRENT_SOURCE_DIR}/check_task_result.py ${result} $<TARGET_FILE:mavnav> ${task} ${extra}")
  set_tests_properties(ros_task_${task} PROPERTIES TIMEOUT 500 LABELS ros
    ENVIRONMENT "ROS_PACKAGE_PATH=${CMAKE_CURRENT_SOURCE_DIR}/..;CMAKE_PREFIX_PATH=${MAVNAV_ROS_DEVEL};PYTHONUNBUFFERED=1")
endforeach()
