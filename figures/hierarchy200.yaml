# yaml-language-server: $schema=scene.schema.json
# Supplementary: k = 1..10 touching strikers on the paper's 200 grains (Sec. II: "When we needed
# more spheres for the velocity to settle down, we increased the grain number to 200"), stopped
# at t = 80 when the fastest front (k = 10, c = 2.28) is near contact 182, short of the free end.
# Peaks at every contact: each soliton's amplitude and speed (one C0 of Eq. 3 for all), the
# weakness of the (k+1)-th track, and whether the speeds have settled at 200 grains.
extends: paper.yaml
title: "Supplementary: k = 1..10 strikers on 200 grains -- one C0 of Eq. (3), the (k+1)-th track"
figure:
  caption: >-
    k = 1..10 touching strikers on 200 grains. (a) Each soliton's C0' (Eq. 5) and its constant C0 of
    Eq. (3) from its own speed and amplitude, against k: the C0' hierarchy, one C0. (b) Strength of
    the (k+1)-th track relative to the k-th, against the smallest step between consecutive
    primaries.
scenes:
  strikers:
    description: "k touching strikers at v0 = 1 on 200 grains, peaks at every contact"
    chain: {grains: 200}
    stop: {time: 80}
    record:
      peaks: {contacts: chain, threshold: 1.0e-4}
    sweep:
      - {dim: strikers, path: strikers.count, values: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}
