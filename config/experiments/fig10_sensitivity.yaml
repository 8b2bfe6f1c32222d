# Fig. 10's sensitivity to the plant's two least-known constants (docs/preregistration-issue21.md,
# addendum 2): the reflected rotor inertia and the gear efficiency at the ends of their ranges
# (docs/simulator.md), each point a run of this registration with its `sea` added.
# `python bench/fig10_sensitivity.py run` runs or resumes every point (seed after seed, every
# point on a seed before the next); `report` prints the registered S1 and S2. Do not edit after
# the registration's commit: a change is a new, exploratory run under another name.
experiment: fig10                  # config/experiments/fig10.yaml as committed (matched
set:                               # compliance, rigid twins), the reference controller only
  controllers: [{label: Nine Windows, config: fig10_nine_windows}]
points:                            # name -> sea parameters of the point
  default: {}                      # motor_inertia 4e-3 kg m^2, gear_efficiency 0.75
  inertia_low: {motor_inertia: 1.0e-3}
  inertia_high: {motor_inertia: 1.2e-2}
  efficiency_low: {gear_efficiency: 0.6}
  efficiency_high: {gear_efficiency: 1.0}
# Layout seeds no run has used (development 100-199, docs/results 0-29, the sweeps 0-9, the
# physics-rate run 2101-2105, the registered runs 2201-2230, 2300-2305 and 2401-2410).
seeds: [2501, 2502, 2503, 2504, 2505, 2506, 2507, 2508, 2509, 2510]
order:
  - {stage: 1, controllers: [fig10_nine_windows, fig10_nine_windows_rigid]}
level: 0.05                        # S2: each point on its own, two-sided
hypotheses:
  - family: S2 compliance against its rigid twin at this point
    claims:
      - {name: compliance helps nine windows, links: [[fig10_nine_windows, fig10_nine_windows_rigid]]}
band: [0.8, 1.25]                  # S1: median ratio of cycles per metre, point over default
exit_difference: 2                 # S1: layouts left the hull, point against default, at most
run_root: runs/fig10_sensitivity   # per-trial traces (not committed)
