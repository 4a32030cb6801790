<!-- EuRoC Task 4 over ROS: mavnav_sim_node (the Firefly on simulated time), mavnav_planner_node
     (goal + odometry -> command/trajectory) and mavnav_task_node (publishes the waypoints, judges,
     writes ~result and ends the launch).
       roslaunch ros/launch/task.launch task:=t4.3 [bag:=/tmp/t43.bag] [result:=/tmp/t43.json]
     Planner limits default to `mavnav fly`'s (radius 0.6 m, 10 m/s, 8 m/s²). The nodes are found
     through ROS_PACKAGE_PATH=<source>/ros and CMAKE_PREFIX_PATH=<build>/ros/devel (docs/ros.md). -->
<launch>
  <arg name="task" default="t4.3"/>
  <arg name="mission" default=""/>
  <arg name="seed" default="1"/>
  <arg name="bag" default=""/>
  <arg name="result" default=""/>
  <arg name="real_time_factor" default="0"/>
  <arg name="radius" default="0.6"/>
  <arg name="vmax" default="10"/>
  <arg name="amax" default="8"/>
  <arg name="planner" default="astar"/>
  <!-- fly: the legs `mavnav fly` flies (pipeline::MavnavPipeline); plan: `mavnav plan`'s chain -->
  <arg name="profile" default="fly"/>
  <arg name="timeout" default="600"/>

  <param name="/use_sim_time" value="true"/>

  <node name="mavnav_sim" pkg="mavnav_ros" type="mavnav_sim_node"
        output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
  </node>

  <node name="mavnav_planner" pkg="mavnav_ros" type="mavnav_planner_node"
        output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="radius" value="$(arg radius)"/>
    <param name="vmax" value="$(arg vmax)"/>
    <param name="amax" value="$(arg amax)"/>
    <param name="profile" value="$(arg profile)"/>
  </node>

  <node name="mavnav_task" pkg="mavnav_ros" type="mavnav_task_node"
        output="screen" required="true">
    <param name="task" value="$(arg task)"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="result" value="$(arg result)"/>
    <param name="timeout" value="$(arg timeout)"/>
  </node>

  <node if="$(eval bag != '')" name="mavnav_bag" pkg="rosbag" type="record"
        args="-O $(arg bag) /clock /odometry /ground_truth/odometry /goal /command/trajectory /command/pose /collision /mavnav_planner/path /mavnav_planner/status /mavnav_task/status"/>
</launch>
