"""Looking at runs: loading them (CSV or MCAP), metrics, plots, comparisons and Monte Carlo batches.

The batch tool runs :mod:`.batch_core`, a many-vehicles-at-once twin of the scalar
:func:`remus_mission.runner.run`, tested against it. matplotlib is imported only by
:mod:`.plots`, on first use.
"""
