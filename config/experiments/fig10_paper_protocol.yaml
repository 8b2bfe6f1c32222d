# Fig. 10 on the paper's protocol (Section VI, Fig. 3b): one peg board for every trial, five
# trials that differ only in the start pose's jitter. EXPLORATORY, written before its run: with
# five pairs the smallest two-sided p of the exact signed-rank test is 2/32 = 0.0625, so no link
# can be decided at 0.05; the tables are reported beside the registered 30-layout run
# (fig10_preregistered.yaml), as the issue asks, not as a test of anything.
# `experiment preregistered run --registration fig10_paper_protocol --output
# docs/results/paper_protocol` runs or resumes it.
experiment: fig10                  # config/experiments/fig10.yaml, as for the registered run,
set: {board: {seed: 2300}}         # with one board (seed 2300) for every trial
# Start-pose seeds no run has used (development 100-199, docs/results 0-29, the sweeps 0-9,
# the physics-rate run 2101-2105, the registered run 2201-2230); the board's 2300 neither.
seeds: [2301, 2302, 2303, 2304, 2305]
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
run_root: runs/paper_protocol     # per-trial traces (not committed)
