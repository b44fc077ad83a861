# The paper's statements on Pendulum-v1 (Sec. 4.2 with its Figures 3 and 4, and the Discussion, Sec. 5) and
# the rule that checks each. Schema and rule kinds: irlbench/report/claims.py. Quantities come from the
# report's curve statistics (per job, normalized score with the job's own expert and random levels), its
# final IQM or its reward recovery; the learned-reward methods of each variant set (defaults, tuned) are
# compared, references excluded. The report computes every verdict (section "The paper's claims"); none is
# written by hand anywhere.
# `quote`: the paper's own sentence, verbatim ("..." marks a cut), with its section or figure in `figure`.
# The paper spells the method "TEXTB-IRL" in parts of Sec. 4; the quotes keep its spelling.
# A statement about one method's own behaviour is judged against the methods the paper's text contrasts it
# with (`methods`), never against a method the text says shows it too: Sec. 4.2 orders the speeds GAIL,
# TEXB, EXBAL and says nothing of TW-CIRL's; it gives TW-CIRL "consistently high variance" as well as GAIL.
# Not ruled here: "eliminates the dependence on manual features while maintaining competitive performance"
# (Sec. 5) compares TEXB on raw states with a method on task features; Pendulum's task features are its
# observation (irlbench/envs/pendulum.py, PendulumTaskFeatures), so there is nothing to compare.
claims:
  - id: all-converge
    figure: Sec. 4.2, Figure 3
    # Read per step: the only reading under which [-1, -2] is a converged Pendulum reward (an episode of
    # 200 steps at -1..-2 returns -200..-400).
    quote: 'All four methods converge to the $[-1, -2]$ range by the end of training, differing mainly in sample efficiency and stability.'
    kind: all_within
    quantity: final_reward_per_step
    range: [-2.0, -1.0]
  - id: gail-fastest
    figure: Sec. 4.2, Figure 3
    quote: 'GAIL converges fastest, though with wide variance across seeds.'
    quantity: steps_to_threshold
    subject: gail
    more: lower
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: gail-wide-variance
    figure: Sec. 4.2, Figure 3
    quote: 'GAIL converges fastest, though with wide variance across seeds.'
    # against TEXB's "progressively reduced variance" and EXBAL's "low variance"; TW-CIRL's is "consistently high"
    quantity: final_score_std
    subject: gail
    methods: [gail, texb, exbal]
    more: higher
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: texb-close-behind
    figure: Sec. 4.2, Figure 3
    quote: 'TEXTB-IRL follows closely, stabilizing with progressively reduced variance.'
    # second in the speed order the text gives (GAIL, TEXB, EXBAL)
    quantity: steps_to_threshold
    subject: texb
    methods: [gail, texb, exbal]
    more: lower
    confirmed: {rank: 2}
    contradicted: [ranks_last]
  - id: exbal-slower
    figure: Sec. 4.2, Figure 3
    quote: 'EXBAL-IRL converges more slowly from an initial range of -6 to -8 , reaching comparable performance with low variance.'
    # more slowly than the two the text names before it, GAIL and TEXB
    quantity: steps_to_threshold
    subject: exbal
    methods: [gail, texb, exbal]
    more: higher
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: exbal-low-variance
    figure: Sec. 4.2, Figure 3
    quote: 'EXBAL-IRL converges more slowly from an initial range of -6 to -8 , reaching comparable performance with low variance.'
    quantity: final_score_std
    subject: exbal
    more: lower
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  - id: twcirl-oscillates
    figure: Sec. 4.2, Figure 3
    quote: 'TW-CIRL reaches similar final performance but exhibits pronounced oscillations and consistently high variance, reflecting unstable optimization under binary episode-success supervision.'
    quantity: late_drops
    subject: twcirl
    more: higher
    confirmed: {rank: 1}
    contradicted: [ranks_last]
  # Figure 4's landscapes, each normalized linearly to [0, 1] per panel: two panels look alike where the two
  # rewards agree up to a positive affine map over the (theta, theta_dot) plane. That is what the EPIC distance
  # on the coverage states measures (the Pearson distance over Pendulum's uniform grid of that plane, the
  # figure's own axes; 0: equal up to a positive affine map). Spearman would also forgive any monotone
  # distortion, which the linear colour scale shows.
  - id: texb-closest-landscape
    figure: Sec. 4.2, Figure 4
    quote: 'TEXB-IRL recovers the closest qualitative structure: high reward concentrates near $\theta \approx 0$ and propagates along the expert trajectory envelope, ...'
    quantity: reward_recovery_epic
    subject: texb
    more: lower
    confirmed: {rank: 1}
    contradicted: [ranks_last, beaten_beyond_spread]
  - id: twcirl-least-coherent
    figure: Sec. 4.2, Figure 4
    quote: 'TW-CIRL shows the least coherent landscape, with the high-reward region displaced away from the upright configuration.'
    quantity: reward_recovery_epic
    subject: twcirl
    more: higher
    confirmed: {rank: 1}
    contradicted: [ranks_last, beaten_beyond_spread]
  # "More robust" read as what the sentence infers it from, TW-CIRL's weaker results: TEXB's final IQM
  # interval above TW-CIRL's. Pendulum has a fixed goal, TIAGo variable ones: "especially in scenarios with
  # variable goals" is read by putting this env's verdict beside TIAGo's.
  - id: ordinal-over-binary
    figure: Sec. 5 (Discussion)
    quote: 'Furthermore, the weaker behavior of TW-CIRL suggests that modeling progress through ordinal relations between states is more robust than binary success/failure episode supervision, especially in scenarios with variable goals.'
    kind: outperforms
    quantity: final_iqm
    subject: texb
    against: [twcirl]
