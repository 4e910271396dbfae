# yaml-language-server: $schema=scene.schema.json
# Supplementary: one soliton's amplitude, width and kinetic-energy transient (Sec. II, Eq. 3-6;
# Sec. III C).  One striker at v0 = 1 on 100 grains (bm4 at the default step), stopped at t = 40
# when the front (c = 2.37) is near contact 95, short of the free end.
# Recorded: peaks at every contact (amplitude and speed), the compression of every contact
# every 0.02 during [20, 30] (the soliton between contacts ~47 and ~71, long settled: its
# width), and the energy series every 0.005 (the KE oscillation, f = 2.11, ~95 samples per
# period, from the impact on: its transient).
extends: paper.yaml
title: "Supplementary: one soliton's amplitude, width and kinetic-energy transient"
figure:
  caption: >-
    One striker at v0 = 1 on 100 grains. (a) Peak-to-trough swing of the kinetic energy in each
    cycle, against the soliton's contact, relative to its steady value. (b) Half-maximum width of
    the compression profile along the contacts against time (it varies with where the maximum lies
    between two contacts), and the same for the lattice's solitary wave of the same amplitude
    (dashed).
scenes:
  one_striker:
    description: "one striker at v0 = 1 on 100 grains: peaks, compression field, energy series"
    chain: {grains: 100}
    stop: {time: 40}
    record:
      peaks: {contacts: chain, threshold: 1.0e-3}
      energy: {every: 0.005}
      fields: [{quantity: compression, at: {first: 0, last: 99}, every: 0.02, window: [20, 30]}]
