# Taut paths against OMPL's asymptotically optimal samplers (issue 25): the maps of real.yaml and
# euroc.yaml (same radii, crops and random-query seeds), the default path (A* + shortcut + taut)
# against Informed RRT* with 1 s and 10 s and BIT* with 10 s. Run a few queries per map:
#   mavnav bench suite bench/taut/vs_ompl.yaml --max-queries 2 -j 2 --data-root ../shared/data
suite: taut-vs-ompl
data_root: ../../../shared/data
unknown: occupied
repetitions: 1
planners:
  - {planner: astar, also_refine: [theta], simplify: taut, label: default}  # pipeline::plan_route's default route
  - {planner: ompl-informedrrtstar, time_ms: 1000, label: informedrrtstar-1s}
  - {planner: ompl-informedrrtstar, time_ms: 10000, label: informedrrtstar-10s}
  - {planner: ompl-bitstar, time_ms: 10000, label: bitstar-10s}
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
  - name: leoc6_waypoints
    file: octomaps/euroc_stage2_leoc6_mavsaver.bt
    radius: 0.05
    optional: true
    queries:
      - waypoints: octomaps/euroc_stage2_task4_waypoints_vicon.txt
  - name: power_plant_2015
    radius: 0.5
    file: octomaps/euroc_power_plant_2015.bt
    optional: true
    queries:
      - task: t4.3
      - random: {count: 20, seed: 2015, min_distance_m: 10}
  - name: power_plant_2014
    radius: 0.5
    file: octomaps/euroc_power_plant_2014.bt
    optional: true
    queries:
      - task: t4.3
      - random: {count: 20, seed: 2014, min_distance_m: 10}
