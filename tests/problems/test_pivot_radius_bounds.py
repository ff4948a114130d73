"""Problem files with pendulums tuned by their pivot radius: the order cap over the design
box (the per-design check of the same rule is in tests/test_cpva.py)."""

from __future__ import annotations

import textwrap

import pytest

from tvaopt.errors import InputError
from tvaopt.problems import load_problem


def test_a_problem_whose_pivot_radius_bounds_allow_an_order_above_the_cap_is_refused(
        tmp_path):
    """The problem file's check of the order cap sqrt(R / r) <= 20 over the design box
    (largest R over the smallest r), at load time, before any design is evaluated; a box
    within it loads."""
    def problem(R_upper: float) -> str:
        return textwrap.dedent(f"""
            version = 1
            name = "pivot"
            kind = "prescribed"
            objectives = ["std_Tg"]
            [model]
            name = "pivot"
            engine = "h"
            [[model.inertias]]
            name = "h"
            J = 1.0
            [[model.couplings]]
            name = "Tg"
            between = ["h", "drive"]
            k = 1e4
            c = 1.0
            [[model.pendulums]]
            name = "p"
            on = "h"
            mass = 0.5
            R = "Rp"
            r = "rp"
            c = 0.0
            [[variables]]
            name = "Rp"
            unit = "m"
            lower = 0.1
            upper = {R_upper}
            [[variables]]
            name = "rp"
            unit = "m"
            lower = 0.01
            upper = 0.03
            """)
    ok, bad = tmp_path / "ok.toml", tmp_path / "bad.toml"
    ok.write_text(problem(4.0))  # R / r at most 400: order 20
    bad.write_text(problem(4.2))
    assert load_problem(ok, speed=1200).n_var == 2
    with pytest.raises(InputError, match=r"upper bound of Rp = 4\.2 .*reaches 20\.49 with "
                                         r"r = 0\.01 m"):
        load_problem(bad, speed=1200)
