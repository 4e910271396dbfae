# yaml-language-server: $schema=scene.schema.json
# Fig. 7 of the paper: beats of the kinetic energy when two solitons propagate (two strikers,
# v01 = v02 = 1) for initial gaps Delta x12 = 0, 0.1, 0.2, 0.3 (panels a-d).
#
# Method: the project default (Blanes-Moan bm4 at the default step of paper.yaml), not the paper's Gear at 1e-4:
# four runs of 200 grains would cost ~5 s with Gear for the same numbers (the soliton speeds of
# the two methods' speeds agree to ~1e-8 at Delta x12 = 0, measured when this file was written).  200 grains (the paper's
# longest chain): the steady window, from the time both solitons have settled to the time the
# leading one reaches contact 189, holds ~6 (gap 0.3) to ~15 (gap 0) beat periods.
# Recorded: the energy series and the compression peaks (speeds, steady window).  The runs go on
# until the front has crossed the far end (t = 95).
extends: paper.yaml
title: "Fig. 7: beats of the kinetic energy of two solitons"
figure:
  paper: 7
  caption: >-
    FIG. 7. Beats of kinetic energy when two solitons propagate along the chain with four different
    initial conditions: (a) $\Delta x_{12}(t=0)=0$, (b) $\Delta x_{12}(t=0)=0.1$, (c) $\Delta
    x_{12}(t=0)=0.2$, and (d) $\Delta x_{12}(t=0)=0.3$.
scenes:
  two_strikers:
    description: "two strikers at v0 = 1 on 200 grains, initial gap Delta x12 swept"
    chain: {grains: 200}
    strikers: {count: 2, gaps: [0.0]}
    stop: {time: 95.0}
    record:
      peaks: {contacts: chain, threshold: 1.0e-2}
      energy: {every: 0.02}
    sweep:
      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1, 0.2, 0.3]}
