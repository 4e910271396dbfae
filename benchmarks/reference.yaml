# The benchmarks' reference scene (benchmarks/bench_startup.py, the same scene as
# benchmarks/bench_lammps.py): 1 striker + 200 grains, P = 10, v0 = 1, n = 3/2, to t = 100, peaks
# at every contact; velocity Verlet at dt = 1e-3, LAMMPS's method and step.
extends: ../figures/paper.yaml
title: "Reference scene of the benchmarks"
scenes:
  reference:
    description: "one striker on 200 grains to t = 100, peaks at every contact, velocity Verlet dt = 1e-3"
    method: {integrator: verlet, dt: 1.0e-3}
    stop: {time: 100.0}
    tolerance: {energy: 1.0}
    record:
      peaks: {contacts: chain}
