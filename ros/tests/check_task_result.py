#!/usr/bin/python3
"""Checks a mavnav_task_node result against the flight requirements, beside `mavnav fly`.

    check_task_result.py RESULT.json MAVNAV_CLI TASK [--sensor-failure] [--bag FILE.bag]

Requires: no collision, every waypoint held (3 s inside the 0.1 m ball) within its window, the
points class of `mavnav fly --task TASK` (at most half a point below it: which odometry message the
planner holds when a goal arrives depends on delivery order), and with --sensor-failure a failed
pose sensor that the estimator survived. With --bag: the flight's bag (task.launch bag:=) holds the
odometry, goals, trajectories and statuses, one goal per waypoint. Prints the points of the flight
over ROS and of `mavnav fly --task TASK` (the in-process pipeline) side by side.
"""
import json
import os
import subprocess
import sys
import time

BAG_TOPICS = ["/clock", "/odometry", "/ground_truth/odometry", "/goal", "/command/trajectory",
              "/mavnav_planner/path", "/mavnav_planner/status"]


def bag_problems(bag, waypoints):
    # rosbag record closes the bag when the launch shuts it down; give it a moment.
    for _ in range(100):
        if os.path.exists(bag) and not os.path.exists(bag + ".active"):
            break
        time.sleep(0.1)
    if not os.path.exists(bag):
        return [f"no bag {bag}"]
    info = subprocess.run(["rosbag", "info", "--yaml", "--key=topics", bag], capture_output=True,
                          text=True, timeout=120)
    if info.returncode != 0:
        return [f"rosbag info {bag}: {info.stderr.strip()}"]
    counts = {}
    topic = None
    for line in info.stdout.splitlines():  # '- topic: /x' then '  messages: N' (no PyYAML needed)
        line = line.strip().lstrip("- ")
        if line.startswith("topic:"):
            topic = line.split(":", 1)[1].strip()
        elif line.startswith("messages:") and topic:
            counts[topic] = int(line.split(":", 1)[1])
    problems = [f"bag has no {t}" for t in BAG_TOPICS if counts.get(t, 0) == 0]
    if counts.get("/goal", 0) != waypoints:
        problems.append(f"bag has {counts.get('/goal', 0)} goals for {waypoints} waypoints")
    print(f"bag {bag}: " + ", ".join(f"{t} {counts.get(t, 0)}" for t in BAG_TOPICS))
    return problems


def main():
    result_file, cli, task = sys.argv[1:4]
    sensor_failure = "--sensor-failure" in sys.argv[4:]
    with open(result_file) as f:
        ros = json.load(f)
    fly = json.loads(subprocess.run([cli, "fly", "--task", task, "--json"], check=True,
                                    capture_output=True, text=True, timeout=300).stdout)
    problems = []
    if ros["collided"] or ros["collisions"]:
        problems.append(f"collided: {ros['collisions']}")
    if ros["samples"] < 100 * ros["simulated_s"] * 0.99:
        problems.append(f"only {ros['samples']} ground-truth samples over {ros['simulated_s']} s")
    for i, w in enumerate(ros["waypoints"]):
        if w.get("held_after_s") is None:
            problems.append(f"waypoint {i} {w['position']} never held")
    if sensor_failure and not any("failed" in e for e in ros.get("sim_events", [])):
        problems.append(f"no sensor failure reported: {ros.get('sim_events')}")
    if ros["points"]["total"] < fly["points"]["total"] - 0.5:
        problems.append(f"points {ros['points']['total']} over ROS, {fly['points']['total']} "
                        f"with mavnav fly")
    held = [w.get("held_after_s") for w in ros["waypoints"]]
    print(f"{task} over ROS : points {ros['points']}, settled within the cap "
          f"{ros['settled_waypoints']}/{len(ros['waypoints'])}, held after {held} s, "
          f"min clearance {ros['min_clearance_m']}, events {ros.get('sim_events')}")
    print(f"{task} mavnav fly: points {fly['points']}, settled {fly['settled_waypoints']}/"
          f"{len(fly['waypoints'])}, real-time factor {fly['real_time_factor']:.1f}")
    if "--bag" in sys.argv[4:]:
        problems += bag_problems(sys.argv[sys.argv.index("--bag") + 1], len(ros["waypoints"]))
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
