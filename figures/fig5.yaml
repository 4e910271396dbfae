# yaml-language-server: $schema=scene.schema.json
# Fig. 5 of the paper: C0' of the first and second soliton of two strikers against the
# initial gap Delta x12 = 0 .. 1.6 (both come within 0.1 % of the one-ball value near 1),
# with the one-ball value from a single-striker run on the same chain.  300 grains, stopped at
# t = 130, when the fastest front (Delta x12 = 0, c = 2.21) is still ~10 contacts short of the
# free end.  Peaks only.  Near Delta x12 ~ 1 the two solitons still repel each other slowly
# over hundreds of contacts: C0' there moves by ~1e-4 from 200 to 400 grains.
extends: paper.yaml
title: "Fig. 5: soliton speeds against the initial gap"
figure:
  paper: 5
  caption: >-
    FIG. 5. As the initial gap $\Delta x_{12}(t=0)$ increases, all the velocities of solitons
    approach the value for the one-ball collision case. The upper one is the first generated
    soliton, and the lower one is the second generated one.
defaults:
  chain: {grains: 300}
  stop: {time: 130}
  record:
    peaks: {contacts: chain, threshold: 1.0e-3}
scenes:
  gap:
    description: "two strikers at v0 = 1, gap Delta x12 swept"
    strikers: {count: 2, gaps: [0.0]}
    sweep:
      - {dim: gap, path: strikers.gaps.0, linspace: [0.0, 1.6, 17]}
  single:
    description: "one striker at v0 = 1 (the one-ball value)"
    strikers: {count: 1}
