# ETH ASL forest benchmark (forest_gen): the small forest 0 with its 100 published start/goal pairs
# (asl_forest_start_and_end.csv, map_id 0), and the big forest with 20 random pairs; r = 0.3 m.
suite: forest
data_root: ../../../shared/data
radius: 0.3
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
  - name: asl_forest0
    file: octomaps/asl_forest0.bt
    optional: true
    queries:
      - forest_csv: {file: octomaps/asl_forest_start_and_end.csv, map_id: 0}
  - name: asl_forest_big0
    file: octomaps/asl_forest_big0.bt
    optional: true
    queries:
      - random: {count: 20, seed: 50, min_distance_m: 20}
