# Issue 23: harmonic against astar and theta on maps of the bundled suites (same maps, radii and
# query generators as synthetic.yaml, euroc.yaml, movingai3d.yaml, forest.yaml and real.yaml),
# meant for `--max-queries N`: a first harmonic solve costs seconds where astar takes
# milliseconds (docs/benchmarks.md, "Harmonic potential fields"). Not part of the default runs.
suite: harmonic
data_root: ../../../shared/data   # relative to this file; --data-root overrides
radius: 0.5
unknown: occupied
repetitions: 1
planners:
  - astar
  - theta
  - {planner: harmonic, time_ms: 15000}
maps:
  - name: synthetic_powerplant
    generate: {kind: powerplant, seed: 1}
    queries:
      - random: {count: 20, seed: 11, min_distance_m: 10}
  - name: synthetic_forest
    generate: {kind: forest, seed: 2}
    queries:
      - random: {count: 20, seed: 12, min_distance_m: 10}
  - name: synthetic_city
    generate: {kind: city, seed: 3}
    queries:
      - random: {count: 20, seed: 13, min_distance_m: 10}
  - name: synthetic_indoor
    generate: {kind: indoor, seed: 4}
    radius: 0.3
    queries:
      - random: {count: 20, seed: 14, min_distance_m: 10}
  - name: power_plant_2015
    file: octomaps/euroc_power_plant_2015.bt
    optional: true
    queries:
      - task: t4.3
      - random: {count: 20, seed: 2015, min_distance_m: 10}
  - name: movingai_Simple
    file: movingai3d/Simple.3dmap
    radius: 0
    optional: true
    queries:
      - scen: {file: movingai3d/Simple.3dmap.3dscen, count: 50}
  - name: movingai_Complex
    file: movingai3d/Complex.3dmap
    radius: 0
    optional: true
    queries:
      - scen: {file: movingai3d/Complex.3dmap.3dscen, count: 50}
  - name: asl_forest0
    file: octomaps/asl_forest0.bt
    radius: 0.3
    optional: true
    queries:
      - forest_csv: {file: octomaps/asl_forest_start_and_end.csv, map_id: 0}
  - name: fr_079_corridor
    file: octomaps/fr_079_corridor.bt
    radius: 0.3
    optional: true
    queries:
      - random: {count: 20, seed: 79, min_distance_m: 8}
  - name: upo_catec
    file: octomaps/upo_catec.bt
    optional: true
    queries:
      - random: {count: 20, seed: 2021, min_distance_m: 8}
