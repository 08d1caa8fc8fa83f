"""Experiment grids: the paper's evaluation (tasks x methods x seeds) as one command.

`grid.py` (settings and cell layout), `cell.py` (one cell: plan, train, evaluate, in child
processes), `runner.py` (local and Ray executors), `report.py` (Table 1, IQM, learning curves).
docs/experiments.md.
"""
