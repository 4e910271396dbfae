# yaml-language-server: $schema=scene.schema.json
# Fig. 3 of the paper: maximum compression and speed of each soliton kq at each contact, for
# k = 1..4 touching strikers on 200 grains.  Stopped at t = 83, when the fastest front
# (k = 4, c = 2.26) is still ~10 contacts short of the free end.  Peaks only.
extends: paper.yaml
title: "Fig. 3: maximum compression and speed at each contact"
figure:
  paper: 3
  caption: >-
    FIG. 3. Traces of maximum compression and its velocity at each contact point. The first value in
    the two-digit index represents the number of colliding spheres and the second one represents the
    sequence of generation. For example, the index 32 represents the second generated soliton from
    the collision of three spheres.
scenes:
  strikers:
    description: "k touching strikers at v0 = 1 on 200 grains, peaks at every contact"
    chain: {grains: 200}
    stop: {time: 83}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3, 4]}
