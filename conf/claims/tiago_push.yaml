# The paper's statements that the TIAGo++ push task (env tiago_push, issue 29) can check, and the rule that
# checks each, committed before the first push job ran. Schema and rule kinds: irlbench/report/claims.py.
# The report computes every verdict (section "The paper's claims"); none is written by hand anywhere.
# `quote`: the paper's own sentence, verbatim ("..." marks a cut), with its section in `figure`.
# Why this task: the paper's future work (Sec. 6) is "Future work will extend validation to robotic tasks
# involving contact and more complex dynamics, ...": push is a contact task, two-staged (behind the cube,
# then to the goal), with more state than reach. The paper states no result on it; what it says in general
# of TEXB, EXBAL and TW-CIRL is checked here as on reach, with the same rules (conf/claims/tiago_reach.yaml).
# Not here: Sec. 4.3's curve statements and "On TIAGo Reach, EXBAL-IRL and GAIL exhibit faster initial
# convergence ..." (Sec. 5) are stated of reach's Figure 5 alone.
# Labels (the comparison of issue 29, item 6): `exbal` is EXBAL on push's task features (its default, features
# auto, where the env declares them), `exbal[features=raw]` on the raw states; `texb` TEXB on the raw states,
# `texb[features=task]` on the task features; gail, twcirl; the oracle is a reference and never competes.
claims:
  # The paper's central claim, where hand-made features are not the whole answer. TEXB on the raw states
  # against the best (highest final IQM) of the methods on the task features. Competitive: the two final IQM
  # intervals overlap (or TEXB's lies above), the interval each method carries in the report; P(improvement)'s
  # interval at 5 vs 5 runs rests on 25 pairs only.
  - id: no-manual-features
    figure: Sec. 5 (Discussion)
    quote: 'Overall, the experiments indicate that TEXB-IRL eliminates the dependence on manual features while maintaining competitive performance, ...'
    kind: competitive
    quantity: final_iqm
    subject: texb
    against: [exbal, 'texb[features=task]']
  # On the same raw states, EXBAL's linear features against TEXB's learned ranking: TEXB's final IQM interval
  # above EXBAL's.
  - id: exbal-raw-does-not-scale
    figure: Sec. 1 (Introduction)
    quote: 'However, its dependence on linear feature representations limits scalability to higher-dimensional observations.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: ['exbal[features=raw]']
  # TEXB's final IQM interval above TW-CIRL's (the binary-success method); push's goals vary per episode.
  - id: ordinal-over-binary
    figure: Sec. 5 (Discussion)
    quote: 'Furthermore, the weaker behavior of TW-CIRL suggests that modeling progress through ordinal relations between states is more robust than binary success/failure episode supervision, especially in scenarios with variable goals.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: [twcirl]
