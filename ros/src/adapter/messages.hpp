// The ROS side of mavnav's nodes: conversions between ROS messages and the library's types, and
// the checks every incoming message passes before it reaches the library (frame, finite numbers,
// the point cloud's layout). Pure functions of their inputs — no node handle, no master — so the
// unit tests exercise them directly; the nodes only wire them to topics. C++17 and ROS only: the
// library is reached through the bridge headers of core/ (core/planner_core.hpp says why).
//
// A check returns the empty string when the message is usable, else the reason in words, which the
// node logs with ROS_WARN and reports on ~status.
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Quaternion.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/Marker.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/planner_core.hpp"

namespace mavnav::rosnode {

[[nodiscard]] Eigen::Vector3d to_eigen(const geometry_msgs::Point& p);
[[nodiscard]] Eigen::Vector3d to_eigen(const geometry_msgs::Vector3& v);
[[nodiscard]] geometry_msgs::Point to_point(const Eigen::Vector3d& p);
[[nodiscard]] geometry_msgs::Vector3 to_vector3(const Eigen::Vector3d& v);
// Rotation about world z by `yaw_rad` (roll and pitch zero).
[[nodiscard]] geometry_msgs::Quaternion yaw_to_quaternion(double yaw_rad);
// The heading of a quaternion (rotation about z of its x axis); NaN for a zero quaternion.
[[nodiscard]] double quaternion_to_yaw(const geometry_msgs::Quaternion& q);

// A header frame must name `frame_id`; an empty frame is taken to mean it (hand-typed messages).
[[nodiscard]] std::string check_frame(const std::string& message_frame, const std::string& frame_id,
                                      const std::string& what);
// Frame, then finite position and orientation.
[[nodiscard]] std::string check_pose(const geometry_msgs::PoseStamped& pose,
                                     const std::string& frame_id, const std::string& what);
// Frame, then finite pose and twist.
[[nodiscard]] std::string check_odometry(const nav_msgs::Odometry& odometry,
                                         const std::string& frame_id);

// The points of a cloud of occupied voxel centres (octomap_server's octomap_point_cloud_centers).
// `problem` is set (and nullopt returned) for a cloud without FLOAT32/FLOAT64 x, y, z fields, an
// inconsistent layout, a big-endian cloud, a non-finite point or no points.
[[nodiscard]] std::optional<std::vector<Eigen::Vector3d>> points_from_cloud(
    const sensor_msgs::PointCloud2& cloud, std::string& problem);
// The inverse for tests and tools: one FLOAT32 x, y, z point per entry.
[[nodiscard]] sensor_msgs::PointCloud2 cloud_from_points(const std::vector<Eigen::Vector3d>& points,
                                                         const std::string& frame_id);

[[nodiscard]] nav_msgs::Path to_path(const std::vector<Eigen::Vector3d>& waypoints,
                                     const std::string& frame_id, const ros::Time& stamp);
[[nodiscard]] std::vector<Eigen::Vector3d> from_path(const nav_msgs::Path& path);

// The setpoints as a MultiDOFJointTrajectory of one joint, `base_link`: positions, velocities,
// accelerations and yaw (as rotation; yaw rate as angular velocity z), times from `stamp`.
[[nodiscard]] trajectory_msgs::MultiDOFJointTrajectory to_trajectory(
    const std::vector<Setpoint>& setpoints, const std::string& frame_id, const ros::Time& stamp);
// The setpoints of a MultiDOFJointTrajectory (first transform of each point); `problem` set and an
// empty vector returned for no points, a point without a transform, non-finite values or times
// that do not increase strictly.
[[nodiscard]] std::vector<Setpoint> from_trajectory(
    const trajectory_msgs::MultiDOFJointTrajectory& trajectory, std::string& problem);

// The route for RViz: namespace "path" (line strip), "waypoints" (spheres), "safety_tube"
// (translucent spheres of radius `radius_m` at most radius/2 apart along the path) and
// "trajectory" (a thin line through the sampled positions the controller is sent). An empty path
// deletes them.
[[nodiscard]] visualization_msgs::MarkerArray route_markers(
    const std::vector<Eigen::Vector3d>& waypoints, double radius_m, const std::string& frame_id,
    const ros::Time& stamp, const std::vector<Setpoint>& trajectory = {});
// Voxels as one cube list ("occupied") of cubes `size_m` wide, coloured by height.
[[nodiscard]] visualization_msgs::MarkerArray voxel_markers(
    const std::vector<Eigen::Vector3d>& centres, double size_m, const std::string& frame_id,
    const ros::Time& stamp);

}  // namespace mavnav::rosnode
