# Work-precision study: error against run time for every integrator (analysis
# pipeline/work_precision.py, drawing figures/work_precision.py, table work_precision.md beside the
# figure).
#
# Group `study`, the case: two touching strikers (Delta x_12 = 0) hit a chain of 80 grains, paper
# units (m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1): two solitons run along the chain, a secondary one
# forms, and both primaries reach the free end, where they eject the last grains (the largest single
# source of energy error in the paper's runs, so it is inside the study).  Every run stops at
# T = 100 natural time units A/v0 = 43.527528164806206 (A = (2.5/20)^(2/5) = 0.43527528...); every
# step of the ladders divides T exactly, so all runs end at T and final states compare at one time.
# Errors, against the reference (dop853, rtol 1e-13):
#   (a) the final state: largest |u - u_ref| / A and |v - v_ref| / v0 over all grains;
#   (b) the relative energy drift max |E(t) - E(0)| / E(0) (energy sampled every time unit), here
#       and in group `long`;
#   (c) the relative error of each soliton's C0', fitted from the arrival times of its peak at
#       contacts 30, 34, ..., 70;
#   (d) the relative error of the leading soliton's arrival time at contact 70.
#
# Group `long`: the energy drift of the same fixed-step settings over the longest kind of paper run,
# the scene of Fig. 7(a) (200 grains, T = 95).  Non-symplectic methods (gear4, rkn4) drift
# secularly, so a 43-time-unit run underrates their drift in the paper's runs; check (b) takes the
# larger of the two.  The finer settings of each ladder are left out of it: their drift in `study`
# is already 10x below the tolerance.
#
# Timings.  Each setting of `study` is timed by the analysis, which reruns its scene (from the
# scene_json of its raw dataset) three times, in three interleaved passes over all settings after
# one untimed warm-up run per integrator, and takes the median of the runs' wall_time_s; the paper's
# setting and the recommended default are then timed again in five interleaved pairs for the
# headline speed-up.  So every timing of the figure comes from one process and one moment, whatever
# the cache holds (a cached raw dataset keeps the wall time of the session that made it, which may
# be another machine or load); each rerun is checked to reproduce its raw dataset bit for bit.  The
# choice between integrators uses a robust line through each integrator's ladder of timings, so
# one noisy millisecond timing does not decide it.  Run the study on an otherwise idle machine.
#
# The setting axis zips description (the label, parsed by the analysis), integrator, dt_natural
# and, in `study`, rtol and atol (dop853 only; its dt_natural is only its sampling grid).  The
# paper's own setting, gear4 at dt = 1e-4, is "gear4 dt=1e-4 (paper)": dt_natural = 100/435275,
# i.e. dt = 1.0000006e-4, the paper's step adjusted by 6.5e-7 (relative) so that it divides T.
extends: paper.yaml
title: "Work-precision study: error against run time for every integrator"
defaults:
  chain: {grains: 80}
  strikers: {count: 2, gaps: [0.0]}
  stop: {time: 43.527528164806206}
  tolerance: {energy: 1.0}  # coarse steps are part of the study: the energy check must not stop them
  record:
    peaks: {contacts: [30, 34, 38, 42, 46, 50, 54, 58, 62, 66, 70], threshold: 1.0e-4}
    energy: {every: 1.0}
    final_state: true
scenes:
  reference:
    description: "the converged reference: adaptive DOP853, rtol 1e-13, atol 1e-15 x (A, v0)"
    method: {integrator: dop853, dt_natural: 0.05, rtol: 1.0e-13, atol: 1.0e-15}
  reference_check:
    description: "an independent check of the reference: bm4 at dt_natural 0.002"
    method: {integrator: bm4, dt_natural: 0.002}
  study:
    description: "one setting of the ladders"
    sweep:
      - dim: setting
        path: description
        values: [
          "gear4 dt_natural=0.16", "gear4 dt_natural=0.1", "gear4 dt_natural=0.0625",
          "gear4 dt_natural=0.04", "gear4 dt_natural=0.025", "gear4 dt_natural=0.016",
          "gear4 dt_natural=0.01", "gear4 dt_natural=0.00625", "gear4 dt_natural=0.004",
          "gear4 dt_natural=0.0025", "gear4 dt_natural=0.001", "gear4 dt=1e-4 (paper)",
          "verlet dt_natural=0.1", "verlet dt_natural=0.04", "verlet dt_natural=0.016",
          "verlet dt_natural=0.01", "verlet dt_natural=0.00625", "verlet dt_natural=0.004",
          "verlet dt_natural=0.0025", "verlet dt_natural=0.0016", "verlet dt_natural=0.001",
          "rkn4 dt_natural=0.16", "rkn4 dt_natural=0.1", "rkn4 dt_natural=0.0625",
          "rkn4 dt_natural=0.04", "rkn4 dt_natural=0.032", "rkn4 dt_natural=0.025",
          "rkn4 dt_natural=0.016", "rkn4 dt_natural=0.01", "rkn4 dt_natural=0.00625",
          "bm4 dt_natural=0.16", "bm4 dt_natural=0.1", "bm4 dt_natural=0.0625",
          "bm4 dt_natural=0.05", "bm4 dt_natural=0.04", "bm4 dt_natural=0.032",
          "bm4 dt_natural=0.025", "bm4 dt_natural=0.02", "bm4 dt_natural=0.016",
          "bm4 dt_natural=0.01", "bm4 dt_natural=0.00625", "bm4 dt_natural=0.004",
          "bm4 dt_natural=0.0025", "bm4 dt_natural=0.0016",
          "dop853 rtol=1e-05", "dop853 rtol=1e-06", "dop853 rtol=1e-08", "dop853 rtol=1e-10",
          "dop853 rtol=1e-12"]
      - dim: setting
        path: method.integrator
        values: [
          gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4,
          verlet, verlet, verlet, verlet, verlet, verlet, verlet, verlet, verlet,
          rkn4, rkn4, rkn4, rkn4, rkn4, rkn4, rkn4, rkn4, rkn4,
          bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4,
          dop853, dop853, dop853, dop853, dop853]
      - dim: setting
        path: method.dt_natural
        values: [
          0.16, 0.1, 0.0625, 0.04, 0.025, 0.016, 0.01, 0.00625, 0.004, 0.0025, 0.001,
          0.00022973981965424158,
          0.1, 0.04, 0.016, 0.01, 0.00625, 0.004, 0.0025, 0.0016, 0.001,
          0.16, 0.1, 0.0625, 0.04, 0.032, 0.025, 0.016, 0.01, 0.00625,
          0.16, 0.1, 0.0625, 0.05, 0.04, 0.032, 0.025, 0.02, 0.016, 0.01, 0.00625, 0.004, 0.0025,
          0.0016,
          0.05, 0.05, 0.05, 0.05, 0.05]
      - dim: setting
        path: method.rtol
        values: [
          1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12,
          1.0e-12, 1.0e-12,
          1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12,
          1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12,
          1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12,
          1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12,
          1.0e-05, 1.0e-06, 1.0e-08, 1.0e-10, 1.0e-12]
      - dim: setting
        path: method.atol
        values: [
          1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14,
          1.0e-14, 1.0e-14,
          1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14,
          1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14,
          1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14,
          1.0e-14, 1.0e-14, 1.0e-14, 1.0e-14,
          1.0e-05, 1.0e-06, 1.0e-08, 1.0e-10, 1.0e-12]
  long:
    description: "energy drift over the run of Fig. 7(a): 2 touching strikers, 200 grains, T = 95"
    chain: {grains: 200}
    stop: {time: 95.0}
    record: {peaks: null, final_state: false, energy: {every: 1.0}}
    sweep:
      - dim: setting
        path: description
        values: [
          "gear4 dt_natural=0.16", "gear4 dt_natural=0.1", "gear4 dt_natural=0.0625",
          "gear4 dt_natural=0.04", "gear4 dt_natural=0.025", "gear4 dt_natural=0.016",
          "gear4 dt_natural=0.01", "gear4 dt_natural=0.00625", "gear4 dt_natural=0.004",
          "verlet dt_natural=0.1", "verlet dt_natural=0.04", "verlet dt_natural=0.016",
          "verlet dt_natural=0.01", "verlet dt_natural=0.00625", "verlet dt_natural=0.004",
          "verlet dt_natural=0.0025", "verlet dt_natural=0.0016", "verlet dt_natural=0.001",
          "rkn4 dt_natural=0.16", "rkn4 dt_natural=0.1", "rkn4 dt_natural=0.0625",
          "rkn4 dt_natural=0.04", "rkn4 dt_natural=0.032", "rkn4 dt_natural=0.025",
          "rkn4 dt_natural=0.016", "rkn4 dt_natural=0.01",
          "bm4 dt_natural=0.16", "bm4 dt_natural=0.1", "bm4 dt_natural=0.0625",
          "bm4 dt_natural=0.05", "bm4 dt_natural=0.04", "bm4 dt_natural=0.032",
          "bm4 dt_natural=0.025", "bm4 dt_natural=0.02", "bm4 dt_natural=0.016"]
      - dim: setting
        path: method.integrator
        values: [
          gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4, gear4,
          verlet, verlet, verlet, verlet, verlet, verlet, verlet, verlet, verlet,
          rkn4, rkn4, rkn4, rkn4, rkn4, rkn4, rkn4, rkn4,
          bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4, bm4]
      - dim: setting
        path: method.dt_natural
        values: [
          0.16, 0.1, 0.0625, 0.04, 0.025, 0.016, 0.01, 0.00625, 0.004,
          0.1, 0.04, 0.016, 0.01, 0.00625, 0.004, 0.0025, 0.0016, 0.001,
          0.16, 0.1, 0.0625, 0.04, 0.032, 0.025, 0.016, 0.01,
          0.16, 0.1, 0.0625, 0.05, 0.04, 0.032, 0.025, 0.02, 0.016]
