# @package method
# GAIL in experiment halfcheetah: the discriminator settings of imitation's tuned config for seals/HalfCheetah-v1
# (imitation/scripts/config/tuned_hps/gail_seals_half_cheetah_best_hp_eval.json; docs/halfcheetah.md maps every
# field). Composed over conf/method/gail.yaml wherever method=gail meets experiment=halfcheetah (Hydra's
# specialization: conf/config.yaml's `method_experiment` entry), so these are that job's defaults and make no label
# of their own. The published discriminator is D(s, a): `method.use_action=true`, labelled gail[use_action=true]
# (conf/claims/halfcheetah.yaml); the default stays the benchmark's state-only D(s), labelled gail.
demo_batch_size: 8192         # algorithm_kwargs.demo_batch_size: needs at least 8,192 expert transitions (9 episodes)
n_disc_updates_per_round: 8   # algorithm_kwargs.n_disc_updates_per_round, after each 4,096-step rollout
gen_replay_buffer_capacity: 512  # algorithm_kwargs.gen_replay_buffer_capacity: the rollout's last 512 of 4,096
disc_learning_rate: 1.0e-3    # not in the file: imitation's default, torch's Adam default
hidden_size: 32               # reward.net_kwargs: BasicRewardNet's default hid_sizes (32, 32)
n_hidden: 2
