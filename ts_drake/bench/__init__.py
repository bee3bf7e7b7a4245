"""The benchmark harness: the paper's protocol run as independent trials, and its report.

    protocol.py   which (template, method, trial) make a suite; the paper's own numbers
    worker.py     one trial in its own process: metrics row and driven path
    executors.py  local worker processes or Ray tasks
    store.py      the results folder: one record per trial, written atomically; results.csv
    stats.py      confidence intervals and Welch t-tests
    report.py     summary.md, stats.md and the plots
    perf.py       the performance benchmark (per-stage time, real-time factor, growth along 100 m)
"""
