# The paper's statements on the TIAGo reach task (Sec. 4.3 with its Figure 5, and the Discussion, Sec. 5)
# and the rule that checks each. Schema and rule kinds: irlbench/report/claims.py. Quantities come from the
# report's curve statistics (per job, normalized score with the job's own expert and random levels) or its
# final IQM; the learned-reward methods of each variant set are compared, references excluded, and the
# named kinds compare labels across sets (`exbal[features=raw]`). The report computes every verdict
# (section "The paper's claims"); none is written by hand anywhere.
# `quote`: the paper's own sentence, verbatim ("..." marks a cut), with its section or figure in `figure`.
# A statement about one method's own behaviour is judged against the methods the paper's text contrasts it
# with (`methods`), never against a method the text says shows it too: EXBAL is "similarly" stable as GAIL;
# TW-CIRL's early degradation is "steeper" than TEXB's drop.
# `exbal` is EXBAL on reach's task features (its default here, features auto); `exbal[features=raw]` on the
# raw states; `texb` TEXB on the raw states, `texb[features=task]` on the task features.
claims:
  - id: exbal-best-early
    figure: Sec. 4.3, Figure 5
    quote: 'EXBAL-IRL achieves the best initial performance, owing to its handcrafted features that provide an immediately informative reward signal and enable stable optimization from the beginning of training.'
    quantity: early_score
    subject: exbal
    more: higher
    confirmed: {rank: 1}
    contradicted: [beaten_beyond_spread]
  - id: gail-stable
    figure: Sec. 4.3, Figure 5
    quote: 'GAIL exhibits similarly stable behavior, converging with low variance across seeds.'
    quantity: late_drops
    subject: gail
    methods: [gail, texb, twcirl]
    more: lower
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: gail-low-variance
    figure: Sec. 4.3, Figure 5
    quote: 'GAIL exhibits similarly stable behavior, converging with low variance across seeds.'
    quantity: final_score_std
    subject: gail
    more: lower
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: texb-dips-early
    figure: Sec. 4.3, Figure 5
    quote: 'TEXB-IRL undergoes an initial performance drop as the reward model bootstraps from interaction data, ...'
    quantity: early_dip
    subject: texb
    methods: [texb, exbal, gail]
    more: higher
    confirmed: {rank: 1, at_least: 0.05}
    contradicted: [misses_at_least]
  - id: texb-then-matches
    figure: Sec. 4.3, Figure 5
    quote: '... but progressively recovers and ultimately matches the final performance of EXBAL-IRL and GAIL.'
    kind: matches
    quantity: final_iqm
    subject: texb
    methods: [texb, exbal, gail]
  - id: twcirl-degrades
    figure: Sec. 4.3, Figure 5
    quote: 'In contrast, TW-CIRL shows a steeper degradation during early training and only partial recovery, ...'
    quantity: largest_fall
    subject: twcirl
    more: higher
    confirmed: {rank: 1, at_least: 0.1}
    contradicted: [misses_at_least]
  - id: twcirl-partly-recovers
    figure: Sec. 4.3, Figure 5
    quote: '... and only partial recovery, stabilizing at a lower performance level for the remainder of training.'
    quantity: final_below_peak
    subject: twcirl
    more: higher
    confirmed: {rank: 1, at_least: 0.05, below_own: largest_fall}
    contradicted: [misses_at_least]
  # Early scores (at a quarter of the budget), as exbal-best-early: both above TEXB's.
  - id: exbal-gail-faster-start
    figure: Sec. 5 (Discussion)
    quote: 'On TIAGo Reach, EXBAL-IRL and GAIL exhibit faster initial convergence thanks to structured signals available from the start via handcrafted features and adversarial training, respectively.'
    kind: exceeds
    quantity: early_score
    subjects: [exbal, gail]
    against: [texb]
    more: higher
  # The paper's central claim. TEXB on the raw states against the best (highest final IQM) of the methods on
  # the task features. Competitive: the two final IQM intervals overlap (or TEXB's lies above), the interval
  # each method carries in the report; P(improvement)'s interval at 5 vs 5 runs rests on 25 pairs only.
  - id: no-manual-features
    figure: Sec. 5 (Discussion)
    quote: 'Overall, the experiments indicate that TEXB-IRL eliminates the dependence on manual features while maintaining competitive performance, ...'
    kind: competitive
    quantity: final_iqm
    subject: texb
    against: [exbal, 'texb[features=task]']
  # On the same raw states, EXBAL's linear features against TEXB's learned ranking.
  - id: exbal-raw-does-not-scale
    figure: Sec. 1 (Introduction)
    quote: 'However, its dependence on linear feature representations limits scalability to higher-dimensional observations.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: ['exbal[features=raw]']
  # As on Pendulum (conf/claims/pendulum.yaml): TEXB's final IQM interval above TW-CIRL's. Reach's targets
  # vary per episode: the "variable goals" the sentence names.
  - id: ordinal-over-binary
    figure: Sec. 5 (Discussion)
    quote: 'Furthermore, the weaker behavior of TW-CIRL suggests that modeling progress through ordinal relations between states is more robust than binary success/failure episode supervision, especially in scenarios with variable goals.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: [twcirl]
