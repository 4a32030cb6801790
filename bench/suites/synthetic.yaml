# Generated maps (the same as `mavnav gen KIND --seed N`, 0.25 m voxels): no files needed.
# 20 random connected pairs per map >= 10 m apart; r = 0.5 m (0.3 m indoors).
suite: synthetic
radius: 0.5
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
  - name: powerplant
    generate: {kind: powerplant, seed: 1}
    queries:
      - random: {count: 20, seed: 11, min_distance_m: 10}
  - name: forest
    generate: {kind: forest, seed: 2}
    queries:
      - random: {count: 20, seed: 12, min_distance_m: 10}
  - name: city
    generate: {kind: city, seed: 3}
    queries:
      - random: {count: 20, seed: 13, min_distance_m: 10}
  - name: indoor
    generate: {kind: indoor, seed: 4}
    radius: 0.3
    queries:
      - random: {count: 20, seed: 14, min_distance_m: 10}
