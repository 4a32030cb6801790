# Moving AI 3D (Warframe) maps at r = 0: 50 scenarios per map, evenly spaced over each .3dscen
# file. The grid planners (astar, jps) must reach the published optimum (see bench scen).
suite: movingai3d
data_root: ../../../shared/data
radius: 0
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
  - name: Simple
    file: movingai3d/Simple.3dmap
    optional: true
    queries:
      - scen: {file: movingai3d/Simple.3dmap.3dscen, count: 50}
  - name: Complex
    file: movingai3d/Complex.3dmap
    optional: true
    queries:
      - scen: {file: movingai3d/Complex.3dmap.3dscen, count: 50}
  - name: DA1
    file: movingai3d/DA1.3dmap
    optional: true
    queries:
      - scen: {file: movingai3d/DA1.3dmap.3dscen, count: 50}
  - name: BC1
    file: movingai3d/BC1.3dmap
    optional: true
    queries:
      - scen: {file: movingai3d/BC1.3dmap.3dscen, count: 50}
