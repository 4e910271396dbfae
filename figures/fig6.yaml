# yaml-language-server: $schema=scene.schema.json
# Fig. 6 of the paper: the kinetic energy of the chain oscillates while one soliton propagates
# (discreteness), with frequency f = c / lambda, lambda = 1 grain diameter; (b) grain velocities
# at a KE maximum, minimum, maximum (a, b, c) of one steady cycle.
#
# Method: the paper's own setting (4th-order Gear, dt = 1e-4), a faithful check that is cheap
# here (one run of 100 grains, ~0.5 s).  100 grains are enough: the steady window (the soliton
# between contacts ~13 and 89) holds ~75 cycles, and f is resolved to ~1e-6.
# Recorded: the energy series (for the spectrum and panel a), compression peaks (soliton speed
# and steady window), and the velocity of grains 12..30 during [10.0, 11.0] every 0.005 (panel b:
# the analysis takes the KE max-min-max cycle around t = 10.5, when the soliton is on grains
# 20-21 -- the paper's 21 and 22 counted from 1 -- and interpolates the profiles at its extrema).
extends: paper.yaml
title: "Fig. 6: kinetic-energy oscillation of one soliton"
figure:
  paper: 6
  caption: >-
    FIG. 6. (a) Kinetic energy of the chain along which a soliton propagates. The inset is an
    expanded figure for one full cycle. (b) Velocities of each of the spheres where the soliton
    passes at three different times corresponding to *a*, *b*, and *c* in (a).
scenes:
  one_striker:
    description: "one striker at v0 = 1 on 100 grains; KE oscillation and velocity profiles"
    chain: {grains: 100}
    strikers: {count: 1}
    method: {integrator: gear4, dt: 1.0e-4}
    stop: {time: 44.0}
    record:
      peaks: {contacts: chain, threshold: 1.0e-2}
      energy: {every: 0.01}
      fields: [{quantity: velocity, at: {first: 12, last: 30}, every: 0.005, window: [10.0, 11.0]}]
