"""The regression suite of red-light violations: ``python -m tlsim.suite``.

A catalogue of seeded cases (YAML under ``tests/regression/``), each a scene plus overrides, an
agent, a perception and an expected outcome. The runner runs them in isolated processes, each
within a wall-clock limit (or on a Ray cluster), writes each result as it finishes (an interrupted run resumes), compares against
the committed baseline and writes JUnit XML, ``report.md`` and ``report.html``.

Modules: :mod:`~tlsim.suite.case` (case schema), :mod:`~tlsim.suite.select` (``--filter``),
:mod:`~tlsim.suite.scenario` and :mod:`~tlsim.suite.worker` (one case in one process),
:mod:`~tlsim.suite.checks` (does the episode exercise what the case says),
:mod:`~tlsim.suite.backends` (inline, local, Ray), :mod:`~tlsim.suite.jobs` (a case's limit, log
and ``error`` result), :mod:`~tlsim.suite.pool` (isolated local workers with timeouts),
:mod:`~tlsim.suite.ray_backend` (the same on Ray, with a retry on a lost worker),
:mod:`~tlsim.suite.repeat` (``--repeat``), :mod:`~tlsim.suite.baseline`,
:mod:`~tlsim.suite.report`, :mod:`~tlsim.suite.runner`.
"""
