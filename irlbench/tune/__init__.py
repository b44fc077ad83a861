"""Hyperparameter tuning with an equal budget for every method (Optuna, driven directly).

``python -m irlbench.tune`` runs (or resumes, or joins) one Optuna study per env and method on the
Hydra config of ``irlbench.run`` plus ``conf/tune.yaml``; ``python -m irlbench.tune.export`` writes
the best trial as ``conf/method/tuned/<env>/<method>.yaml`` and a study summary.

Optuna is driven directly, not through ``hydra-optuna-sweeper``: its latest release (1.3.0) pins
``optuna<3``, without the RDB heartbeat, ``RetryHeartbeatStaleTrialCallback`` and the current samplers.

Modules: ``schema`` (TuneConfig, search-space entries, ConfigStore), ``space`` (suggesting and
checking a space), ``budget`` (the equal trial budget across processes), ``objective`` (one trial:
jobs on the tuning seeds -> mean normalized score), ``study`` (storage, settings, the run),
``export`` and ``summary`` (tuned configs and reports).
"""
