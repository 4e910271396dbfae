# yaml-language-server: $schema=scene.schema.json
# Fig. 1 of the paper: two touching spheres (v01 = v02 = 1, Delta x12 = 0) hit a chain of 50
# spheres; compression against time and contact (contacts 0..48 shown, as in the paper).
# The paper's own method (4th-order Gear predictor-corrector, dt = 1e-4) is cheap here
# (50 grains, t = 30: ~0.2 s), so this figure is a faithful replication of its numerics.
extends: paper.yaml
title: "Fig. 1: compression waves of two colliding spheres"
figure:
  paper: 1
  caption: >-
    FIG. 1. Compression wave propagation as a function of time. The contact index starts from 0 to
    48, with 50 spheres. See the text for the simulation parameters.
scenes:
  two_strikers:
    description: "two touching strikers at v0 = 1 on 50 grains; paper's gear4 at dt = 1e-4"
    chain: {grains: 50}
    strikers: {count: 2, gaps: [0.0]}
    method: {integrator: gear4, dt: 1.0e-4}
    stop: {time: 30}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
      fields: [{quantity: compression, at: {first: 0, last: 48}, every: 0.05, window: [0, 30]}]
