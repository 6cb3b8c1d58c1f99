"""wavetime — car-following stochasticity from wave travel time.

A reproducible implementation of Tian, Zhu, Chen, Jiang, Wang & Gao, "Car following
behavioral stochasticity analysis and modelling: Perspective from wave travel time".
One module per concept:

``io``      readers of raw trajectories into the canonical tidy table
``meta``    deterministic Parquet/PNG writers, config hashing, atomic writes
``errors``  the user-facing input error and the script guard
``checks``  the argument checks every estimator uses (arrays, pairs, seeds, counts)
``results`` the estimators' result dataclasses and the output tables built from them
``ga``      the genetic algorithm (generic, vectorised over the population)
``newell``  Newell's car-following model and its calibration (eq. 1-3, 6)
``wave``    wave travel time and its rate (eq. 4-5, Fig. 1)
``stats``   ADF tests and the Vasicek MLE (eq. 7-16), Tables 1-2
``model``   the stochastic Newell model (eq. 17-20) and its simulations
``ssa``     the SSA-type comparison model (section 7)
``plots``   the paper's figures
"""

__version__ = "0.1.0"
