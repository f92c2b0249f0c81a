"""A topology nobody hard-coded derives from a spec written here, with no code change.

The car: full8 plus a front passenger seat on the right, mirror image of the
driver's. Reference: by the car's left/right mirror symmetry the passenger
seat's stiffness column is the driver's with the roll arm negated, and the two
seats do not couple directly.
"""

import sympy as sp

from fullcar.derive.lagrange import derive
from fullcar.derive.spec import model_path, parse_spec

PASSENGER = '''
[[parameters]]
name = "m9"
kind = "mass"
description = "mass of passenger seat and passenger"

[[parameters]]
name = "k10"
kind = "stiffness"

[[parameters]]
name = "c10"
kind = "damping"

[[coordinates]]
name = "y9"
kind = "translation"

[[bodies]]
name = "passenger_seat"
mass = "m9"
heave = "y9"

[[elements]]
name = "passenger_cushion"
role = "seat"
upper = "passenger_seat"
lower = "body.passenger_mount"
stiffness = "k10"
damping = "c10"
'''


def test_two_seat_full_car_derives_without_code_change():
    text = model_path("full8").read_text().replace('name = "full8"', 'name = "full9"')
    text = text.replace('[[bodies.points]]\nname = "seat_mount"',
                        '[[bodies.points]]\nname = "passenger_mount"\nx = "-L4"\ny = "-L3"\n\n[[bodies.points]]\nname = "seat_mount"')
    d = derive(parse_spec(text + PASSENGER, source="full9"))
    assert d.coordinates == [f"y{i}" for i in range(1, 10)]
    assert d.M.shape == (9, 9) and d.M[8, 8] == d.spec.symbol("m9")
    L3, L4, k9, k10 = (d.spec.symbol(n) for n in ("L3", "L4", "k9", "k10"))
    driver = d.K[:, 7]
    passenger = d.K[:, 8]
    mirrored = driver.subs(k9, k10)
    mirrored[5] = -mirrored[5]  # roll arm changes sign
    mirrored[7], mirrored[8] = 0, k10
    assert (passenger - mirrored).expand().is_zero_matrix
    assert d.K[7, 8] == 0 and d.C[7, 8] == 0
    assert sp.expand(d.K[4, 4] - d.K[4, 4].subs(k10, 0)) == k10
    assert (d.K - d.K.T).is_zero_matrix
