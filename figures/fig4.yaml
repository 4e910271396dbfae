# yaml-language-server: $schema=scene.schema.json
# Fig. 4 of the paper: the secondary soliton behind two strikers, (a, b) touching and (c, d)
# with Delta x12 = 0.3.  100 grains (the paper's chain length for Fig. 4 is not stated; the
# secondary wave of the gapped case detaches only near contact 40, so 50 grains are too few).
# bm4 at the default step (~0.02 s per run).  Checked against the paper's gear4 at dt = 1e-4
# (0.5 s per run): generation contacts 8.4067 / 16.3133 with both, detachment 22.824 vs 22.823
# (Delta x12 = 0) and 42.033 vs 42.030 (0.3), trough ratios within 6e-4 -- the integrator
# does not matter for this figure.
# Peaks for the tracks; the compression field for the pictures and for the detachment trough.
extends: paper.yaml
title: "Fig. 4: the secondary soliton, Δx12 = 0 and 0.3"
figure:
  paper: 4
  caption: >-
    FIG. 4. (a) The propagation of two compression waves after two spheres collide with the chain
    with initial gap $\Delta x_{12}(t=0)=0$. (b) Magnified picture of (a). (c) Except for $\Delta
    x_{12}(t=0)=0.3$, the other conditions are the same as (a). (d) Magnified picture of (c).
scenes:
  two_strikers:
    description: "two strikers at v0 = 1 on 100 grains, gap swept over 0 and 0.3"
    chain: {grains: 100}
    strikers: {count: 2, gaps: [0.0]}
    stop: {time: 60}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
      fields: [{quantity: compression, at: {first: 0, last: 99}, every: 0.05, window: [0, 60]}]
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.3]}
