// The ROS side's conversions and checks, without a master: hand-made messages in, expected values
// worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "adapter/messages.hpp"

namespace mavnav::rosnode {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(RosMessages, YawSurvivesTheQuaternionRoundTrip) {
  for (const double yaw : {0.0, 0.5, -1.2, 3.0}) {
    EXPECT_NEAR(quaternion_to_yaw(yaw_to_quaternion(yaw)), yaw, 1e-12);
  }
  // A quarter turn about z: w = z = √½.
  const auto q = yaw_to_quaternion(M_PI / 2);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(q.z, std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(std::isnan(quaternion_to_yaw(geometry_msgs::Quaternion{})));  // all zero
}

TEST(RosMessages, PoseChecksNameFrameAndNaN) {
  geometry_msgs::PoseStamped pose;
  pose.pose.orientation.w = 1.0;
  EXPECT_EQ(check_pose(pose, "world", "goal"), "");  // empty frame: the node's frame
  pose.header.frame_id = "world";
  EXPECT_EQ(check_pose(pose, "world", "goal"), "");
  pose.header.frame_id = "map";
  EXPECT_EQ(check_pose(pose, "world", "goal"), "goal is in frame 'map', expected 'world'");
  pose.header.frame_id = "world";
  pose.pose.position.y = kNaN;
  EXPECT_EQ(check_pose(pose, "world", "goal"), "goal position is not finite (NaN or inf)");
  pose.pose.position.y = 0.0;
  pose.pose.orientation.x = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check_pose(pose, "world", "goal"), "goal orientation is not finite (NaN or inf)");
  nav_msgs::Odometry odometry;
  odometry.pose.pose.orientation.w = 1.0;
  EXPECT_EQ(check_odometry(odometry, "world"), "");
  odometry.twist.twist.angular.z = kNaN;
  EXPECT_EQ(check_odometry(odometry, "world"), "odometry twist is not finite (NaN or inf)");
}

TEST(RosMessages, CloudPointsRoundTripInFloatAndDouble) {
  const std::vector<Eigen::Vector3d> points{{0.125, -1.0, 2.5}, {3.0, 4.0, 5.0}};
  std::string problem;
  const auto back = points_from_cloud(cloud_from_points(points, "world"), problem);
  ASSERT_TRUE(back) << problem;
  ASSERT_EQ(back->size(), 2U);
  EXPECT_EQ((*back)[0], points[0]);  // exact in float
  EXPECT_EQ((*back)[1], points[1]);
  // FLOAT64 fields in a wider point with padding before x, two rows.
  sensor_msgs::PointCloud2 cloud;
  cloud.height = 2;
  cloud.width = 1;
  cloud.point_step = 32;
  cloud.row_step = 32;
  for (int a = 0; a < 3; ++a) {
    sensor_msgs::PointField f;
    f.name = std::string(1, "xyz"[a]);
    f.offset = static_cast<std::uint32_t>(8 + 8 * a);
    f.datatype = sensor_msgs::PointField::FLOAT64;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  cloud.data.assign(64, 0);
  const double values[6] = {1.1, 2.2, 3.3, -4.4, -5.5, -6.6};
  for (int r = 0; r < 2; ++r) std::memcpy(cloud.data.data() + 32 * r + 8, values + 3 * r, 24);
  const auto wide = points_from_cloud(cloud, problem);
  ASSERT_TRUE(wide) << problem;
  EXPECT_EQ((*wide)[1], Eigen::Vector3d(-4.4, -5.5, -6.6));
}

TEST(RosMessages, CloudProblemsAreNamed) {
  std::string problem;
  auto cloud = cloud_from_points({{0, 0, 0}}, "world");
  cloud.fields[2].name = "intensity";
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud has no 'z' field (needs float x, y, z)");
  cloud = cloud_from_points({{0, 0, 0}}, "world");
  cloud.fields[0].datatype = sensor_msgs::PointField::UINT16;
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud field 'x' is not FLOAT32 or FLOAT64");
  cloud = cloud_from_points({{0, 0, 0}}, "world");
  cloud.fields[2].offset = 10;  // 10 + 4 > point_step 12
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud field 'z' lies beyond point_step");
  cloud = cloud_from_points({}, "world");
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud has no points");
  cloud = cloud_from_points({{0, 0, 0}, {kNaN, 0, 0}}, "world");
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud point 1 is not finite (NaN or inf)");
  cloud = cloud_from_points({{0, 0, 0}, {1, 1, 1}}, "world");
  cloud.data.pop_back();
  EXPECT_FALSE(points_from_cloud(cloud, problem));
  EXPECT_EQ(problem, "point cloud data is shorter than width, height, point_step and row_step say");
}

TEST(RosMessages, TrajectoryRoundTripAndChecks) {
  std::vector<Setpoint> setpoints(3);
  for (int i = 0; i < 3; ++i) {
    setpoints[i].time_s = 0.1 * i;
    setpoints[i].position = Eigen::Vector3d(i, 2.0 * i, 1.0);
    setpoints[i].velocity = Eigen::Vector3d(1.0, 2.0, 0.0);
    setpoints[i].acceleration = Eigen::Vector3d(0.0, 0.0, 0.5 * i);
    setpoints[i].yaw_rad = 0.25 * i;
    setpoints[i].yaw_rate_rad_s = 0.25;
  }
  auto msg = to_trajectory(setpoints, "world", ros::Time(5.0));
  EXPECT_EQ(msg.joint_names, std::vector<std::string>{"base_link"});
  std::string problem;
  const auto back = from_trajectory(msg, problem);
  ASSERT_EQ(problem, "");
  ASSERT_EQ(back.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(back[i].time_s, setpoints[i].time_s, 1e-9);
    EXPECT_EQ(back[i].position, setpoints[i].position);
    EXPECT_EQ(back[i].velocity, setpoints[i].velocity);
    EXPECT_EQ(back[i].acceleration, setpoints[i].acceleration);
    EXPECT_NEAR(back[i].yaw_rad, setpoints[i].yaw_rad, 1e-12);
    EXPECT_EQ(back[i].yaw_rate_rad_s, 0.25);
  }
  msg.points[2].time_from_start = msg.points[1].time_from_start;
  EXPECT_TRUE(from_trajectory(msg, problem).empty());
  EXPECT_EQ(problem, "trajectory point 2: time_from_start does not increase");
  msg = to_trajectory(setpoints, "world", ros::Time(5.0));
  msg.points[0].transforms[0].translation.x = kNaN;
  EXPECT_TRUE(from_trajectory(msg, problem).empty());
  EXPECT_EQ(problem, "trajectory point 0 is not finite (NaN or inf, or a zero quaternion)");
}

TEST(RosMessages, PathAndRouteMarkers) {
  const std::vector<Eigen::Vector3d> waypoints{{0, 0, 1}, {2, 0, 1}, {2, 2, 1}};
  const auto path = to_path(waypoints, "world", ros::Time(1.0));
  ASSERT_EQ(path.poses.size(), 3U);
  EXPECT_EQ(from_path(path), waypoints);
  EXPECT_NEAR(quaternion_to_yaw(path.poses[0].pose.orientation), 0.0, 1e-12);
  EXPECT_NEAR(quaternion_to_yaw(path.poses[1].pose.orientation), M_PI / 2, 1e-12);
  EXPECT_NEAR(quaternion_to_yaw(path.poses[2].pose.orientation), M_PI / 2, 1e-12);
  std::vector<Setpoint> trajectory(5);
  for (int i = 0; i < 5; ++i) trajectory[i].position = {0.5 * i, 0.0, 1.0};
  const auto markers = route_markers(waypoints, 0.5, "world", ros::Time(1.0), trajectory);
  ASSERT_EQ(markers.markers.size(), 4U);
  EXPECT_EQ(markers.markers[0].points.size(), 3U);  // line strip
  EXPECT_EQ(markers.markers[1].points.size(), 3U);  // waypoints
  // Tube spheres 0.25 m apart: 8 per 2 m segment, plus the end.
  EXPECT_EQ(markers.markers[2].points.size(), 17U);
  EXPECT_DOUBLE_EQ(markers.markers[2].scale.x, 1.0);
  ASSERT_EQ(markers.markers[3].points.size(), 5U);  // the trajectory's samples
  EXPECT_DOUBLE_EQ(markers.markers[3].points[4].x, 2.0);
  EXPECT_EQ(markers.markers[3].ns, "trajectory");
  const auto cleared = route_markers({}, 0.5, "world", ros::Time(1.0));
  for (const auto& m : cleared.markers) EXPECT_EQ(m.action, visualization_msgs::Marker::DELETE);
}

}  // namespace
}  // namespace mavnav::rosnode
