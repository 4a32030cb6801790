#include "adapter/messages.hpp"

#include <sensor_msgs/PointField.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include <stdexcept>

namespace mavnav::rosnode {
namespace {

constexpr bool kBigEndianHost = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

bool finite(const geometry_msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
bool finite(const geometry_msgs::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finite(const geometry_msgs::Quaternion& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}

visualization_msgs::Marker base_marker(const std::string& ns, int type, const std::string& frame_id,
                                       const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  return m;
}

void set_colour(visualization_msgs::Marker& m, float r, float g, float b, float a) {
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = a;
}

}  // namespace

Eigen::Vector3d to_eigen(const geometry_msgs::Point& p) {
  return {p.x, p.y, p.z};
}
Eigen::Vector3d to_eigen(const geometry_msgs::Vector3& v) {
  return {v.x, v.y, v.z};
}
geometry_msgs::Point to_point(const Eigen::Vector3d& p) {
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}
geometry_msgs::Vector3 to_vector3(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 out;
  out.x = v.x();
  out.y = v.y();
  out.z = v.z();
  return out;
}

geometry_msgs::Quaternion yaw_to_quaternion(double yaw_rad) {
  geometry_msgs::Quaternion q;
  q.w = std::cos(0.5 * yaw_rad);
  q.z = std::sin(0.5 * yaw_rad);
  return q;
}

double quaternion_to_yaw(const geometry_msgs::Quaternion& q) {
  const double norm_sq = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!(norm_sq > 0.0)) return std::nan("");
  // The body x axis rotated into the world, projected onto the horizontal plane.
  const double x = 1.0 - 2.0 * (q.y * q.y + q.z * q.z) / norm_sq;
  const double y = 2.0 * (q.x * q.y + q.w * q.z) / norm_sq;
  return std::atan2(y, x);
}

std::string check_frame(const std::string& message_frame, const std::string& frame_id,
                        const std::string& what) {
  if (message_frame.empty() || message_frame == frame_id) return {};
  return what + " is in frame '" + message_frame + "', expected '" + frame_id + "'";
}

std::string check_pose(const geometry_msgs::PoseStamped& pose, const std::string& frame_id,
                       const std::string& what) {
  if (std::string problem = check_frame(pose.header.frame_id, frame_id, what); !problem.empty()) {
    return problem;
  }
  if (!finite(pose.pose.position)) return what + " position is not finite (NaN or inf)";
  if (!finite(pose.pose.orientation)) return what + " orientation is not finite (NaN or inf)";
  return {};
}

std::string check_odometry(const nav_msgs::Odometry& odometry, const std::string& frame_id) {
  if (std::string problem = check_frame(odometry.header.frame_id, frame_id, "odometry");
      !problem.empty()) {
    return problem;
  }
  if (!finite(odometry.pose.pose.position) || !finite(odometry.pose.pose.orientation)) {
    return "odometry pose is not finite (NaN or inf)";
  }
  if (!finite(odometry.twist.twist.linear) || !finite(odometry.twist.twist.angular)) {
    return "odometry twist is not finite (NaN or inf)";
  }
  return {};
}

std::optional<std::vector<Eigen::Vector3d>> points_from_cloud(const sensor_msgs::PointCloud2& cloud,
                                                              std::string& problem) {
  problem.clear();
  // Offsets and sizes of x, y, z.
  int offset[3] = {-1, -1, -1};
  int size[3] = {0, 0, 0};
  const char* names[3] = {"x", "y", "z"};
  for (const auto& field : cloud.fields) {
    for (int a = 0; a < 3; ++a) {
      if (field.name != names[a]) continue;
      if (field.datatype == sensor_msgs::PointField::FLOAT32) {
        size[a] = 4;
      } else if (field.datatype == sensor_msgs::PointField::FLOAT64) {
        size[a] = 8;
      } else {
        problem = std::string("point cloud field '") + names[a] + "' is not FLOAT32 or FLOAT64";
        return std::nullopt;
      }
      offset[a] = static_cast<int>(field.offset);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (offset[a] < 0) {
      problem = std::string("point cloud has no '") + names[a] + "' field (needs float x, y, z)";
      return std::nullopt;
    }
    if (static_cast<std::uint64_t>(offset[a]) + static_cast<std::uint64_t>(size[a]) >
        cloud.point_step) {
      problem = std::string("point cloud field '") + names[a] + "' lies beyond point_step";
      return std::nullopt;
    }
  }
  if (cloud.is_bigendian != kBigEndianHost) {
    problem = "point cloud byte order differs from this machine's";
    return std::nullopt;
  }
  const std::uint64_t rows = cloud.height;
  const std::uint64_t columns = cloud.width;
  if (rows * columns == 0) {
    problem = "point cloud has no points";
    return std::nullopt;
  }
  if (cloud.row_step < columns * cloud.point_step ||
      cloud.data.size() < (rows - 1) * cloud.row_step + columns * cloud.point_step) {
    problem = "point cloud data is shorter than width, height, point_step and row_step say";
    return std::nullopt;
  }
  const auto read = [&](std::size_t at, int a) {
    const std::uint8_t* p = cloud.data.data() + at + static_cast<std::size_t>(offset[a]);
    if (size[a] == 4) {
      float f = 0.0F;
      std::memcpy(&f, p, sizeof f);
      return static_cast<double>(f);
    }
    double d = 0.0;
    std::memcpy(&d, p, sizeof d);
    return d;
  };
  std::vector<Eigen::Vector3d> points;
  points.reserve(rows * columns);
  for (std::uint64_t r = 0; r < rows; ++r) {
    for (std::uint64_t c = 0; c < columns; ++c) {
      const std::size_t at = r * cloud.row_step + c * cloud.point_step;
      const Eigen::Vector3d p(read(at, 0), read(at, 1), read(at, 2));
      if (!p.allFinite()) {
        std::ostringstream s;
        s << "point cloud point " << (r * columns + c) << " is not finite (NaN or inf)";
        problem = s.str();
        return std::nullopt;
      }
      points.push_back(p);
    }
  }
  return points;
}

sensor_msgs::PointCloud2 cloud_from_points(const std::vector<Eigen::Vector3d>& points,
                                           const std::string& frame_id) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = frame_id;
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    sensor_msgs::PointField f;
    f.name = names[a];
    f.offset = static_cast<std::uint32_t>(4 * a);
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  cloud.is_bigendian = kBigEndianHost;
  cloud.point_step = 12;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(cloud.row_step);
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const auto f = static_cast<float>(points[i][a]);
      std::memcpy(cloud.data.data() + i * 12 + 4 * static_cast<std::size_t>(a), &f, sizeof f);
    }
  }
  return cloud;
}

nav_msgs::Path to_path(const std::vector<Eigen::Vector3d>& waypoints, const std::string& frame_id,
                       const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.frame_id = frame_id;
  path.header.stamp = stamp;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    geometry_msgs::PoseStamped pose;
    pose.header = path.header;
    pose.pose.position = to_point(waypoints[i]);
    // Each pose looks along its outgoing segment (the last one along its incoming one).
    double yaw = 0.0;
    if (waypoints.size() > 1) {
      const std::size_t a = i + 1 < waypoints.size() ? i : i - 1;
      const Eigen::Vector3d d = waypoints[a + 1] - waypoints[a];
      yaw = std::atan2(d.y(), d.x());
    }
    pose.pose.orientation = yaw_to_quaternion(yaw);
    path.poses.push_back(pose);
  }
  return path;
}

std::vector<Eigen::Vector3d> from_path(const nav_msgs::Path& path) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(path.poses.size());
  for (const auto& pose : path.poses) out.push_back(to_eigen(pose.pose.position));
  return out;
}

trajectory_msgs::MultiDOFJointTrajectory to_trajectory(const std::vector<Setpoint>& setpoints,
                                                       const std::string& frame_id,
                                                       const ros::Time& stamp) {
  trajectory_msgs::MultiDOFJointTrajectory out;
  out.header.frame_id = frame_id;
  out.header.stamp = stamp;
  out.joint_names.push_back("base_link");
  out.points.reserve(setpoints.size());
  for (const Setpoint& s : setpoints) {
    trajectory_msgs::MultiDOFJointTrajectoryPoint point;
    geometry_msgs::Transform transform;
    transform.translation = to_vector3(s.position);
    transform.rotation = yaw_to_quaternion(s.yaw_rad);
    geometry_msgs::Twist velocity;
    velocity.linear = to_vector3(s.velocity);
    velocity.angular.z = s.yaw_rate_rad_s;
    geometry_msgs::Twist acceleration;
    acceleration.linear = to_vector3(s.acceleration);
    point.transforms.push_back(transform);
    point.velocities.push_back(velocity);
    point.accelerations.push_back(acceleration);
    point.time_from_start = ros::Duration(s.time_s);
    out.points.push_back(std::move(point));
  }
  return out;
}

std::vector<Setpoint> from_trajectory(const trajectory_msgs::MultiDOFJointTrajectory& trajectory,
                                      std::string& problem) {
  problem.clear();
  std::vector<Setpoint> out;
  if (trajectory.points.empty()) {
    problem = "trajectory has no points";
    return {};
  }
  out.reserve(trajectory.points.size());
  for (std::size_t i = 0; i < trajectory.points.size(); ++i) {
    const auto& point = trajectory.points[i];
    const std::string where = "trajectory point " + std::to_string(i);
    if (point.transforms.empty()) {
      problem = where + " has no transform";
      return {};
    }
    Setpoint p;
    p.time_s = point.time_from_start.toSec();
    p.position = to_eigen(point.transforms[0].translation);
    p.yaw_rad = quaternion_to_yaw(point.transforms[0].rotation);
    if (!point.velocities.empty()) {
      p.velocity = to_eigen(point.velocities[0].linear);
      p.yaw_rate_rad_s = point.velocities[0].angular.z;
    }
    if (!point.accelerations.empty()) p.acceleration = to_eigen(point.accelerations[0].linear);
    if (!p.position.allFinite() || !p.velocity.allFinite() || !p.acceleration.allFinite() ||
        !std::isfinite(p.yaw_rad) || !std::isfinite(p.yaw_rate_rad_s) || !std::isfinite(p.time_s)) {
      problem = where + " is not finite (NaN or inf, or a zero quaternion)";
      return {};
    }
    if (!out.empty() && !(p.time_s > out.back().time_s)) {
      problem = where + ": time_from_start does not increase";
      return {};
    }
    out.push_back(p);
  }
  return out;
}

visualization_msgs::MarkerArray route_markers(const std::vector<Eigen::Vector3d>& waypoints,
                                              double radius_m, const std::string& frame_id,
                                              const ros::Time& stamp,
                                              const std::vector<Setpoint>& trajectory) {
  visualization_msgs::MarkerArray array;
  auto path = base_marker("path", visualization_msgs::Marker::LINE_STRIP, frame_id, stamp);
  auto flown = base_marker("trajectory", visualization_msgs::Marker::LINE_STRIP, frame_id, stamp);
  auto points = base_marker("waypoints", visualization_msgs::Marker::SPHERE_LIST, frame_id, stamp);
  auto tube = base_marker("safety_tube", visualization_msgs::Marker::SPHERE_LIST, frame_id, stamp);
  if (waypoints.size() < 2) {
    for (auto* m : {&path, &points, &tube, &flown}) m->action = visualization_msgs::Marker::DELETE;
  } else {
    flown.scale.x = 0.05;
    set_colour(flown, 0.2F, 0.4F, 1.0F, 1.0F);
    for (const Setpoint& s : trajectory) flown.points.push_back(to_point(s.position));
    if (flown.points.size() < 2) flown.action = visualization_msgs::Marker::DELETE;
    path.scale.x = 0.15;
    set_colour(path, 0.1F, 0.8F, 0.2F, 1.0F);
    points.scale.x = points.scale.y = points.scale.z = 0.25;
    set_colour(points, 1.0F, 0.6F, 0.0F, 1.0F);
    const double diameter = std::max(2.0 * radius_m, 0.02);
    tube.scale.x = tube.scale.y = tube.scale.z = diameter;
    set_colour(tube, 1.0F, 0.85F, 0.1F, 0.25F);
    const double spacing = 0.5 * std::max(radius_m, 0.05);
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      path.points.push_back(to_point(waypoints[i]));
      points.points.push_back(to_point(waypoints[i]));
      if (i + 1 == waypoints.size()) {
        tube.points.push_back(to_point(waypoints[i]));
        break;
      }
      const Eigen::Vector3d d = waypoints[i + 1] - waypoints[i];
      const int pieces = std::clamp(static_cast<int>(std::ceil(d.norm() / spacing)), 1, 10'000);
      for (int k = 0; k < pieces; ++k) {
        tube.points.push_back(to_point(waypoints[i] + d * (static_cast<double>(k) / pieces)));
      }
    }
  }
  array.markers = {path, points, tube, flown};
  return array;
}

visualization_msgs::MarkerArray voxel_markers(const std::vector<Eigen::Vector3d>& centres,
                                              double size_m, const std::string& frame_id,
                                              const ros::Time& stamp) {
  auto cubes = base_marker("occupied", visualization_msgs::Marker::CUBE_LIST, frame_id, stamp);
  cubes.scale.x = cubes.scale.y = cubes.scale.z = size_m;
  set_colour(cubes, 0.55F, 0.55F, 0.6F, 1.0F);
  double z_lo = 0.0;
  double z_hi = 1.0;
  if (!centres.empty()) {
    z_lo = z_hi = centres.front().z();
    for (const auto& c : centres) {
      z_lo = std::min(z_lo, c.z());
      z_hi = std::max(z_hi, c.z());
    }
  }
  const double span = std::max(z_hi - z_lo, 1e-9);
  cubes.points.reserve(centres.size());
  cubes.colors.reserve(centres.size());
  for (const auto& c : centres) {
    cubes.points.push_back(to_point(c));
    // Coloured by height, as octomap's RViz display does, so the structure reads in depth.
    const auto h = static_cast<float>((c.z() - z_lo) / span);
    std_msgs::ColorRGBA colour;
    colour.r = 0.3F + 0.6F * h;
    colour.g = 0.4F + 0.3F * (1.0F - h);
    colour.b = 0.9F - 0.6F * h;
    colour.a = 1.0F;
    cubes.colors.push_back(colour);
  }
  if (centres.empty()) cubes.action = visualization_msgs::Marker::DELETE;
  visualization_msgs::MarkerArray array;
  array.markers.push_back(cubes);
  return array;
}

}  // namespace mavnav::rosnode
