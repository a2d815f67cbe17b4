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


def b_verdict(value, err, paper):
    """The rule comparing a fitted b = value ± err with the paper's, fixed before any
    fit was looked at (test paper.b_exponents; the report states its verdicts):
    returns (inside, informative, half_width). Inside: within max(2 err, 25 % of the
    paper's value). Informative: 2 err no wider than the paper's value, else the
    interval cannot tell b from 0 or from twice the paper's b."""
    half = max(2 * err, 0.25 * paper)
    return abs(value - paper) <= half, 2 * err <= paper, half
