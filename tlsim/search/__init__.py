"""Search for the failures nobody wrote: Optuna over one case's parameters, minimising a safety margin.

``python -m tlsim.search --case CASE.yaml --space SPACE.yaml --trials N`` runs the case with
sampled parameters (:mod:`tlsim.search.space`), each trial an episode judged like a suite case,
and minimises the space's margin (:mod:`tlsim.judge.margins`; below 0 is a violation). Each
failure found is reduced and written as a regression case (:mod:`tlsim.search.reduce`); the study
lives in SQLite under ``--out`` so an interrupted search resumes; ``report.html`` shows it all.
"""
