# yaml-language-server: $schema=scene.schema.json
# Fig. 2 of the paper: C0'(3/2) of every soliton against the number k = 1..10 of colliding
# spheres.  Only peaks are recorded (arrival times and amplitudes at every contact).  The runs
# stop at t = 125, when the fastest front of all (k = 10, c = 2.28) is still 15 contacts short
# of the free end of the 300-grain chain, so nothing has touched the end; each soliton's speed
# is fitted over the last 30 contacts of its track.  With 300 grains the change of C0' between
# adjacent 30-contact windows is at most ~8e-4 (soliton 10,10), < 2 % of the C0' gap to the
# neighbouring hierarchy level (derived attrs max_settle_to_gap, settled); with 200 grains it
# was 1.3e-2, 30 % of the gap -- not settled.  bm4 at the default step (energy drift < 1e-6).
extends: paper.yaml
title: "Fig. 2: C0'(3/2) against the number of colliding spheres"
figure:
  paper: 2
  caption: >-
    FIG. 2. Plot of the coefficient $C'_0(3/2)$ in Eq. (7) as a function of the number of colliding
    spheres. At one particular colliding sphere number, the early generated solitons have larger
    coefficient values.
scenes:
  strikers:
    description: "k touching strikers at v0 = 1 on 300 grains, peaks at every contact"
    chain: {grains: 300}
    stop: {time: 125}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}
