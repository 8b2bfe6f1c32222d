# Fig. 10 on the issue-21 plant on the layouts of docs/results (seeds 0-29), every controller
# and its rigid twin. EXPLORATORY: these layouts were used in development, so this is a
# replication of the registered run (config/experiments/fig10_preregistered.yaml, layouts
# 2201-2230) on the layouts of the previous plant's table, not a test; its hypotheses are the
# registered run's, so that the two read alike. `experiment preregistered run --registration
# docs/results/issue21/fig10/run.yaml --output docs/results/issue21/fig10` runs or resumes it.
experiment: fig10                  # config/experiments/fig10.yaml as committed, as for the registered run:
set: {}                            # matched compliance, rigid twins, no amplitude floor
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19,
        20, 21, 22, 23, 24, 25, 26, 27, 28, 29]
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
run_root: runs/issue21_fig10       # per-trial traces (not committed)
