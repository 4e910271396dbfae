# yaml-language-server: $schema=scene.schema.json
# The paper's parameters, written once (PRE 67, 066607, Sec. II): P = 10, m = 1, 2R = 1,
# Hertz contacts (n = 3/2), strikers of the grains' mass hitting at v0 = 1.
# Every figure file says `extends: paper.yaml`.
#
# The method: the paper used the 4th-order Gear predictor-corrector at dt = 1e-4.  Our default is
# Blanes-Moan's 4th-order symplectic RKN at a step of 0.025 natural time units (A/v0), chosen by
# the work-precision study (figures/work_precision.yaml) as the cheapest setting that meets
# every paper check's tolerance on every figure's runs (at 0.032 the Fig. 5 run at gap 1.4
# drifts by 1.3e-6, over the 1e-6 energy tolerance); the paper's own setting is
# `{integrator: gear4, dt: 1.0e-4}`.
title: "Paper defaults"
defaults:
  chain: {grains: 200, mass: 1.0, diameter: 1.0}
  strikers: {count: 1, mass: 1.0, velocity: 1.0}
  law: {P: 10.0, n: 1.5}
  method: {integrator: bm4, dt_natural: 0.025}
  tolerance: {energy: 1.0e-6}
scenes: {}
