"""Benchmarks and studies, kept out of the runtime packages (``flexair bench ...`` runs them).

``allocation`` (back-ends vs OSQP baselines on ``synthetic`` flight-like streams), ``model`` (one
model update, planar fast path vs the general path), ``controller`` (the control step, Q at its
rate vs every cycle), ``sim`` (real-time factor vs physics only) and ``integrator_study``
(``python -m flexair.bench.integrator_study``: which MuJoCo integrator, and why). Every speed is
printed beside a baseline measured in the same run.
"""
