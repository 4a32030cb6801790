// mavnav_sim_node: the task's Firefly in mavnav's simulator, on simulated time. Publishes /clock,
// odometry (the on-board estimate from the task's pose sensors, with their noise and failures),
// ground_truth/odometry, imu, rotor_speeds, collision; tracks command/trajectory or flies to
// command/pose. Parameters and topics: docs/ros.md.
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "adapter/messages.hpp"
#include "core/sim_core.hpp"

namespace mavnav::rosnode {
namespace {

struct SimSettings {
  std::string task = "t4.3";
  std::string mission;
  int seed = 1;
  std::string frame_id = "world";
  double real_time_factor = 0.0;  // 0: as fast as the machine allows
  double publish_rate_hz = 100.0;
  bool lockstep = true;          // hold the clock at each publication until the plan arrives
  double plan_timeout_s = 10.0;  // wall time
  double start_timeout_s = 30.0;
};

nav_msgs::Odometry odometry_msg(const BodySample& s, const std::string& frame, const ros::Time& t) {
  nav_msgs::Odometry msg;
  msg.header.frame_id = frame;
  msg.header.stamp = t;
  msg.child_frame_id = "base_link";
  msg.pose.pose.position = to_point(s.position);
  msg.pose.pose.orientation.w = s.attitude_wxyz[0];
  msg.pose.pose.orientation.x = s.attitude_wxyz[1];
  msg.pose.pose.orientation.y = s.attitude_wxyz[2];
  msg.pose.pose.orientation.z = s.attitude_wxyz[3];
  msg.twist.twist.linear = to_vector3(s.velocity);    // world frame (RotorS: body); docs/ros.md
  msg.twist.twist.angular = to_vector3(s.body_rate);  // body frame
  return msg;
}

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, SimSettings settings)
      : s_(std::move(settings)), core_(s_.task, s_.mission, static_cast<std::uint64_t>(s_.seed)) {
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>("odometry", 100);
    truth_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odometry", 10000);
    imu_pub_ = nh.advertise<sensor_msgs::Imu>("imu", 100);
    rotor_pub_ = nh.advertise<std_msgs::Float64MultiArray>("rotor_speeds", 100);
    collision_pub_ = nh.advertise<geometry_msgs::PointStamped>("collision", 100, true);
    events_pub_ = nh.advertise<std_msgs::String>("sensor_events", 100, true);
    vehicle_pub_ = nh.advertise<visualization_msgs::MarkerArray>("vehicle_markers", 10);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 100);
    hubs_ = core_.rotor_hubs_body();
    trajectory_sub_ = nh.subscribe("command/trajectory", 10, &SimNode::on_trajectory, this,
                                   ros::TransportHints().tcpNoDelay());
    pose_sub_ = nh.subscribe("command/pose", 10, &SimNode::on_pose, this,
                             ros::TransportHints().tcpNoDelay());
  }

  void run() {
    publish_state();
    // Start once a judge listens and a planner can command (bounded).
    const auto t0 = std::chrono::steady_clock::now();
    while (ros::ok() &&
           (truth_pub_.getNumSubscribers() == 0 || trajectory_sub_.getNumPublishers() == 0)) {
      if (wall_since(t0) > s_.start_timeout_s) {
        ROS_WARN("mavnav sim: starting without %s after %.0f s",
                 truth_pub_.getNumSubscribers() == 0 ? "a ground_truth subscriber"
                                                     : "a command/trajectory publisher",
                 s_.start_timeout_s);
        break;
      }
      publish_state();
      ros::spinOnce();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const TaskPlan& plan = core_.plan();
    const long steps_per_publish =
        std::max(1L, std::lround(1.0 / (s_.publish_rate_hz * core_.dt())));
    const auto wall_start = std::chrono::steady_clock::now();
    double paused_wall_s = 0.0;
    std::size_t next = 0;
    ROS_INFO("mavnav sim: %s, %zu waypoints, %.0f s of simulated time", plan.name.c_str(),
             plan.waypoints.size(), plan.end_s);
    while (ros::ok() && core_.time_s() < plan.end_s - 1e-9) {
      if (s_.lockstep && next < plan.waypoints.size() &&
          core_.time_s() >= plan.waypoints[next].publish_s - 1e-9) {
        const auto pause = std::chrono::steady_clock::now();
        waiting_for_ = plan.waypoints[next].publish_s;
        while (ros::ok() && waiting_for_ >= 0.0 && wall_since(pause) < s_.plan_timeout_s) {
          publish_clock();
          ros::spinOnce();
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
        if (waiting_for_ >= 0.0) {
          ROS_WARN("mavnav sim: no trajectory for waypoint %zu within %.1f s; flying on", next,
                   s_.plan_timeout_s);
        }
        waiting_for_ = -1.0;
        paused_wall_s += wall_since(pause);
        ++next;
      }
      for (long k = 0; k < steps_per_publish; ++k) {
        core_.step();
        if (core_.contact_began()) {
          geometry_msgs::PointStamped c;
          c.header.frame_id = s_.frame_id;
          c.header.stamp = ros::Time(core_.time_s());
          c.point = to_point(core_.truth().position);
          collision_pub_.publish(c);
          ROS_WARN("mavnav sim: collision at t = %.3f s (clearance %.3f m)", core_.time_s(),
                   core_.clearance());
        }
      }
      publish_state();
      for (const std::string& e : core_.take_sensor_events()) {
        std_msgs::String msg;
        msg.data = e;
        events_pub_.publish(msg);
        ROS_INFO("mavnav sim: %s", e.c_str());
      }
      ros::spinOnce();
      if (s_.real_time_factor > 0.0) {
        const double due = core_.time_s() / s_.real_time_factor + paused_wall_s;
        const double ahead = due - wall_since(wall_start);
        if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
      }
    }
    const double wall = wall_since(wall_start);
    ROS_INFO(
        "mavnav sim: %.1f s simulated in %.2f s wall (real-time factor %.1f; %.2f s paused "
        "for plans)",
        core_.time_s(), wall, core_.time_s() / std::max(wall, 1e-9), paused_wall_s);
    std::printf(
        "{\"simulated_s\": %.3f, \"wall_s\": %.3f, \"real_time_factor\": %.2f, "
        "\"paused_for_plans_s\": %.3f}\n",
        core_.time_s(), wall, core_.time_s() / std::max(wall, 1e-9), paused_wall_s);
    std::fflush(stdout);
    while (ros::ok()) {  // hold the final clock until shut down
      publish_clock();
      ros::spinOnce();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  static double wall_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

  void publish_clock() {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(core_.time_s());
    clock_pub_.publish(clock);
  }

  void publish_state() {
    publish_clock();
    const ros::Time now(core_.time_s());
    odometry_pub_.publish(odometry_msg(core_.estimate(), s_.frame_id, now));
    truth_pub_.publish(odometry_msg(core_.truth(), s_.frame_id, now));
    sensor_msgs::Imu imu;
    imu.header.frame_id = "base_link";
    imu.header.stamp = now;
    const BodySample est = core_.estimate();
    imu.orientation.w = est.attitude_wxyz[0];
    imu.orientation.x = est.attitude_wxyz[1];
    imu.orientation.y = est.attitude_wxyz[2];
    imu.orientation.z = est.attitude_wxyz[3];
    imu.angular_velocity = to_vector3(core_.imu_gyro());
    imu.linear_acceleration = to_vector3(core_.imu_accel());
    imu_pub_.publish(imu);
    std_msgs::Float64MultiArray rotors;
    for (const double w : core_.rotor_speeds()) rotors.data.push_back(w);
    rotor_pub_.publish(rotors);
    if (publications_++ % kVehicleMarkerDivider == 0) {
      if (vehicle_pub_.getNumSubscribers() > 0) {
        vehicle_pub_.publish(vehicle_markers(core_.truth(), now));
      }
      if (tf_pub_.getNumSubscribers() > 0) tf_pub_.publish(transform(core_.truth(), now));
    }
  }

  // world → base_link from the ground truth (tf2_msgs on /tf, no tf2 library needed), so RViz
  // can place the odometry display and the vehicle's frame.
  tf2_msgs::TFMessage transform(const BodySample& truth, const ros::Time& now) const {
    geometry_msgs::TransformStamped t;
    t.header.frame_id = s_.frame_id;
    t.header.stamp = now;
    t.child_frame_id = "base_link";
    t.transform.translation = to_vector3(truth.position);
    t.transform.rotation.w = truth.attitude_wxyz[0];
    t.transform.rotation.x = truth.attitude_wxyz[1];
    t.transform.rotation.y = truth.attitude_wxyz[2];
    t.transform.rotation.z = truth.attitude_wxyz[3];
    tf2_msgs::TFMessage msg;
    msg.transforms.push_back(t);
    return msg;
  }

  // The true vehicle for RViz, in the world frame (no TF tree needed): the arms as lines, a disc
  // per rotor, and the collision sphere the judge uses, translucent.
  visualization_msgs::MarkerArray vehicle_markers(const BodySample& truth, const ros::Time& now) {
    const Eigen::Quaterniond q(truth.attitude_wxyz[0], truth.attitude_wxyz[1],
                               truth.attitude_wxyz[2], truth.attitude_wxyz[3]);
    visualization_msgs::MarkerArray out;
    visualization_msgs::Marker base;
    base.header.frame_id = s_.frame_id;
    base.header.stamp = now;
    base.ns = "vehicle";
    base.action = visualization_msgs::Marker::ADD;
    base.pose.orientation.w = q.w();
    base.pose.orientation.x = q.x();
    base.pose.orientation.y = q.y();
    base.pose.orientation.z = q.z();
    base.color.a = 1.0F;
    visualization_msgs::Marker arms = base;
    arms.id = 0;
    arms.type = visualization_msgs::Marker::LINE_LIST;
    arms.pose.position = to_point(truth.position);
    arms.scale.x = 0.02;
    arms.color.r = 0.9F;
    arms.color.g = 0.9F;
    arms.color.b = 0.9F;
    for (const Eigen::Vector3d& hub : hubs_) {
      arms.points.push_back(to_point(Eigen::Vector3d::Zero()));
      arms.points.push_back(to_point(hub));
    }
    out.markers.push_back(arms);
    for (std::size_t i = 0; i < hubs_.size(); ++i) {
      visualization_msgs::Marker rotor = base;
      rotor.id = static_cast<int>(i) + 1;
      rotor.type = visualization_msgs::Marker::CYLINDER;
      rotor.pose.position = to_point(truth.position + q * hubs_[i]);
      rotor.scale.x = rotor.scale.y = 0.2;
      rotor.scale.z = 0.01;
      rotor.color.r = i < 2 ? 1.0F : 0.2F;  // the two front rotors red: which way it faces
      rotor.color.g = 0.2F;
      rotor.color.b = i < 2 ? 0.2F : 1.0F;
      out.markers.push_back(rotor);
    }
    visualization_msgs::Marker sphere = base;
    sphere.id = static_cast<int>(hubs_.size()) + 1;
    sphere.type = visualization_msgs::Marker::SPHERE;
    sphere.pose.position = to_point(truth.position);
    sphere.scale.x = sphere.scale.y = sphere.scale.z = 2.0 * core_.collision_radius_m();
    sphere.color.r = 0.3F;
    sphere.color.g = 1.0F;
    sphere.color.b = 0.3F;
    sphere.color.a = 0.25F;
    out.markers.push_back(sphere);
    return out;
  }

  static constexpr long kVehicleMarkerDivider = 5;  // markers and /tf: 20 Hz at the default rate
  void on_trajectory(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& msg) {
    std::string problem = check_frame(msg->header.frame_id, s_.frame_id, "command/trajectory");
    std::vector<Setpoint> setpoints;
    if (problem.empty()) setpoints = from_trajectory(*msg, problem);
    if (!problem.empty()) {
      ROS_WARN("mavnav sim: command/trajectory ignored: %s", problem.c_str());
      return;
    }
    const double start = msg->header.stamp.toSec();
    core_.track(std::move(setpoints), start);
    if (waiting_for_ >= 0.0 && start >= waiting_for_ - 1e-6) waiting_for_ = -1.0;
  }

  void on_pose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const std::string problem = check_pose(*msg, s_.frame_id, "command/pose");
    if (!problem.empty()) {
      ROS_WARN("mavnav sim: command/pose ignored: %s", problem.c_str());
      return;
    }
    core_.go_to(to_eigen(msg->pose.position), quaternion_to_yaw(msg->pose.orientation));
  }

  SimSettings s_;
  SimCore core_;
  double waiting_for_ = -1.0;  // publication time whose trajectory the clock waits for
  ros::Publisher clock_pub_, odometry_pub_, truth_pub_, imu_pub_, rotor_pub_, collision_pub_,
      events_pub_, vehicle_pub_, tf_pub_;
  std::vector<Eigen::Vector3d> hubs_;
  long publications_ = 0;
  ros::Subscriber trajectory_sub_, pose_sub_;
};

}  // namespace
}  // namespace mavnav::rosnode

int main(int argc, char** argv) {
  ros::init(argc, argv, "mavnav_sim");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  mavnav::rosnode::SimSettings s;
  pnh.param("task", s.task, s.task);
  pnh.param("mission", s.mission, s.mission);
  pnh.param("seed", s.seed, s.seed);
  pnh.param("frame_id", s.frame_id, s.frame_id);
  pnh.param("real_time_factor", s.real_time_factor, s.real_time_factor);
  pnh.param("publish_rate", s.publish_rate_hz, s.publish_rate_hz);
  pnh.param("lockstep", s.lockstep, s.lockstep);
  pnh.param("plan_timeout", s.plan_timeout_s, s.plan_timeout_s);
  pnh.param("start_timeout", s.start_timeout_s, s.start_timeout_s);
  if (!(s.publish_rate_hz > 0.0) || !(s.real_time_factor >= 0.0) || s.seed < 0) {
    ROS_FATAL("mavnav sim: ~publish_rate must be > 0, ~real_time_factor >= 0, ~seed >= 0");
    return 2;
  }
  std::unique_ptr<mavnav::rosnode::SimNode> node;
  try {
    node = std::make_unique<mavnav::rosnode::SimNode>(nh, s);
  } catch (const std::exception& e) {
    ROS_FATAL("mavnav sim: %s", e.what());
    return 2;
  }
  node->run();
  return 0;
}
