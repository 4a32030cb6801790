// mavnav_planner_node: plans each goal from the latest odometry through the map and publishes the
// minimum-snap trajectory for a position controller (RotorS' lee_position_controller_node reads
// command/trajectory). Parameters, topics and services: docs/ros.md.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/GetPlan.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <memory>
#include <optional>

#include "adapter/messages.hpp"
#include "core/planner_core.hpp"

namespace mavnav::rosnode {
namespace {

constexpr std::size_t kMaxVoxelMarkers = 2'000'000;

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, PlannerSettings settings)
      : core_(std::move(settings)), frame_(core_.settings().frame_id) {
    path_pub_ = pnh.advertise<nav_msgs::Path>("path", 1, true);
    markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    map_markers_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("map_markers", 1, true);
    status_pub_ = pnh.advertise<std_msgs::String>("status", 10, true);
    trajectory_pub_ =
        nh.advertise<trajectory_msgs::MultiDOFJointTrajectory>("command/trajectory", 1);
    if (core_.has_map()) publish_map_markers();
    odometry_sub_ = nh.subscribe("odometry", 10, &PlannerNode::on_odometry, this,
                                 ros::TransportHints().tcpNoDelay());
    goal_sub_ =
        nh.subscribe("goal", 10, &PlannerNode::on_goal, this, ros::TransportHints().tcpNoDelay());
    cloud_sub_ = nh.subscribe("octomap_point_cloud_centers", 1, &PlannerNode::on_cloud, this);
    plan_srv_ = pnh.advertiseService("plan", &PlannerNode::on_plan, this);
    ROS_INFO("mavnav planner: ready (%s)",
             core_.has_map() ? ("map " + core_.map_source()).c_str() : "no map yet");
  }

 private:
  void publish_map_markers() {
    bool truncated = false;
    const auto centres = core_.occupied_centres(kMaxVoxelMarkers, &truncated);
    map_markers_pub_.publish(voxel_markers(centres, core_.resolution(), frame_, ros::Time::now()));
    if (truncated) {
      ROS_WARN("mavnav planner: ~map_markers shows the first %zu occupied voxels only",
               kMaxVoxelMarkers);
    }
  }

  void publish_status(const std::string& status) {
    std_msgs::String msg;
    msg.data = status;
    status_pub_.publish(msg);
  }

  void warn(const std::string& query, const std::string& reason) {
    ROS_WARN("mavnav planner: %s rejected: %s", query.c_str(), reason.c_str());
    publish_status(PlannerCore::rejection_status(query, reason));
  }

  void on_odometry(const nav_msgs::Odometry::ConstPtr& msg) {
    const std::string problem = check_odometry(*msg, frame_);
    if (!problem.empty()) {
      warn("odometry", problem);
      return;
    }
    pose_ = to_eigen(msg->pose.pose.position);
  }

  void on_cloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::string problem = check_frame(msg->header.frame_id, frame_, "point cloud");
    std::optional<std::vector<Eigen::Vector3d>> points;
    if (problem.empty()) points = points_from_cloud(*msg, problem);
    if (points) problem = core_.set_map_from_points(*points);
    if (!problem.empty()) {
      warn("map", problem + "; the map is unchanged");
      return;
    }
    publish_map_markers();
    publish_status(
        "{\"status\":\"ok\",\"query\":\"map\",\"source\":"
        "\"octomap_point_cloud_centers\",\"points\":" +
        std::to_string(points->size()) + "}");
  }

  void on_goal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const auto received = std::chrono::steady_clock::now();
    std::string problem = check_pose(*msg, frame_, "goal");
    if (problem.empty() && !pose_) problem = "no odometry yet: the start pose is unknown";
    const QueryOutcome outcome = core_.plan_goal(problem, pose_.value_or(Eigen::Vector3d::Zero()),
                                                 to_eigen(msg->pose.position));
    if (!outcome.ok) {
      ROS_WARN("mavnav planner: goal: %s", outcome.reason.c_str());
      publish_status(outcome.status);
      return;
    }
    const ros::Time stamp = ros::Time::now();
    trajectory_pub_.publish(to_trajectory(outcome.setpoints, frame_, stamp));
    // The node's own time from receiving the goal to handing the trajectory to the transport:
    // what a latency measurement subtracts to isolate ROS's share (ros/bench/latency_bench.cpp).
    const double callback_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - received)
            .count();
    markers_pub_.publish(route_markers(outcome.waypoints, core_.settings().radius_m, frame_, stamp,
                                       outcome.setpoints));
    path_pub_.publish(to_path(outcome.waypoints, frame_, stamp));
    publish_status(PlannerCore::with_number(outcome.status, "callback_ms", callback_ms));
  }

  bool on_plan(nav_msgs::GetPlan::Request& request, nav_msgs::GetPlan::Response& response) {
    std::string problem = check_pose(request.start, frame_, "start");
    if (problem.empty()) problem = check_pose(request.goal, frame_, "goal");
    // GetPlan's tolerance: how far the goal may be relaxed when it is blocked.
    const QueryOutcome outcome =
        core_.plan("plan_service", problem, to_eigen(request.start.pose.position),
                   to_eigen(request.goal.pose.position), request.tolerance);
    response.plan = to_path(outcome.ok ? outcome.waypoints : std::vector<Eigen::Vector3d>{}, frame_,
                            ros::Time::now());
    if (!outcome.ok) ROS_WARN("mavnav planner: ~plan: %s", outcome.reason.c_str());
    publish_status(outcome.status);
    return true;  // an empty plan is the answer "no path" (nav_msgs/GetPlan's convention)
  }

  PlannerCore core_;
  std::string frame_;
  std::optional<Eigen::Vector3d> pose_;
  ros::Publisher path_pub_, markers_pub_, map_markers_pub_, status_pub_, trajectory_pub_;
  ros::Subscriber odometry_sub_, goal_sub_, cloud_sub_;
  ros::ServiceServer plan_srv_;
};

PlannerSettings read_settings(ros::NodeHandle& pnh) {
  PlannerSettings s;
  pnh.param("map", s.map, s.map);
  pnh.param("frame_id", s.frame_id, s.frame_id);
  pnh.param("planner", s.planner, s.planner);
  pnh.param("radius", s.radius_m, s.radius_m);
  pnh.param("unknown", s.unknown, s.unknown);
  pnh.param("budget_ms", s.budget_ms, s.budget_ms);
  pnh.param("vmax", s.vmax_m_s, s.vmax_m_s);
  pnh.param("amax", s.amax_m_s2, s.amax_m_s2);
  pnh.param("vehicle", s.vehicle, s.vehicle);
  pnh.param("rate", s.rate_hz, s.rate_hz);
  pnh.param("resolution", s.resolution_m, s.resolution_m);
  pnh.param("cloud_padding", s.cloud_padding_m, s.cloud_padding_m);
  pnh.param("task", s.task, s.task);
  pnh.param("mission", s.mission, s.mission);
  pnh.param("profile", s.profile, s.profile);
  return s;
}

}  // namespace
}  // namespace mavnav::rosnode

int main(int argc, char** argv) {
  ros::init(argc, argv, "mavnav_planner");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::unique_ptr<mavnav::rosnode::PlannerNode> node;
  try {
    node = std::make_unique<mavnav::rosnode::PlannerNode>(nh, pnh,
                                                          mavnav::rosnode::read_settings(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("mavnav planner: %s", e.what());
    return 2;
  }
  ros::spin();
  return 0;
}
