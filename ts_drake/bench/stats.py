"""The statistics of the report: t-based confidence intervals, Welch's unequal-variance t-test, the paired
t-test of two methods run on the same seeds, and Spearman's rank correlation of two metrics."""

import numpy as np
from scipy import stats


def mean_ci(values, level=0.95):
    """(mean, low, high) of the mean's `level` confidence interval from Student's t; NaN bounds below 2 values."""
    x = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if x.size == 0:
        return np.nan, np.nan, np.nan
    mean = float(x.mean())
    if x.size < 2:
        return mean, np.nan, np.nan
    half = float(stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return mean, mean - half, mean + half


def welch(a, b):
    """(t, p) of Welch's two-sided t-test of equal means; NaN when either side has fewer than 2 values."""
    a = np.asarray([v for v in a if v is not None and np.isfinite(v)], dtype=float)
    b = np.asarray([v for v in b if v is not None and np.isfinite(v)], dtype=float)
    if a.size < 2 or b.size < 2:
        return np.nan, np.nan
    result = stats.ttest_ind(a, b, equal_var=False)
    return float(result.statistic), float(result.pvalue)


def _finite_pairs(a, b):
    """The pairs (a[i], b[i]) where both are finite numbers."""
    return [(x, y) for x, y in zip(a, b) if x is not None and y is not None and np.isfinite(x) and np.isfinite(y)]


def paired_t(a, b):
    """(mean of a - b, its 95 % interval low, high, t, p) of the paired two-sided t-test over the pairs (a[i],
    b[i]) where both are finite; NaN below 2 pairs."""
    pairs = _finite_pairs(a, b)
    d = np.array([x - y for x, y in pairs], dtype=float)
    mean, lo, hi = mean_ci(d)
    if d.size < 2 or d.std(ddof=1) <= 1e-12 * max(1.0, abs(mean)):  # no spread to test a difference against
        return mean, lo, hi, np.nan, np.nan
    result = stats.ttest_rel([x for x, _ in pairs], [y for _, y in pairs])
    return mean, lo, hi, float(result.statistic), float(result.pvalue)


def spearman(a, b):
    """(rho, p) of Spearman's rank correlation over the pairs (a[i], b[i]) where both are finite; NaN below 3
    pairs or when either side is constant."""
    pairs = _finite_pairs(a, b)
    if len(pairs) < 3 or len({x for x, _ in pairs}) < 2 or len({y for _, y in pairs}) < 2:
        return np.nan, np.nan
    result = stats.spearmanr([x for x, _ in pairs], [y for _, y in pairs])
    return float(result.statistic), float(result.pvalue)


def within_group_spearman(a, b, groups, permutations=10_000, seed=0):
    """(rho, p) of Spearman's correlation within groups (templates): each group's values are ranked on their own
    and centred on the group's mean rank, and rho is the correlation of the pooled centred ranks, so that a
    difference between the groups' levels adds nothing. p: the two-sided permutation test that shuffles b
    within each group (`permutations` draws from a generator seeded with `seed`, (1 + as extreme) / (1 + draws)).
    Triples with a missing value are left out, and so is a group where either side does not vary (it has no
    order to correlate). Returns (rho, p, the groups used); NaN when no group is left."""
    triples = [(x, y, g) for x, y, g in zip(a, b, groups)
               if x is not None and y is not None and np.isfinite(x) and np.isfinite(y)]
    ra, rb = [], []
    for g in dict.fromkeys(g for _, _, g in triples):
        xs = [x for x, _, h in triples if h == g]
        ys = [y for _, y, h in triples if h == g]
        if len(set(xs)) < 2 or len(set(ys)) < 2:
            continue
        for ranks, out in ((stats.rankdata(xs), ra), (stats.rankdata(ys), rb)):
            out.append(ranks - ranks.mean())
    if not ra:
        return np.nan, np.nan, 0

    x, y = np.concatenate(ra), np.concatenate(rb)
    norm = np.sqrt((x @ x) * (y @ y))  # a permutation within groups changes neither norm
    observed = float(x @ y / norm)
    rng = np.random.default_rng(seed)
    # Each draw permutes every group's centred ranks of b on their own (rows of one matrix per group).
    drawn = np.concatenate([rng.permuted(np.tile(r, (permutations, 1)), axis=1) for r in rb], axis=1)
    null = drawn @ x / norm
    p = (1 + int(np.sum(np.abs(null) >= abs(observed) - 1e-12))) / (1 + permutations)
    return observed, float(p), len(ra)
