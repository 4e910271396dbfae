# yaml-language-server: $schema=scene.schema.json
# Supplementary: LAMMPS as a second code on the paper's scenes that carry numbers.  Every scene
# runs four times (dim `run`): LAMMPS's velocity Verlet at dt_natural 0.0046 (dt ~ 2.0e-3) and
# at half that step, and the project's default (bm4, dt_natural 0.025) and half of it; the
# reruns at half the step give each code's own step error, from which the agreement tolerance
# is made (figures/peers.py).  The physics of each group is the paper figure's own scene:
#   strikers  Fig. 2: k = 1..5 touching strikers, 300 grains, t = 125, peaks at every contact;
#   gap       Figs. 5 and 7: two strikers at gaps 0, 0.1, 0.2, 0.3 on 300 grains to t = 130;
#   one       Fig. 6: one striker on 100 grains to t = 44, the energy every 0.01.
# Energy tolerance 1e-5: velocity Verlet's bounded energy error at dt = 2e-3 is 3e-6 (1 striker)
# while its C0' is good to ~1e-6; the project's runs here drift < 1e-7.
# Needs LAMMPS (`nox -s peers`, or `pip install -e .[peers]`); without it the figure is skipped.
extends: paper.yaml
title: "LAMMPS beside the engine: the paper's numbers from a second code"
figure:
  every_run: false
  peer: "lammps"
  caption: >-
    The paper's scenes that carry numbers -- the C0' hierarchy of 1 to 5 touching strikers (Fig. 2),
    the two solitons' speeds at gaps 0 to 0.3 (Figs. 5 and 7) and the kinetic-energy oscillation of
    one soliton (Fig. 6) -- run by LAMMPS (velocity Verlet, GRANULAR package) and by this project's
    engine (bm4), analysed by the same code. Left: C0' from both codes. Right: each quantity's
    difference between the codes against its tolerance (from both codes' measured step errors).
defaults:
  tolerance: {energy: 1.0e-5}
scenes:
  strikers:
    description: "k touching strikers at v0 = 1 on 300 grains, peaks at every contact"
    chain: {grains: 300}
    stop: {time: 125}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3, 4, 5]}
      - {dim: run, path: method.dt_natural, values: [0.0046, 0.0023, 0.025, 0.0125]}
      - {dim: run, path: method.integrator, values: [lammps, lammps, bm4, bm4]}
  gap:
    description: "two strikers at v0 = 1 on 300 grains, gap Delta x12 swept"
    chain: {grains: 300}
    strikers: {count: 2, gaps: [0.0]}
    stop: {time: 130}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1, 0.2, 0.3]}
      - {dim: run, path: method.dt_natural, values: [0.0046, 0.0023, 0.025, 0.0125]}
      - {dim: run, path: method.integrator, values: [lammps, lammps, bm4, bm4]}
  one:
    description: "one striker at v0 = 1 on 100 grains; the kinetic-energy oscillation"
    chain: {grains: 100}
    stop: {time: 44.0}
    record:
      peaks: {contacts: chain, threshold: 1.0e-2}
      energy: {every: 0.01}
    sweep:
      - {dim: run, path: method.dt_natural, values: [0.0046, 0.0023, 0.025, 0.0125]}
      - {dim: run, path: method.integrator, values: [lammps, lammps, bm4, bm4]}
