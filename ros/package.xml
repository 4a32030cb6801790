<?xml version="1.0"?>
<package format="2">
  <name>mavnav_ros</name>
  <version>0.1.0</version>
  <description>
    ROS 1 nodes of mavnav: the planner (goal and odometry in, minimum-snap
    MultiDOFJointTrajectory out), the embedded Firefly simulator on simulated time, and the
    EuRoC Task 4 judge. A thin adapter over the mavnav library, which it builds from the parent
    folder.
  </description>
  <maintainer email="mavnav@example.org">mavnav</maintainer>
  <license>see the repository</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>pkg-config</build_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <exec_depend>rosout</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <depend>eigen</depend>
  <depend>octomap</depend>
  <test_depend>gtest</test_depend>
</package>
