# seals/HalfCheetah-v1 has no scripted expert: the demonstrations are the deterministic episodes of the expert trained
# here and chosen by docs/halfcheetah.md's rule, fixed before it ran (of one training's checkpoints, the one nearest
# imitation's published expert, 1,675.8), committed with its record in reports/data/halfcheetah-expert. The path is
# relative to the repository root, where the project's commands run; demos.path=<file> needs demos.expert=null.
defaults:
  - demos_config
  - _self_
n_trajectories: 10  # 10,000 transitions: GAIL's published discriminator batch takes 8,192 a step
recording_seed: 0  # every seed trains on one fixed set of the expert's episodes, as imitation's benchmark does
expert: reports/data/halfcheetah-expert/expert.zip
