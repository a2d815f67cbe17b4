"""What Dong & Trulsson (arXiv 1701.06934, ../shared/paper.tex) state, in one place.

The report (scripts/report.py) and the tests that hold our fits to the paper
(tests/paper/) read these; no other file types them. Each constant cites where the
paper says it. Literature values for 2D disks are kept apart (LITERATURE): they
are not the paper's claims, only the context a reader compares with.
"""

# Eq. 3 and the text after it: the exponents of the combination laws
# phic(chi) = phic_f chi^b + phic_nf (1 - chi^b), and the same form for k and m.
B_EXPONENTS = {"b_phic": 2.0, "b_k": 0.4, "b_m": 2.2}

# Section II (Model): "k_n/P ~ 2000", the stiffness relative to the confining stress.
KN_OVER_P = 2000.0

# Section IV (constant f_cl/(gammadot eta0 d)): phi falls while P rises (a negative
# dynamic compressibility, a cusp in eta(phi)) for f_cl/(gammadot eta0 d) >~ 300,
# and never along a constant f_cl/(P d) curve.
NEGATIVE_COMPRESSIBILITY_FCL_GD = 300.0

# Not the paper's: jamming points of 2D disks in the literature
# (../shared/REFERENCE.md), the context for our phic_f and phic_nf.
LITERATURE = {"phic_nf": "≈ 0.84", "phic_f": "≈ 0.77–0.81"}
LITERATURE_DETAIL = {"phic_nf": "≈ 0.84 (frictionless)", "phic_f": "≈ 0.77–0.81 (μ ≈ 0.4–1)"}


import math

# How our b is compared with the paper's, fixed before the low-J data exist (issue 20):
# the paper's own estimator (Eq. 2 per chi_f group, then phic, k and m each fitted to
# Eq. 3: our two-stage fit), its 95 % interval (profile likelihood where the fit has
# it: b's likelihood is not Gaussian when b is weakly determined), and an interval no
# wider than half the paper's value on each side, else the comparison "cannot tell".
INTERVAL_SIGMAS = 1.959964  # two-sided 95 % of a normal distribution
MAX_HALF_WIDTH = 0.5  # of the paper's value


def b_verdict(value, err, paper):
    """(verdict, low, high) for a fitted b = value ± err against the paper's b, on
    the Gaussian 95 % interval value ± 1.96 err (for fits without a profile
    interval; b_interval_verdict gives the rule)."""
    half = INTERVAL_SIGMAS * err
    return b_interval_verdict(value - half, value + half, paper)


def b_interval_verdict(low, high, paper):
    """(verdict, low, high) for a 95 % interval [low, high] of b against the paper's
    b: "cannot tell" when the interval is unbounded on a side (None) or its
    half-width exceeds 50 % of the paper's value (it could not tell b from half or
    1.5 times the paper's), else "agrees" when it contains the paper's value and
    "differs" when it does not."""
    if low is None or high is None or (high - low) / 2 > MAX_HALF_WIDTH * paper:
        return "cannot tell", low, high
    return ("agrees" if low <= paper <= high else "differs"), low, high


def b_interval(law):
    """(low, high, kind) of a two-stage combination law in FIT.json: the 95 %
    profile-likelihood interval where the fitter computed it (None for a side
    unbounded within [1e-3, 1e3]), else value ± 1.96 err."""
    prof = law.get("b_profile_95")
    if prof is not None:
        return prof.get("low"), prof.get("high"), "profile likelihood"
    b = law["b"]
    return b["value"] - INTERVAL_SIGMAS * b["err"], b["value"] + INTERVAL_SIGMAS * b["err"], "±1.96 σ"


def binomial_quantile(n, p, q):
    """Smallest k with P(X <= k) >= q for X ~ Binomial(n, p)."""
    cdf = 0.0
    for k in range(n + 1):
        cdf += math.comb(n, k) * p**k * (1 - p) ** (n - k)
        if cdf >= q:
            return k
    return n


# Data against a model with honest errors: about 95.45 % of points within 2 sigma. The
# count of n that are is compared with the 1 % quantile of Binomial(n, 0.9545) (the
# rule of the test paper.d_family_data; the report's claims table uses it too).
WITHIN_2SIGMA = 0.9545
WITHIN_QUANTILE = 0.01


def within_errors_verdict(within, n):
    """"agrees" when `within` of `n` points within 2 sigma is no fewer than honest errors
    would give in 99 % of cases, "differs" otherwise, "cannot tell" without points."""
    if n <= 0:
        return "cannot tell"
    return "agrees" if within >= binomial_quantile(n, WITHIN_2SIGMA, WITHIN_QUANTILE) else "differs"
