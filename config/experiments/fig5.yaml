# Fig. 5 (Section IV-B): independent amplitude compliance in three static activation windows,
# W = 3, psi = pi/6, eta = 1.5, omega = 0, mu = pi/3, pi, 5 pi/3, A_1 = A_2 = A_3 = 1.
# Each pushed window gets a balanced three-point bend in the ground plane: hands press its
# crest toward the body's axis and hold its flanks (the inflection points either side).
# Body b is module b + 1 (0 = head). In the nominal pose the crests of the body under the
# windows are bodies 2-4, 8-10 and 14-16, the inflection points bodies 1, 6, 12 and 17; the end windows are held at the
# head and tail bodies 0 and 18 (a longer lever than bodies 1 and 17, like the middle one).
controller: fig5_windows
duration: 10.0         # s simulated
control_rate: 200.0    # Hz
physics_rate: 1000.0   # Hz
force: 8.0             # N on each crest body; the two flanks share the crest's total
ramp: 0.2              # s, rise and fall of each push
friction: 0.05         # isotropic floor friction (smooth floor)
phases:
  - start: 2.0         # head and middle
    end: 5.0
    windows: [0, 1]
    bends: [{crest: [2, 3, 4], flanks: [0, 6]}, {crest: [8, 9, 10], flanks: [6, 12]}]
  - start: 6.0         # middle and tail
    end: 8.0
    windows: [1, 2]
    bends: [{crest: [8, 9, 10], flanks: [6, 12]}, {crest: [14, 15, 16], flanks: [12, 18]}]
checks:
  min_drop: 0.10       # each pushed window's amplitude falls >= 10 % during its phase
  max_other: 0.10      # the window not pushed moves < 10 %
  recovery_s: 0.9      # from this long after a release to the next phase (or the end) ...
  tolerance: 0.05      # ... every amplitude is within 5 % of nominal
