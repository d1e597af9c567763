"""``excavate tune``: the paper's parameter-tuning procedures, automated (docs/tune.md).

* :mod:`excavate.tune.gains`: raise stiffness until PDS penetrates the hardest terrain without a
  P-stop, then damping until the scoop stops ringing on contact.
* :mod:`excavate.tune.limits`: RAIC cut-offs and scales from the P-stop loads (measured on the arm
  or given).
* :mod:`excavate.tune.primitives`: an Optuna (TPE) search of swivel, twist and dive parameters
  for volume under a P-stop-rate bound, resumable from its SQLite study.

Every tuning trial is a real run folder written by :func:`excavate.runner.run_experiment`.
"""
