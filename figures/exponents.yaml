# yaml-language-server: $schema=scene.schema.json
# Supplementary figure: the power laws of the solitary-wave speed (paper Eq. 5 and 7).
#
#   c = C0'(n) (P/m)^(1/(n+1)) v0^((n-1)/(n+1))      (Hertz, n = 3/2: c ~ (P/m)^(2/5) v0^(1/5))
#
# One striker, a short chain.  The speed c of the leading soliton is fitted to the arrival
# times of the first compression maximum at contacts 15..30 (after the boundary transient of
# ~10 grains); the analysis (figures/exponents/analysis.py) fits every recorded contact, so the window
# is set here, by `record.peaks.contacts`, and nowhere else.
#
# The v0 sweeps run 8 points over 7 decades for Hertz and 4 over 6 decades for n = 2, 5/2, 3
# (every run of a sweep is the same dimensionless run, see below: more points add nothing but
# rounding).  Every main sweep uses the project's method (bm4 at the default step of paper.yaml).  A step that is a fixed
# fraction of the natural time A/v0 makes all members of a sweep the SAME dimensionless run, so
# the fitted exponents agree with the laws to rounding; the `*_halved` groups measure the speed
# error of that step (same runs, half the step), from which the check's tolerance is derived.
# `paper_setting` repeats the n = 3/2 v0 sweep with the paper's own method (gear4, absolute
# dt = 1e-4): there the step is NOT a fixed fraction of A/v0, the scaling symmetry is broken by
# the method and the fitted exponent carries the genuine numerical error; `paper_setting_halved`
# measures that error where it is largest (the fastest impact, where dt is the largest fraction
# of A/v0).
extends: paper.yaml
title: "Supplementary: the speed exponents"
figure:
  caption: >-
    Not a figure of the paper: the power laws of Eq. (5), c = C0'(n) (P/m)^(1/(n+1))
    v0^((n-1)/(n+1)), which the paper states it found ("the generated solitary wave has the same
    power exponents with respect to the impact velocity and the material constant as the continuum
    theory predicted"): the speed of the leading soliton against v0, P and m.
defaults:
  chain: {grains: 35}
  stop: {front_contact: 30, time: 1.0e9}
  record:
    peaks: {contacts: {first: 15, last: 30}, threshold: 1.0e-2}
scenes:
  velocity:
    description: "impact-velocity sweep over 7 decades, Hertz n = 3/2 (bm4, the default step)"
    sweep:
      - {dim: n, path: law.n, values: [1.5]}
      - {dim: v0, path: strikers.velocity, logspace: [-6, 1, 8]}
  velocity_other_n:
    description: "impact-velocity sweep over 6 decades for n = 2, 5/2, 3 (bm4, the default step)"
    sweep:
      - {dim: n, path: law.n, values: [2.0, 2.5, 3.0]}
      - {dim: v0, path: strikers.velocity, logspace: [-6, 0, 4]}
  velocity_halved:
    description: "the v0 = 1 runs of `velocity` at half the step: speed error of the step, per n"
    method: {dt_natural: 0.0125}
    sweep:
      - {dim: n, path: law.n, values: [1.5, 2.0, 2.5, 3.0]}
      - {dim: v0, path: strikers.velocity, values: [1.0]}
  stiffness:
    description: "force-constant sweep over 6 decades, n = 3/2, v0 = 1 (bm4, the default step)"
    sweep:
      - {dim: P, path: law.P, logspace: [-2, 4, 7]}
  mass:
    description: "grain (and striker) mass sweep over 4 decades, n = 3/2, P = 10, v0 = 1"
    sweep:
      - {dim: mass, path: chain.mass, logspace: [-2, 2, 5]}
      - {dim: mass, path: strikers.mass, logspace: [-2, 2, 5]}
  paper_setting:
    description: "v0 sweep over 4 decades, n = 3/2, with the paper's method: gear4 at dt = 1e-4"
    method: {integrator: gear4, dt: 1.0e-4}
    sweep:
      - {dim: v0, path: strikers.velocity, logspace: [-2, 2, 5]}
  paper_setting_halved:
    description: "the fastest paper_setting run at dt = 5e-5: speed error of the paper's step"
    method: {integrator: gear4, dt: 5.0e-5}
    sweep:
      - {dim: v0, path: strikers.velocity, values: [100.0]}
  # Two touching strikers: the exponents of BOTH solitons (21, the first generated, and 22), the
  # paper's "These two solitons have the same power dependence on the impact velocity and the
  # material constants as in the case of one colliding sphere".  100 grains; both primaries'
  # speeds are fitted to their arrival times at contacts 40..80 (22 has settled by contact ~22,
  # 21 by ~13), the run stops when the front reaches contact 80 (22 is then near contact 67).
  # The soliton tracks link peaks at most 3 time units apart (pipeline.analysis.solitons.
  # TrackParams.max_step), so soliton 22 (c = 1.94 v0^(1/5) (P/10)^(2/5)) is tracked only above
  # ~0.33 diameters per time unit: the sweeps start at v0 = 1e-3 and P = 1, not lower.
  two_velocity:
    description: "two touching strikers, v0 sweep over 5 decades (bm4, the default step)"
    chain: {grains: 100}
    strikers: {count: 2}
    stop: {front_contact: 80, time: 1.0e9}
    record:
      peaks: {contacts: {first: 40, last: 80}, threshold: 1.0e-2}
    sweep:
      - {dim: v0, path: strikers.velocity, logspace: [-3, 2, 6]}
  two_velocity_halved:
    description: "the v0 = 1 run of `two_velocity` at half the step: speed error of the step"
    chain: {grains: 100}
    strikers: {count: 2}
    stop: {front_contact: 80, time: 1.0e9}
    record:
      peaks: {contacts: {first: 40, last: 80}, threshold: 1.0e-2}
    method: {dt_natural: 0.0125}
    sweep:
      - {dim: v0, path: strikers.velocity, values: [1.0]}
  two_stiffness:
    description: "two touching strikers, force-constant sweep over 4 decades, v0 = 1"
    chain: {grains: 100}
    strikers: {count: 2}
    stop: {front_contact: 80, time: 1.0e9}
    record:
      peaks: {contacts: {first: 40, last: 80}, threshold: 1.0e-2}
    sweep:
      - {dim: P, path: law.P, logspace: [0, 4, 5]}
  two_paper_setting:
    description: "two touching strikers, v0 sweep over 4 decades with the paper's method (gear4, dt = 1e-4)"
    chain: {grains: 100}
    strikers: {count: 2}
    stop: {front_contact: 80, time: 1.0e9}
    record:
      peaks: {contacts: {first: 40, last: 80}, threshold: 1.0e-2}
    method: {integrator: gear4, dt: 1.0e-4}
    sweep:
      - {dim: v0, path: strikers.velocity, logspace: [-2, 2, 5]}
  two_paper_setting_halved:
    description: "the fastest two_paper_setting run at dt = 5e-5: speed error of the paper's step"
    chain: {grains: 100}
    strikers: {count: 2}
    stop: {front_contact: 80, time: 1.0e9}
    record:
      peaks: {contacts: {first: 40, last: 80}, threshold: 1.0e-2}
    method: {integrator: gear4, dt: 5.0e-5}
    sweep:
      - {dim: v0, path: strikers.velocity, values: [100.0]}
