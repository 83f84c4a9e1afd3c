"""The regression suite of red-light violations: ``python -m tlsim.suite``.

A catalogue of seeded cases (YAML under ``tests/regression/``), each a scene plus overrides, an
agent, a perception and an expected outcome. The runner runs them in parallel processes (or on a
Ray cluster), writes each result as it finishes (an interrupted run resumes), compares against
the committed baseline and writes JUnit XML, ``report.md`` and ``report.html``.

Modules: :mod:`~tlsim.suite.case` (case schema), :mod:`~tlsim.suite.select` (``--filter``),
:mod:`~tlsim.suite.scenario` and :mod:`~tlsim.suite.worker` (one case in one process),
:mod:`~tlsim.suite.checks` (does the episode exercise what the case says),
:mod:`~tlsim.suite.backends` (local and Ray), :mod:`~tlsim.suite.baseline`,
:mod:`~tlsim.suite.report`, :mod:`~tlsim.suite.runner`.
"""
