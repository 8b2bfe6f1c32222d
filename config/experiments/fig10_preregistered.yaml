# The pre-registered run of Fig. 10 (docs/results/preregistration.md): what runs, on which
# layouts, in which order, and which hypotheses decide. `experiment preregistered run` runs or
# resumes it; `experiment preregistered report` computes the verdicts. Do not edit after the
# registration's commit: a change is a new, exploratory run under another name.
experiment: fig10                  # config/experiments/fig10.yaml as it is at the registration:
set: {}                            # matched compliance, rigid twins, no amplitude floor
# 30 layout seeds no development run has used (docs/results used 0-29, the sweeps 0-9,
# bench/fig10_physics_rate.py 2101-2105; development for this registration used 100-199).
seeds: [2201, 2202, 2203, 2204, 2205, 2206, 2207, 2208, 2209, 2210,
        2211, 2212, 2213, 2214, 2215, 2216, 2217, 2218, 2219, 2220,
        2221, 2222, 2223, 2224, 2225, 2226, 2227, 2228, 2229, 2230]
# Stages in the order they run; within a stage seed after seed, every controller of the stage
# on a seed before the next seed. A partial run has decided the stages it finished.
order:
  - {stage: 1, controllers: [fig10_nine_windows, fig10_nine_windows_rigid]}
  - {stage: 2, controllers: [fig10_single_amplitude, fig10_single_amplitude_rigid]}
  - {stage: 3, controllers: [fig10_three_windows, fig10_three_windows_rigid]}
  - {stage: 4, controllers: [fig10_six_windows, fig10_six_windows_rigid]}
  - {stage: 5, controllers: [fig10_cpg_force_windows, fig10_cpg_force_windows_rigid]}
  - {stage: 6, controllers: [fig10_cpg]}
level: 0.05                        # family-wise, Holm within each family, two-sided
# Families of hypotheses, each a list of claims made of links "a < b" (a has fewer cycles per
# metre on the same layouts). Every link: the Wilcoxon signed-rank test of the 30 paired
# log(cycles per metre) differences (exact, midranks; a stall, inf, ranks worst).
hypotheses:
  - family: H1 compliance against its rigid twin
    claims:
      - {name: compliance helps nine windows, links: [[fig10_nine_windows, fig10_nine_windows_rigid]]}
      - {name: compliance helps the single amplitude, links: [[fig10_single_amplitude, fig10_single_amplitude_rigid]]}
      - {name: compliance helps three windows, links: [[fig10_three_windows, fig10_three_windows_rigid]]}
      - {name: compliance helps six windows, links: [[fig10_six_windows, fig10_six_windows_rigid]]}
      - {name: compliance helps the CPG with force, links: [[fig10_cpg_force_windows, fig10_cpg_force_windows_rigid]]}
  - family: H2 the paper's Fig. 10 claims, matched compliance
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
run_root: runs/preregistered       # per-trial traces (not committed)
