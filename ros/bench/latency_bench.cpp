// Goal-to-trajectory latency through the topics against the same plans as direct library calls,
// in one run (docs/ros.md, "Benchmark"). Runs beside mavnav_planner_node (default parameters) on
// the bundled power plant, under ros_harness.py:
//   ros/tests/ros_harness.py --node "mavnav_planner_node __name:=planner _map:=MAP" --
//       mavnav_ros_latency_bench MAP [GOALS]
// Queries: seeded random start/goal pairs inside the map that PlannerCore (the node's own code
// path: pipeline::plan_route + sampling) plans ok. For each, paired under the same machine load:
// the direct call's wall time, then odometry (start) and goal over the topics and the wall time
// from publishing the goal to receiving command/trajectory. Prints one JSON document.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <regex>
#include <vector>

#include "adapter/messages.hpp"
#include "core/planner_core.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(at);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

bool spin_until(const std::function<bool()>& done, double timeout_s) {
  const auto start = Clock::now();
  while (!done()) {
    if (ms_since(start) > 1000.0 * timeout_s || !ros::ok()) return false;
    // Blocks until a callback is ready (or 1 ms): a busy spin would take a core from the node.
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.001));
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "mavnav_ros_latency_bench", ros::init_options::AnonymousName);
  if (argc < 2) {
    std::fprintf(stderr, "usage: mavnav_ros_latency_bench MAP [GOALS]\n");
    return 2;
  }
  const int goals = argc > 2 ? std::atoi(argv[2]) : 100;
  ros::NodeHandle nh;
  mavnav::rosnode::PlannerSettings settings;
  settings.map = argv[1];
  mavnav::rosnode::PlannerCore core(settings);

  // Queries the library plans ok, with the direct call's time.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(-14.0, 34.0), y(-34.0, 14.0), z(1.0, 20.0);
  struct Query {
    Eigen::Vector3d start, goal;
    double direct_ms = 0.0;
    double topic_ms = 0.0;
    double convert_ms = 0.0;
    double callback_ms = -1.0;  // the node's own goal → publish time (its ~status)
    std::size_t bytes = 0;
  };
  std::vector<Query> queries;
  int tried = 0;
  while (static_cast<int>(queries.size()) < goals && tried < 50 * goals) {
    ++tried;
    Query q{{x(rng), y(rng), z(rng)}, {x(rng), y(rng), z(rng)}};
    const auto t0 = Clock::now();
    const auto outcome = core.plan("goal", "", q.start, q.goal);
    q.direct_ms = ms_since(t0);
    if (outcome.ok) queries.push_back(q);
  }

  ros::Publisher odometry = nh.advertise<nav_msgs::Odometry>("odometry", 10);
  ros::Publisher goal = nh.advertise<geometry_msgs::PoseStamped>("goal", 10);
  std::size_t received = 0;
  Clock::time_point arrived;
  ros::Subscriber trajectories = nh.subscribe<trajectory_msgs::MultiDOFJointTrajectory>(
      "command/trajectory", 10,
      [&](const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr&) {
        arrived = Clock::now();
        ++received;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  std::size_t statuses = 0;
  double last_callback_ms = -1.0;
  const std::regex callback_field("\"callback_ms\":([-+0-9.eE]+)");
  ros::Subscriber status = nh.subscribe<std_msgs::String>(
      "planner/status", 10,
      [&](const std_msgs::String::ConstPtr& msg) {
        std::smatch m;
        if (std::regex_search(msg->data, m, callback_field)) {
          last_callback_ms = std::stod(m[1].str());
          ++statuses;
        }
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  if (!spin_until(
          [&] {
            return odometry.getNumSubscribers() > 0 && goal.getNumSubscribers() > 0 &&
                   trajectories.getNumPublishers() > 0;
          },
          60.0)) {
    std::fprintf(stderr, "mavnav_ros_latency_bench: the planner node did not connect\n");
    return 1;
  }
  ros::WallDuration(1.0).sleep();  // the node's map markers and first messages settle
  int lost = 0;
  for (auto& q : queries) {
    nav_msgs::Odometry odo;
    odo.header.frame_id = "world";
    odo.pose.pose.position = mavnav::rosnode::to_point(q.start);
    odo.pose.pose.orientation.w = 1.0;
    odometry.publish(odo);
    ros::WallDuration(0.02).sleep();  // the pose must be in before the goal (separate connection)
    ros::spinOnce();
    geometry_msgs::PoseStamped g;
    g.header.frame_id = "world";
    g.pose.position = mavnav::rosnode::to_point(q.goal);
    g.pose.orientation.w = 1.0;
    // The direct call right before the topic round, so that both see the same machine load.
    const auto direct_start = Clock::now();
    const auto outcome = core.plan("goal", "", q.start, q.goal);
    q.direct_ms = ms_since(direct_start);
    // The message's own cost: built from the setpoints, serialized, deserialized (as the node and
    // this subscriber do), without transport.
    const auto convert_start = Clock::now();
    const auto msg = mavnav::rosnode::to_trajectory(outcome.setpoints, "world", ros::Time(0.0));
    const ros::SerializedMessage wire = ros::serialization::serializeMessage(msg);
    trajectory_msgs::MultiDOFJointTrajectory back;
    ros::serialization::IStream in(
        wire.message_start,
        static_cast<std::uint32_t>(wire.num_bytes - (wire.message_start - wire.buf.get())));
    ros::serialization::deserialize(in, back);
    q.convert_ms = ms_since(convert_start);
    q.bytes = wire.num_bytes;
    const std::size_t before = received;
    const std::size_t statuses_before = statuses;
    const auto t0 = Clock::now();
    goal.publish(g);
    if (!spin_until([&] { return received > before; }, 30.0)) {
      ++lost;
      q.topic_ms = -1.0;
      continue;
    }
    q.topic_ms = std::chrono::duration<double, std::milli>(arrived - t0).count();
    if (spin_until([&] { return statuses > statuses_before; }, 30.0)) {
      q.callback_ms = last_callback_ms;
    }
  }
  std::vector<double> direct, topic, overhead, convert, bytes, transport;
  for (const auto& q : queries) {
    if (q.topic_ms < 0) continue;
    convert.push_back(q.convert_ms);
    bytes.push_back(static_cast<double>(q.bytes));
    direct.push_back(q.direct_ms);
    topic.push_back(q.topic_ms);
    overhead.push_back(q.topic_ms - q.direct_ms);
    if (q.callback_ms >= 0.0) transport.push_back(q.topic_ms - q.callback_ms);
  }
  if (topic.empty()) return 1;
  std::printf(
      "{\"goals\": %zu, \"lost\": %d, \"direct_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
      "\"topics_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
      "\"overhead_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
      "\"message_ms\": {\"median\": %.3f, \"p99\": %.3f}, \"message_bytes_median\": %.0f, "
      "\"outside_callback_ms\": {\"median\": %.3f, \"p99\": %.3f, \"count\": %zu}}\n",
      topic.size(), lost, quantile(direct, 0.5), quantile(direct, 0.99), quantile(topic, 0.5),
      quantile(topic, 0.99), quantile(overhead, 0.5), quantile(overhead, 0.99),
      quantile(convert, 0.5), quantile(convert, 0.99), quantile(bytes, 0.5),
      transport.empty() ? -1.0 : quantile(transport, 0.5),
      transport.empty() ? -1.0 : quantile(transport, 0.99), transport.size());
  return lost == 0 ? 0 : 1;
}
