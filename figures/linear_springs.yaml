# yaml-language-server: $schema=scene.schema.json
# Supplementary: linear springs, n = 1 (Sec. II after Eq. 3: "When the force exponent n is equal
# to 1 ... the propagation velocity c does not depend on the wave amplitude"; Eq. 5 gives the
# exponent (n-1)/(n+1) = 0).  One striker, v0 swept over 4 decades, 60 grains; the front does
# not stay a soliton (a linear chain disperses it), so what is measured is the speed of the
# leading compression maximum, fitted to its arrival times at contacts 15..40, the same
# measure as the exponent study uses for n > 1.  The step is a fixed fraction of A/v0 (for n = 1,
# A/v0 = (m/P)^(1/2) for every v0) and the peak threshold is far below the smallest front
# amplitude (~1e-4 at v0 = 1e-3 by contact 40).  The step is 0.01 A/v0: at 0.025 the energy drifts
# by 2.1e-6, over the 1e-6 tolerance.
extends: paper.yaml
title: "Supplementary: linear springs (n = 1) -- the front's speed against v0"
figure:
  caption: >-
    Linear springs (n = 1), one striker. (a) Speed of the leading compression maximum over contacts
    15-40 against the impact velocity: flat (Eq. 5's exponent 0), below the long-wave sound speed
    (P/m)^(1/2). (b) Its peak compression over v0 along the chain: the pulse disperses.
defaults:
  chain: {grains: 60}
  law: {n: 1.0}
  method: {dt_natural: 0.01}
  stop: {front_contact: 45, time: 1.0e9}
  record:
    peaks: {contacts: {first: 10, last: 45}, threshold: 1.0e-8}
scenes:
  velocity:
    description: "impact-velocity sweep over 4 decades, linear springs n = 1 (bm4, the default step)"
    sweep:
      - {dim: v0, path: strikers.velocity, logspace: [-3, 1, 5]}
