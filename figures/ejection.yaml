# yaml-language-server: $schema=scene.schema.json
# Supplementary figure: ejection from the free far end (the paper's introduction: "when one
# sphere collides with the linear chain at one end, a sphere at the opposite side is ejected
# from the chain. If two spheres collide, then two spheres will be ejected" -- the Newton's
# cradle picture, known to hold only approximately for Hertz contacts).
# One and two touching strikers at v0 = 1 on 30 grains; the solitons reach the far end at
# t ~ 15 (one striker) and ~ 17 (the second soliton of two); the runs go on to t = 120 so that
# what leaves has separated from what stays.  Method: the project default (bm4 at dt_natural
# of paper.yaml).  Recorded: the state of every grain at the end
# (final_state) and, for the conservation checks, the energy series.
extends: paper.yaml
title: "Supplementary: ejection from the free far end"
figure:
  caption: >-
    Not a figure of the paper: its introduction says "when one sphere collides with the linear chain
    at one end, a sphere at the opposite side is ejected from the chain. If two spheres collide,
    then two spheres will be ejected" (the Newton's cradle). Final velocities of the last grains of
    a chain of 30 after one and two touching strikers at v0 = 1, and the share of the impact's
    energy each carries away.
defaults:
  chain: {grains: 30}
  stop: {time: 120.0}
  record:
    final_state: true
    energy: {every: 0.05}
scenes:
  one_striker:
    description: "one striker at v0 = 1 on 30 grains, watched until t = 120"
    strikers: {count: 1}
  two_strikers:
    description: "two touching strikers at v0 = 1 on 30 grains, watched until t = 120"
    strikers: {count: 2}
