# yaml-language-server: $schema=scene.schema.json
# Supplementary: two strikers beyond the paper's figures (Sec. III): the secondary soliton's
# absence when the strikers do not touch, the initial separation of the two solitons at
# Delta x12 = 0.3 against 0, and unequal striker velocities v01 != v02 in both orders.
# 150 grains, stopped at t = 60 (the leading soliton, c = 2.21, near contact 133, short of the
# free end; the secondary, c = 0.84, near contact 50, past its detachment at ~22 and ~42).
# The gap 3.0: striker 1 has stopped (it hands its momentum to the chain within ~1 time unit)
# long before striker 2 reaches it at t ~ 3, so the two impacts do not interact.
# The unequal-velocity groups also record the energy series every 0.02 (the KE lines at
# f = c / lambda and their beats) and run to t = 67: the steady window of the beats ends when the
# leading soliton (c = 2.12-2.17) reaches contact 139 (pipeline.analysis.spectra.END_MARGIN),
# near t = 65, before it reaches the free end.
extends: paper.yaml
title: "Supplementary: two strikers -- touching, gapped, unequal velocities"
figure:
  caption: >-
    Two strikers on 150 grains. Left: the distance from the second soliton ahead to the first,
    against the second's contact, for Δx12 = 0 and 0.3. Right: peak compression of the tracks for
    Δx12 = 0, 0.3 and 3.0 (no touching: no secondary soliton).
defaults:
  chain: {grains: 150}
  stop: {time: 60}
  record:
    peaks: {contacts: chain, threshold: 1.0e-4}
scenes:
  gaps:
    description: "two strikers at v0 = 1, gap Delta x12 swept over 0, 0.3 and 3.0 (no touching)"
    strikers: {count: 2, gaps: [0.0]}
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.3, 3.0]}
  faster_first:
    description: "two touching strikers, v01 = 1.0 (hits first), v02 = 0.7; energy series"
    strikers: {count: 2, velocity: [1.0, 0.7]}
    stop: {time: 67}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
      energy: {every: 0.02}
  faster_second:
    description: "two touching strikers, v01 = 0.7 (hits first), v02 = 1.0; energy series"
    strikers: {count: 2, velocity: [0.7, 1.0]}
    stop: {time: 67}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
      energy: {every: 0.02}
