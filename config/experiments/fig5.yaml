# Fig. 5 (Section IV-B): independent amplitude compliance in three static activation windows,
# W = 3, psi = pi/6, eta = 1.5, omega = 0, mu = pi/3, pi, 5 pi/3, A_1 = A_2 = A_3 = 1.
# The world, the pushes included, is the scenario config/scenarios/fig5_windows_push.yaml:
# three-point bends of two windows at a time, in two phases.
controller: fig5_windows
scenario: fig5_windows_push
duration: 10.0         # s simulated
control_rate: 200.0    # Hz
variants:
  - {label: three static windows}
pushed_windows:        # the windows each phase of the scenario's bends pushes, in time order
  - [0, 1]             # head and middle
  - [1, 2]             # middle and tail
checks:
  min_drop: 0.10       # each pushed window's amplitude falls >= 10 % during its phase
  max_other: 0.10      # the window not pushed moves < 10 %
  recovery_s: 0.9      # from this long after a release to the next phase (or the end) ...
  tolerance: 0.05      # ... every amplitude is within 5 % of nominal
