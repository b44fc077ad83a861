# The external check on seals/HalfCheetah-v1 (env halfcheetah, a preset of the generic gym env; issue 30,
# item 5) and the paper's statements it can check, committed before the first HalfCheetah job ran. Schema and
# rule kinds: irlbench/report/claims.py. The report computes every verdict (section "The paper's claims");
# none is written by hand anywhere.
# `quote`: for the paper's statements, its own sentence, verbatim ("..." marks a cut), with its section in
# `figure`; for the external check, the row of the published table it is checked against.
# Not here: HalfCheetah has no success signal, so no TW-CIRL and no rule of TEXB against it; no task
# features, so no method on them and no "eliminates the dependence on manual features" rule; no coverage
# states, so no reward-recovery rule.
# Labels: `gail[use_action=true]` is GAIL with the state-action discriminator (method.use_action=true) on
# imitation's tuned config; `texb` TEXB on the raw states; EXBAL on the raw states is `exbal[features=raw]`,
# or `exbal` where run with its default (features auto: raw where an env declares no task features).
claims:
  # GAIL against imitation's published result: its table gives mean / std over 10 seeds of the final return
  # (normalized 0.963 / 0.019). Ours: 5 seeds, each job's final mean return, their mean with its 95 % Student-t
  # interval (a bootstrap's interval is too narrow at 5 runs). Agrees when the published mean lies inside our
  # interval widened on each side by their std over seeds: it allows for their seeds' spread and for what
  # differs between the two setups (our PPO and evaluation, our expert's demonstrations). Fewer than 5 of our
  # runs: too few runs.
  - id: gail-matches-published
    figure: imitation benchmark summary, GAIL table
    quote: 'seals/HalfCheetah-v1 | 1595.129 / 37.374 | 0.963 / 0.019 | 10'
    kind: published
    quantity: final_return
    subject: 'gail[use_action=true]'
    published:
      value: 1595.129
      spread: 37.374
      n: 10
      source: imitation docs/main-concepts/benchmark_summary.md at commit 85f01d45 of HumanCompatibleAI/imitation
      min_runs: 5
  # TEXB against GAIL (either discriminator, whichever ran): competitive where the two final IQM intervals
  # overlap or TEXB's lies above that of the best of them. The sentence's EXBAL-IRL is EXBAL on task features,
  # which HalfCheetah has none of.
  - id: texb-comparable-to-gail
    figure: Sec. 6 (Conclusions)
    quote: 'Although TEXB-IRL exhibits a slower initial adaptation phase than methods with explicit structural priors, it ultimately achieves performance comparable to EXBAL-IRL and GAIL, ...'
    kind: competitive
    quantity: final_iqm
    subject: texb
    against: ['gail[use_action=true]', gail]
  # On the same raw states, EXBAL's linear features against TEXB's learned ranking: TEXB's
  # final IQM interval above EXBAL's.
  - id: exbal-raw-does-not-scale
    figure: Sec. 1 (Introduction)
    quote: 'However, its dependence on linear feature representations limits scalability to higher-dimensional observations.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: ['exbal[features=raw]', exbal]
