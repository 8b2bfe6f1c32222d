# Fig. 10 (Section VI): six controllers through a randomised peg array, cycles per metre.
# The protocol is described in shape_compliance/experiments/figures/fig10/__init__.py and
# docs/results/README.md, Fig. 10. Controller constants: config/controllers/fig10_*.yaml, fixed for all trials.
controllers:                       # left to right as in the paper's chart
  # Every windowed controller plays the serpenoid within 3 % (one nominal gait); the named
  # variants that do not, or that comply differently, are run with --set controllers=...:
  # fig10_three_windows_pulses (psi = pi / 6), fig10_single_amplitude_a (A alone, own M, B, K),
  # fig10_cpg_force (the phase-oscillator CPG with force).
  - {label: Single Amplitude, config: fig10_single_amplitude}
  - {label: Three Windows, config: fig10_three_windows}
  - {label: Six Windows, config: fig10_six_windows}
  - {label: Nine Windows, config: fig10_nine_windows}
  - {label: CPG, config: fig10_cpg}
  - {label: CPG with force, config: fig10_cpg_force_windows}   # the paper's: windows fixed at the joints
rigid_twins: true                  # each force-driven controller also runs with compliance off
compliance_rule: matched           # 'matched': M, B, K scaled so every controller flattens as
compliance_reference: fig10_nine_windows   # much as this one (its file's constants) under a
                                   # uniform torque against the bend; 'literal': the files' M, B, K
amplitude_floor: null              # a number (0: no bend flips) bounds window amplitudes below
trials: 30                         # per controller; trial i uses seed + i for layout and pose
                                   # (the documented protocol; `--trials 5` is the old one)
duration: 120.0                    # s, or until the front half leaves the pegs' convex hull
control_rate: 200.0                # Hz
physics_rate: 1000.0               # Hz (the firmware sub-steps at 1 kHz; 500 Hz needs control_rate 250: docs/simulator.md)
solver_iterations: 20
friction: 0.1                      # isotropic snake-floor Coulomb coefficient (the sleeve)
peg_friction: 1.0                  # multiplies the snake's: snake-peg coefficient 0.1
pegs:
  density: 30.0                    # pegs per m^2 (target of the random sequential addition)
  radius: 0.02                     # m
  min_gap: 0.08                    # m, least surface-to-surface distance between pegs
  keep_out_gap: 0.01               # m, least distance from a peg to the body at the start
  region: {back: 0.7, front: 3.0, half_width: 0.9}   # m, peg centres, start frame
  max_tries: 2000                  # consecutive rejections before the array is left as it is
start:
  yaw_jitter: 0.2                  # rad, uniform +-, about the body's principal axis
  shift: 0.05                      # m, uniform +- in x and y
calibrate_offset: true             # F_offset per controller from a free run (no pegs)
calibration:
  periods: 3                       # whole wave periods averaged ...
  skip_periods: 1                  # ... after this many (the start from rest)
compliance_scale: 1.0              # investigation knob: M, B, K of every force-driven
                                   # controller divided by this (1: the configs as they are)
# The paper's claims (Section VI), each a chain of "left beats right" links by controller config
# (lower cycles per metre is better). Every link is a paired test over the shared layouts; the
# verdicts are computed by fig10.claims at `statistics.level`, Holm-corrected over all links.
# With rigid_twins each controller's "compliant < its rigid twin" is a family of its own
# (fig10.twin_claims, Holm over the controllers).
claims:
  - name: more windows help (nine < six < three < single)
    links: [[fig10_nine_windows, fig10_six_windows], [fig10_six_windows, fig10_three_windows],
            [fig10_three_windows, fig10_single_amplitude]]
  - name: every windowed controller < CPG with force
    links: [[fig10_single_amplitude, fig10_cpg_force_windows],
            [fig10_three_windows, fig10_cpg_force_windows],
            [fig10_six_windows, fig10_cpg_force_windows],
            [fig10_nine_windows, fig10_cpg_force_windows]]
  - name: the force improves the CPG (CPG with force < CPG)
    links: [[fig10_cpg_force_windows, fig10_cpg]]
statistics:
  level: 0.05                      # family-wise, Holm over every link of every claim
  interval: 0.95                   # bootstrap intervals (median, geometric mean), Wilson (exits)
  resamples: 10000                 # bootstrap resamples
  seed: 0                          # bootstrap generator: the same trials give the same intervals
