# yaml-language-server: $schema=scene.schema.json
# Supplementary figure: are the kinetic-energy beats generic?  The paper shows them for two
# strikers at n = 3/2 (Fig. 7) and concludes "These oscillations and beats are generic to a
# granular chain".  Two other cases: three touching strikers at n = 3/2 (three solitons: three
# KE lines at c_i / lambda and three difference frequencies in the envelope), and two touching
# strikers with another force law, n = 2 (two lines, beats at f1 - f2).
# 300 grains: the three solitons of three strikers settle over more contacts than two do
# (Fig. 3); the runs go on until the front has crossed the far end (t = 160; 180 for the slower
# n = 2 solitons), as in Fig. 7.
# Method: the project default (bm4 at dt_natural of paper.yaml).  Recorded: the energy series
# and the compression peaks (speeds, steady window), as for Fig. 7.
extends: paper.yaml
title: "Supplementary: KE beats for three strikers and for n = 2"
figure:
  caption: >-
    Not a figure of the paper: the paper concludes "These oscillations and beats are generic to a
    granular chain" from two strikers at n = 3/2 (Fig. 7). Here three touching strikers at n = 3/2
    (three solitons, three KE lines, three difference frequencies) and two touching strikers with
    the force law F = P δ^2. Left: the KE and its envelope; right: the spectrum of the power
    envelope with the differences of the KE lines marked.
defaults:
  chain: {grains: 300}
  stop: {time: 160.0}
  record:
    peaks: {contacts: chain, threshold: 1.0e-2}
    energy: {every: 0.02}
scenes:
  three_strikers:
    description: "three touching strikers at v0 = 1, n = 3/2, 300 grains"
    strikers: {count: 3}
  other_n:
    description: "two touching strikers at v0 = 1, force law n = 2, 300 grains"
    strikers: {count: 2}
    law: {n: 2.0}
    stop: {time: 180.0}
