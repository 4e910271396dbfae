# yaml-language-server: $schema=scene.schema.json
# Work-precision study: error against run time for every integrator (timing stage, analysis and
# drawing figures/work_precision.py on pipeline/analysis/work_precision_study.py, table
# work_precision.md beside the figure).
#
# Group `study`, the case: two touching strikers (Delta x_12 = 0) hit a chain of 80 grains, paper
# units (m = 1, P = 10, 2R = 1, n = 3/2, v0 = 1): two solitons run along the chain, a secondary one
# forms, and both primaries reach the free end, where they eject the last grains.  Every run stops
# at T = 100 natural time units A/v0 = 43.527528164806206 (A = (2.5/20)^(2/5) = 0.43527528...);
# every step of the ladders divides T exactly, so all runs end at T and final states compare at
# one time.  Errors, against the reference (dop853, rtol 1e-13):
#   (a) the final state: largest |u - u_ref| / A and |v - v_ref| / v0 over all grains;
#   (b) the relative energy drift max |E(t) - E(0)| / E(0), measured as the engine measures it
#       (pipeline/simulate.py `_energy_drift`: chunk ends and the recorded series), the series
#       sampled every 0.01 time units (every step for dt >= 0.01), here and in the `long_*` groups;
#   (c) the relative error of each soliton's C0', fitted from the arrival times of its peak at
#       contacts 30, 34, ..., 70;
#   (d) the relative error of the leading soliton's arrival time at contact 70.
#
# Groups `long_*`: the energy drift of the same fixed-step settings over the paper figures' hardest
# energy cases, each the scene of a figure member (chain, strikers, gap, stop time) with only the
# method and the recording changed.  Check (b) takes the worst of `study` and these.  The cases
# come from a scan of every member of Figs. 2, 5 and 7 (33 runs) with bm4, energy recorded every
# step, relative drift (engine definition):
#   dt_natural 0.032: worst Fig. 5 gap 1.4 (1.28e-6 > 1e-6), then Fig. 5 gaps 0.8 (8.8e-7), 0.4,
#                     1.3 (7.9e-7); Fig. 7(a) 1.8e-7;
#   dt_natural 0.025: worst Fig. 5 gap 1.3 (5.2e-7), then gap 1.1 (4.7e-7), 0.8, Fig. 7 gap 0.1;
#   dt_natural 0.02, 0.016, 0.01: worst 3.1e-7, 1.9e-7, 5.5e-8;
# and with the competing settings: rkn4 0.016 worst Fig. 5 gap 1.4 (8.1e-7), gear4 0.01 worst
# Fig. 5 gap 1.3 (8.9e-7), verlet 0.0025 worst Fig. 5 gap 1.5 (1.06e-6).  So `long_*` holds
# Fig. 7(a) (the longest kind of run: 200 grains, T = 95, where the secular drift of gear4 and
# rkn4 shows), Fig. 5 at gap 1.4 (the worst at 0.032) and Fig. 5 at gap 1.3 (the worst at 0.025),
# 300 grains to the figure's end time 130.  The gaps are Fig. 5's values bit for bit (its linspace
# values are rounded to 12 significant digits: 1.4, not 1.4000000000000001), since the drift of a
# run depends on its gap erratically.  The finest
# settings of each ladder are left out of `long_*`: across all 33 members their drift stays below
# 2.2e-7 (bm4 0.016, rkn4 0.01, gear4 0.00625, verlet 0.001 extrapolated).  The Fig. 5 cases run
# a shorter ladder (to keep the study's regeneration near 30 s): per integrator the settings from
# the one coarser than the coarsest that meets every check in `study` (gear4 0.016, verlet 0.004,
# rkn4 0.04, bm4 0.04) down to the finest of the Fig. 7(a) ladder; the coarser ones fail check
# (b) in `study` or in Fig. 7(a) already, so their drift on Fig. 5 does not change a decision.
#
# Group `figures_default`: the Fig. 5 gap-1.4 run (with Fig. 5's own recording, peaks at every
# contact, plus the energy series) with the method the figures use, i.e. the defaults of
# paper.yaml (no method set here), so that the analysis knows that setting (and marks it) and any
# change of paper.yaml reaches the cached study.  It is also the run on which the candidates for
# the recommendation are timed (below).
#
# Timings.  Each setting of `study` is timed by the figure's timing stage (`time_runs`, after the
# runs and before the analysis), which reruns its scene (from the scene_json of its raw dataset,
# the energy series not recorded: the figures' runs time the integration, not the diagnostics)
# three times, in three interleaved passes over all settings after one untimed warm-up run per
# integrator; the analysis takes the median of the runs' wall_time_s.  The paper's setting and the
# recommended default are then timed again in five interleaved pairs for the headline speed-up.
# So every timing of the figure comes from one process and one moment; each rerun is checked to
# reproduce its raw dataset's final state bit for bit.  The timings are stored as raw data
# (data/raw/work_precision/timings-<key>.nc), cached with the runs they time; `--force` measures
# them again.  The choice between integrators uses a robust line through each integrator's ladder of
# timings, so one noisy millisecond timing does not decide it.  The recommended default must meet
# every tolerance by a factor 1.5 (the long cases only sample the figures' members; see
# RECOMMEND_MARGIN in pipeline/analysis/work_precision.py).  The candidates (per integrator the coarsest
# setting that does, within 2x of the least modelled cost) are then timed on the figures' own run
# (`figures_default`, 300 grains to T = 130, the energy series left out) in five interleaved
# passes, since the 80-grain costs rank them differently (gear4 at dt_natural 0.00625 against bm4
# at 0.025: 1.24x on 80 grains, 1.59x there); the least median wins, costs within 15 % counting
# as equal (then the larger margin wins).
# Run the study on an otherwise idle machine (`figure --jobs` makes it after the other figures).
#
# The setting axis zips description (the label, parsed by the analysis), integrator, dt_natural
# and, in `study`, rtol and atol (dop853 only; its dt_natural is only its sampling grid).  The
# paper's own setting, gear4 at dt = 1e-4, is "gear4 dt=1e-4 (paper)": dt_natural = 100/435275,
# i.e. dt = 1.0000006e-4, the paper's step adjusted by 6.5e-7 (relative) so that it divides T.
extends: paper.yaml
title: "Supplementary: work-precision study of the integrators"
figure:
  # The study runs coarse steps on purpose: the claims about every run leave its runs out.
  every_run: false
  caption: >-
    Not a figure of the paper: error against run time for every integrator (the paper's Gear
    predictor-corrector at dt = 1e-4 among them), which chose the project's default method.
defaults:
  chain: {grains: 80}
  strikers: {count: 2, gaps: [0.0]}
  stop: {time: 43.527528164806206}
  tolerance: {energy: 1.0}  # coarse steps are part of the study: the energy check must not stop them
  record:
    peaks: {contacts: [30, 34, 38, 42, 46, 50, 54, 58, 62, 66, 70], threshold: 1.0e-4}
    energy: {every: 0.01}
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
  long_fig7a:
    description: "energy drift over the run of Fig. 7(a): 2 touching strikers, 200 grains, T = 95"
    chain: {grains: 200}
    stop: {time: 95.0}
    record: &long_record {peaks: null, final_state: false, energy: {every: 0.01}}
    sweep: &long_ladder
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
  long_fig5_gap1_4:
    description: "energy drift over the run of Fig. 5 at gap 1.4: 300 grains, T = 130"
    chain: {grains: 300}
    strikers: {count: 2, gaps: [1.4]}
    stop: {time: 130.0}
    record: *long_record
    sweep: &fig5_ladder
      - dim: setting
        path: description
        values: [
          "gear4 dt_natural=0.016", "gear4 dt_natural=0.01", "gear4 dt_natural=0.00625",
          "gear4 dt_natural=0.004",
          "verlet dt_natural=0.004", "verlet dt_natural=0.0025", "verlet dt_natural=0.0016",
          "verlet dt_natural=0.001",
          "rkn4 dt_natural=0.04", "rkn4 dt_natural=0.032", "rkn4 dt_natural=0.025",
          "rkn4 dt_natural=0.016", "rkn4 dt_natural=0.01",
          "bm4 dt_natural=0.04", "bm4 dt_natural=0.032", "bm4 dt_natural=0.025",
          "bm4 dt_natural=0.02", "bm4 dt_natural=0.016"]
      - dim: setting
        path: method.integrator
        values: [
          gear4, gear4, gear4, gear4,
          verlet, verlet, verlet, verlet,
          rkn4, rkn4, rkn4, rkn4, rkn4,
          bm4, bm4, bm4, bm4, bm4]
      - dim: setting
        path: method.dt_natural
        values: [
          0.016, 0.01, 0.00625, 0.004,
          0.004, 0.0025, 0.0016, 0.001,
          0.04, 0.032, 0.025, 0.016, 0.01,
          0.04, 0.032, 0.025, 0.02, 0.016]
  long_fig5_gap1_3:
    description: "energy drift over the run of Fig. 5 at gap 1.3: 300 grains, T = 130"
    chain: {grains: 300}
    strikers: {count: 2, gaps: [1.3]}
    stop: {time: 130.0}
    record: *long_record
    sweep: *fig5_ladder
  figures_default:
    description: "the figures' own method (paper.yaml defaults) on the Fig. 5 gap-1.4 run"
    chain: {grains: 300}
    strikers: {count: 2, gaps: [1.4]}
    stop: {time: 130.0}
    record:  # Fig. 5's own recording (timed), and the energy series (not timed)
      peaks: {contacts: chain, threshold: 1.0e-3}
      final_state: false
      energy: {every: 0.01}
