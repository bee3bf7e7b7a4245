"""The benchmark harness: the paper's protocol run as independent trials, and its report.

    trials.py      a trial (method, template, seed) and its scenario
    protocol.py    which trials make a suite; the paper's own numbers
    worker.py      one trial in its own process: metrics row and driven path
    executors.py   local worker processes or Ray tasks
    store.py       the results folder: one record per trial, written atomically; results.csv
    rows.py        selecting results.csv's rows by suite, method and template
    stats.py       confidence intervals and Welch t-tests
    provenance.py  the command, commit and machine that head every report file
    plots.py       the confidence-interval charts and the path overlays
    report.py      summary.md, stats.md and the plots
    perf.py        the performance benchmark (per-stage time, real-time factor, growth along 100 m)
    perf_report.py its perf.md, perf.json and perf.png
"""
