# Maps built from real sensor data (../shared/data/octomaps, see its SOURCE.md): Freiburg 078,
# 079 and campus, Oxford New College, the UPO CATEC hall and theatre, the EuRoC Stage II room
# LeoC6 (and its Stage II task-4 waypoint legs). 20 random connected pairs per map; r per map
# (0.3 m indoors at 5-10 cm voxels, 0.5 m in large halls and outdoors). The two large outdoor
# maps and the theatre are cropped to keep a dense grid (and one search workspace per thread)
# in a few GB.
suite: real
data_root: ../../../shared/data
unknown: occupied
repetitions: 1
planners:
  - astar
  - {planner: astar, simplify: shortcut}
  - {planner: astar, also_refine: [theta], simplify: taut, label: default}  # pipeline::plan_route's default route
  - jps
  - theta
  - classic
  # The OMPL samplers (issue 7, part 1): left out with a note where this build lacks them.
  - {planner: ompl-rrtconnect, time_ms: 1000, optional: true}
  - {planner: ompl-rrtstar, time_ms: 1000, optional: true}
  - {planner: ompl-informedrrtstar, time_ms: 1000, optional: true}
  - {planner: ompl-bitstar, time_ms: 1000, optional: true}
maps:
  - name: fr_078_tidyup
    file: octomaps/fr_078_tidyup.bt
    radius: 0.3
    optional: true
    queries:
      - random: {count: 20, seed: 78, min_distance_m: 4}
  - name: fr_079_corridor
    file: octomaps/fr_079_corridor.bt
    radius: 0.3
    optional: true
    queries:
      - random: {count: 20, seed: 79, min_distance_m: 8}
  - name: fr_campus
    file: octomaps/fr_campus.bt
    crop: [-40, -100, -8.2, 80, 20, 19.6]
    radius: 0.5
    optional: true
    queries:
      - random: {count: 20, seed: 80, min_distance_m: 20}
  - name: new_college
    file: octomaps/new_college.bt
    crop: [0, 0, 7.8, 100, 100, 40.8]
    radius: 0.5
    optional: true
    queries:
      - random: {count: 20, seed: 2009, min_distance_m: 20}
  - name: upo_catec
    file: octomaps/upo_catec.bt
    radius: 0.5
    optional: true
    queries:
      - random: {count: 20, seed: 2021, min_distance_m: 8}
  - name: upo_teatro
    file: octomaps/upo_teatro.bt
    crop: [-11.3, -16.1, -0.75, 14, 18, 5]
    radius: 0.5
    optional: true
    queries:
      - random: {count: 20, seed: 2023, min_distance_m: 8}
  - name: leoc6
    file: octomaps/euroc_stage2_leoc6_mavsaver.bt
    radius: 0.3
    optional: true
    queries:
      - random: {count: 20, seed: 6, min_distance_m: 3}
  # The real Stage II task-4 waypoints lie 0.08-0.21 m from the occupied cells of this map, so at
  # r = 0.3 m six of their 14 legs are invalid queries; the legs are run at r = 0.05 m instead.
  - name: leoc6_waypoints
    file: octomaps/euroc_stage2_leoc6_mavsaver.bt
    radius: 0.05
    optional: true
    queries:
      - waypoints: octomaps/euroc_stage2_task4_waypoints_vicon.txt
