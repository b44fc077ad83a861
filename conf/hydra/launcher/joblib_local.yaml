# Local parallel sweeps: python -m irlbench.run -m hydra/launcher=joblib_local hydra.launcher.n_jobs=N
# Each job is its own process with one torch thread and DummyVecEnv (SubprocVecEnv loses on few cores).
defaults:
  - joblib
n_jobs: 2              # parallel jobs; use at most the number of physical cores
backend: loky
