# EuRoC 2014/15 Challenge 3 power plant, both published octomaps, r = 0.5 m: 20 random connected
# pairs >= 10 m apart per map and the four legs of task T4.3 (from the take-off height).
suite: euroc
data_root: ../../../shared/data   # relative to this file; --data-root overrides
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
  - name: power_plant_2015
    file: octomaps/euroc_power_plant_2015.bt
    optional: true
    queries:
      - task: t4.3
      - random: {count: 20, seed: 2015, min_distance_m: 10}
  - name: power_plant_2014
    file: octomaps/euroc_power_plant_2014.bt
    optional: true
    queries:
      - task: t4.3
      - random: {count: 20, seed: 2014, min_distance_m: 10}
