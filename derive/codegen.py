"""Render the derivation of each model into a plain NumPy module (``generated/<model>.py``).

All logic lives here; the template only places what this module computes.
The numeric structure comes straight from the derivation:

    M q̈ = −K q − C q̇ + F u + K_r r + C_r ṙ,  K = Wᵀ diag(k) W,  C = Wᵀ diag(c) W,
    F = Wᵀ S_u,  K_r = −Wᵀ diag(k) E,  C_r = −Wᵀ diag(c) E,

with W = ∂Δ/∂q and E = ∂Δ/∂r the element kinematics and S_u the actuator
selection. The lower half of [A | B | G] is therefore M⁻¹ Wᵀ Y with
Y = [−diag(k)W, −diag(c)W, S_u, −diag(k)E, −diag(c)E]: the scalar builder makes
it from a handful of "atoms" (the distinct entries of Wᵀ divided by the
masses and of Y, from common-subexpression-eliminated straight-line code,
packed as float64 bytes) with two gathers and one small matrix product. The
batch builder evaluates (1/M_ii)·(WᵀY)_ij, the distinct entries of WᵀY as
CSE'd array expressions over cache-sized chunks of sets, each non-zero entry
written into a contiguous plane by one ufunc, and places the planes into the
output block by block. The scalar output rows [C | D | D_road] are a constant
template, the accelerations' rows of [A | B | G], and the products ±a_p·a_q of
two atoms (one gather of each, one scatter). The batched output rows take the element kinematics W and the
coefficients k, c the same way (their non-zero entries as CSE'd array
expressions over all N sets), then one vectorised assignment per output.

Output is deterministic: no timestamps, sorted nothing that the spec orders,
and the header names the command, the spec's hash and the versions.
"""

from __future__ import annotations

import hashlib
import importlib.util
from importlib import resources
from pathlib import Path

import jinja2
import sympy as sp

from fullcar.errors import ExecutionError

from .lagrange import Derivation, derive
from .metadata import structure
from .quoting import comment_text, docstring_text, literal
from .spec import ModelSpec

__all__ = ["GENERATOR_VERSION", "GENERATED_DIR", "render_model", "render_index"]

#: Bumped whenever the template or this module changes what is generated.
GENERATOR_VERSION = "10"
#: The header line that :func:`seal` replaces by the hash of the module below it.
MODULE_HASH_LINE = "# module sha256: (to be sealed)"
#: The folder of the ``fullcar.generated`` package, wherever it is installed
#: (``generated/`` in a source checkout).
GENERATED_DIR = Path(importlib.util.find_spec("fullcar.generated").origin).parent
TEMPLATES_DIR = Path(str(resources.files(__package__) / "templates"))
#: Batch sets per chunk of the arithmetic (measured best of 1024..8192 for full8,
#: benchmarks/): large enough to amortise the ~200 NumPy calls per chunk, small
#: enough for its planes to stay in cache.
BATCH_CHUNK = 4096
#: Sets per block of the scatter into the output (measured best of 256..1024):
#: a block of the output in cache while its entries are written.
BATCH_BLOCK = 512
#: Floats per ``struct.pack`` call of the atoms: CPython compiles a call with more arguments
#: than this (its STACK_USE_GUIDELINE) into a list built item by item and a call with ``*args``.
PACK_ARGUMENTS = 30

_ALLOWED = (sp.Add, sp.Mul, sp.Pow, sp.Symbol, sp.Rational)


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES_DIR)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    # Spec text reaches the module only through these (see quoting.py).
    env.filters.update(py=literal, docstring=docstring_text, comment=comment_text)
    return env


_METADATA_COMMENTS = {
    "PARAMETER_KINDS": 'Kind of each parameter: "mass", "inertia", "stiffness", "damping" or "length".',
    "PARAMETER_RANGES": 'The values each parameter may take: "positive" (> 0), "non-negative" (>= 0) or "any".',
    "COORDINATE_KINDS": 'Kind of each coordinate: "translation" (m, positive up) or "rotation" (rad).',
    "BODIES": "Each body's heave/roll/pitch coordinates, mass and inertia parameters (None: not a bare "
              "parameter) and named points.",
    "CORNERS": "One per road input: road input, wheel coordinate and body, tyre and suspension elements, "
               "actuator, and the body and point (None: its centre of mass) the corner carries.",
    "SEATS": "Each seated mass: its body and coordinate, cushion element, carrying body and mount point.",
    "ELEMENT_PARAMETERS": "The stiffness and damping parameter of each element (None: absent or not a bare "
                          "parameter) and its spring's and damper's motion ratios; a bar's is its torsion stiffness.",
    "LENGTHS": "Each length parameter's role and the point offsets it sets: (point, axis, coefficient), "
               "offset = coefficient * parameter (coefficient None: not that simple).",
}


def _range_check(values: list[str], op: str) -> str:
    """Source of the test that every one of ``values`` is ``op`` 0 (empty for no values).

    A chain of comparisons, not min(): inside an ``if`` CPython specialises
    each float comparison, which measured ~3x cheaper than one min() call.
    """
    return " and ".join(f"{v} {op} 0.0" for v in values)


def _range_test(positive: list[int], non_negative: list[int], value) -> str:
    """Source of the test that the parameters at ``positive`` are > 0 and those at ``non_negative`` >= 0.

    ``value(i)``: the source of parameter i's value. "True" when no parameter is ruled.
    """
    return " and ".join(filter(None, [_range_check([value(i) for i in positive], ">"),
                                      _range_check([value(i) for i in non_negative], ">=")])) or "True"


def _block(value) -> str:
    """A top-level dict or tuple literal, one entry per line."""
    if isinstance(value, dict):
        return "{\n" + "".join(f"    {literal(k)}: {literal(v)},\n" for k, v in value.items()) + "}"
    return "(\n" + "".join(f"    {literal(v)},\n" for v in value) + ")"


def _py(expr: sp.Expr) -> str:
    """Python source for a rational expression; valid for floats and NumPy arrays."""
    for node in sp.preorder_traversal(expr):
        if not isinstance(node, _ALLOWED):
            raise ExecutionError(f"cannot generate code for {type(node).__name__} in {expr}")
        if isinstance(node, sp.Pow) and not node.exp.is_Integer:
            raise ExecutionError(f"non-integer power in {expr}")
    text = sp.sstr(expr, order="lex")
    return text


def _cse_lines(exprs: list[sp.Expr]) -> tuple[list[str], list[str]]:
    """(assignment lines, result expressions) after common-subexpression elimination."""
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_x"), order="canonical")
    lines = [f"{sym} = {_py(value)}" for sym, value in replacements]
    return lines, [_py(e) for e in reduced]


def _batch_planes(inverse_mass: list[sp.Expr], wty: sp.Matrix, n: int) -> tuple[list[str], list[int]]:
    """(statements, flat positions) of the batch builder's lower half (M⁻¹ Wᵀ Y).

    Entry (i, j) is (1/M[i, i]) · (WᵀY)[i, j]. The distinct entries of WᵀY
    (the stiffness and damping blocks are symmetric, many entries a bare
    coefficient) and the inverse masses are CSE'd together; each non-zero
    entry is then one ufunc writing straight into its plane (``out``), with
    no temporary and no copy: about a third fewer array passes than CSE of
    the expanded entries (measured on full8). The statements are ordered by
    :func:`_schedule`.
    """
    nonzero = [(i, j) for i in range(wty.rows) for j in range(wty.cols) if sp.expand(wty[i, j]) != 0]
    values = [sp.expand(wty[i, j]) for i, j in nonzero]
    distinct = list(dict.fromkeys(values))
    replacements, reduced = sp.cse(inverse_mass + distinct, symbols=sp.numbered_symbols("_x"), order="canonical")
    assignments = [(str(sym), f"{sym} = {_py(value)}", {str(x) for x in value.free_symbols})
                   for sym, value in replacements]
    names = []
    for position, expr in enumerate(reduced):
        if isinstance(expr, (sp.Symbol, sp.Number)):
            names.append(_py(expr))
        else:  # a compound expression: once, under a name of its own
            assignments.append((f"_s{position}", f"_s{position} = {_py(expr)}", {str(x) for x in expr.free_symbols}))
            names.append(f"_s{position}")
    writes = []
    for plane, ((i, _), value) in enumerate(zip(nonzero, values)):
        which = len(inverse_mass) + distinct.index(value)
        if reduced[which] == 1:
            writes.append((f"planes[{plane}][...] = {names[i]}", {names[i]}))
        elif reduced[which] == -1:
            writes.append((f"np.negative({names[i]}, planes[{plane}])", {names[i]}))
        else:
            writes.append((f"np.multiply({names[i]}, {names[which]}, planes[{plane}])", {names[i], names[which]}))
    return _schedule(assignments, writes), [(n + i) * wty.cols + j for i, j in nonzero]


def _schedule(assignments: list[tuple[str, str, set[str]]], writes: list[tuple[str, set[str]]]) -> list[str]:
    """The statements in order: each temporary made just before the first write that needs it, each
    deleted after its last use.

    ``assignments``: (name, statement, names read); ``writes``: (statement, names read), in plane order.
    The same operations in another order, so the same bits; a temporary lives only while it is needed,
    and its memory goes to the next one while it is in cache (measured 2-3% of full8's batch build).
    """
    by_name = {name: (statement, reads) for name, statement, reads in assignments}
    order: list[tuple[str, set[str]]] = []
    made: set[str] = set()

    def make(name: str) -> None:
        statement, reads = by_name[name]
        for dependency in sorted(reads & by_name.keys() - made):
            make(dependency)
        order.append((statement, reads & by_name.keys()))
        made.add(name)

    for statement, reads in writes:
        for name in sorted(reads & by_name.keys() - made):
            make(name)
        order.append((statement, reads & by_name.keys()))
    last = {name: k for k, (_, reads) in enumerate(order) for name in reads}
    lines = []
    for k, (statement, reads) in enumerate(order):
        lines.append(statement)
        dead = sorted(name for name in reads if last[name] == k)
        if dead:
            lines.append("del " + ", ".join(dead))
    return lines


def _packed(name: str, values: list[str]) -> tuple[list[tuple[str, int]], str]:
    """(struct names and counts, expression) packing ``values`` as float64 bytes, in order.

    At most :data:`PACK_ARGUMENTS` per call, the calls' bytes concatenated.
    """
    groups = [values[i:i + PACK_ARGUMENTS] for i in range(0, len(values), PACK_ARGUMENTS)]
    structs = [(f"{name}{k}", len(group)) for k, group in enumerate(groups)]
    return structs, " + ".join(f"{s}({', '.join(group)})" for (s, _), group in zip(structs, groups))


def _tuple_literal(values) -> str:
    return "(" + ", ".join(repr(v) for v in values) + ("," if len(values) == 1 else "") + ")"


def _index_array(rows: list[list[int]]) -> str:
    return "np.array([" + ", ".join("[" + ", ".join(str(v) for v in row) + "]" for row in rows) + "], dtype=np.intp)"


def _road_contact_positions(spec: ModelSpec) -> list[tuple[sp.Expr, sp.Expr]]:
    """(x, y) in body axes (m) of the point each road input acts under.

    A road input's element either hangs from a body point directly or from a
    wheel (a body with no points), which stands under the body point its own
    suspension element attaches to.
    """
    bodies = {b.name: b for b in spec.bodies}

    def point_xy(ref) -> tuple[sp.Expr, sp.Expr]:
        if ref.point is None:  # a body's centre of mass is its origin
            return sp.Integer(0), sp.Integer(0)
        point = next(p for p in bodies[ref.body].points if p.name == ref.point)
        return point.x, point.y

    positions = []
    for road in spec.road_inputs:
        element = next(e for e in spec.elements if e.lower.road == road.name)
        upper = element.upper
        if upper.point is None:  # a wheel: it stands under what it hangs from
            hanger = next((e for e in spec.elements if e.lower.body == upper.body and e.upper.body is not None), None)
            if hanger is None:
                raise ExecutionError(f"{spec.name}: cannot place road input {road.name!r}: its wheel hangs from nothing")
            upper = hanger.upper
        positions.append(point_xy(upper))
    return positions


def _mode_names(spec: ModelSpec) -> dict[str, str]:
    """What a mode dominated by each coordinate is called (bounce, pitch, roll, seat, wheel hop)."""

    def upper_roles(body: str) -> set[str]:
        return {e.role for e in spec.elements if e.upper.body == body}

    seats = [b.name for b in spec.bodies if "seat" in upper_roles(b.name)]
    names = {}
    for body in spec.bodies:
        roles = upper_roles(body.name)
        if body.roll is not None or body.pitch is not None or "suspension" in roles:
            heave = "bounce"
        elif "tyre" in roles:
            heave = f"wheel hop ({body.name})"
        elif "seat" in roles:
            heave = "seat" if len(seats) == 1 else f"seat ({body.name})"
        else:
            heave = f"heave ({body.name})"
        names[body.heave] = heave
        if body.roll is not None:
            names[body.roll] = "roll"
        if body.pitch is not None:
            names[body.pitch] = "pitch"
    return {c.name: names[c.name] for c in spec.coordinates}


def _points(spec: ModelSpec) -> list[tuple[str, str, str, str]]:
    """(body.point, x, y, z) source of every named body point, offsets from the body's centre of mass."""
    return [(f"{b.name}.{p.name}", _py(p.x), _py(p.y), _py(p.z)) for b in spec.bodies for p in b.points]


def _outputs(d: Derivation) -> list[tuple[str, str, int, str, str]]:
    """Output set: (name, kind, index, unit, description), in a fixed order."""
    spec = d.spec
    out = []
    for i, c in enumerate(spec.coordinates):
        unit = "m/s^2" if c.kind == "translation" else "rad/s^2"
        out.append((f"{c.name}_ddot", "acceleration", i, unit, f"acceleration of {c.name} ({c.description})"))
    for e, el in enumerate(spec.elements):
        if el.role == "suspension":
            out.append((f"{el.name}_travel", "travel", e, "m",
                        f"suspension working space of {el.name}: extension from static equilibrium"))
    for e, el in enumerate(spec.elements):
        if el.role == "tyre":
            out.append((f"{el.name}_deflection", "deflection", e, "m",
                        f"dynamic tyre deflection of {el.name}, positive in compression"))
            out.append((f"{el.name}_load", "load", e, "N",
                        f"dynamic tyre load of {el.name} (spring and damper), positive pressing on the road"))
    for j, u in enumerate(spec.inputs):
        out.append((f"{u.name}_force", "force", j, "N", f"actuator force {u.name}"))
    return out


def _output_rows(outputs, w_idx, k_idx, c_idx, E, n: int, m: int, r: int) -> dict[str, str]:
    """Literals of the scalar output rows [C | D | D_road] (one row per output, the columns of [A | B | G]).

    Every entry is a constant (the actuator forces' ones, the travels' and
    deflections' ±E), a copy of an entry of [A | B | G] (the accelerations, the
    first n rows, are its rows n…2n−1), or a product of two atoms and a sign, ±a_p·a_q with a_q = 1 for a
    bare kinematic factor: W for a travel, −W a deflection, −k W, −c W, −k E,
    −c E a tyre load. One gather of each factor, two multiplications and one
    scatter then make every product. The sign multiplies the exact product
    (a multiplication by ±1 or ±0 rounds nothing), so each entry has the bits
    of the term by term expression, −k·W = (k·W)·(−1), down to the sign of
    zero (−k·0 = −0).
    """
    ncol = 2 * n + m + 2 * r
    constant: dict[int, float] = {}
    products: list[tuple[int, int, int, float]] = []
    accelerations = [(row, i) for row, (_, kind, i, _, _) in enumerate(outputs) if kind == "acceleration"]
    if accelerations != [(i, i) for i in range(n)]:  # _outputs' order: rows n + i of [A | B | G] copied by slices
        raise ExecutionError("the generator expects the outputs to begin with every coordinate's acceleration")
    for row, (_, kind, i, _, _) in enumerate(outputs):
        start, road = row * ncol, row * ncol + 2 * n + m
        if kind == "acceleration":
            continue
        elif kind in ("travel", "deflection"):
            sign = 1.0 if kind == "travel" else -1.0
            products += [(start + j, w_idx[i][j], 1, sign) for j in range(n)]
            constant.update({road + j: sign * float(E[i, j]) for j in range(r)})  # −0.0 for a deflection's zero
        elif kind == "load":
            products += [(start + j, k_idx[i], w_idx[i][j], -1.0) for j in range(n)]
            products += [(start + n + j, c_idx[i], w_idx[i][j], -1.0) for j in range(n)]
            products += [(road + j, k_idx[i], 1, -float(E[i, j])) for j in range(r)]
            products += [(road + r + j, c_idx[i], 1, -float(E[i, j])) for j in range(r)]
        else:  # actuator force
            constant[start + 2 * n + i] = 1.0
    places, left, right, signs = zip(*products) if products else ((), (), (), ())
    return {
        "output_constant_places": _tuple_literal(list(constant)),
        "output_constant_values": _tuple_literal(list(constant.values())),
        "output_product_places": _tuple_literal(places),
        "output_product_left": _tuple_literal(left),
        "output_product_right": _tuple_literal(right),
        "output_product_signs": _tuple_literal(signs),
    }


def _context(d: Derivation, command: str) -> dict:
    spec = d.spec
    lines = d.lines  # the spec's elements, then its anti-roll bars: the rows of W
    n, m, r, ne = len(d.coordinates), len(d.inputs), len(d.road_inputs), len(lines)
    if not (d.M - sp.diag(*[d.M[i, i] for i in range(n)])).is_zero_matrix:
        raise ExecutionError(f"{spec.name}: the mass matrix is not diagonal; the generator needs M diagonal")
    W, E = d.element_jacobian, d.element_road
    k = [line.stiffness for line in lines]
    c = [line.damping for line in lines]
    S = sp.zeros(ne, m)
    for j, u in enumerate(d.inputs):
        S[next(e for e, line in enumerate(lines) if line.force == u), j] = 1
    Y = sp.Matrix.hstack(
        -sp.diag(*k) * W, -sp.diag(*c) * W, S, -sp.diag(*k) * E, -sp.diag(*c) * E
    ) if ne else sp.zeros(0, 2 * n + m + 2 * r)
    ncol = Y.cols

    # Atoms: 0 and 1 first, then every distinct entry, in first-use order.
    atoms: list[sp.Expr] = [sp.Integer(0), sp.Integer(1)]
    index: dict[sp.Expr, int] = {sp.Integer(0): 0, sp.Integer(1): 1}

    def atom(expr: sp.Expr) -> int:
        expr = sp.expand(expr)
        if expr not in index:
            index[expr] = len(atoms)
            atoms.append(expr)
        return index[expr]

    # Wᵀ with each row j already divided by M[j, j], and Y entry by entry: the
    # scalar builder's lower half is then one gather of each and one product,
    # with no division or multiplication pass over arrays. Each Y[e, col] is
    # a product (coefficient × kinematic factor) made in the straight-line
    # code, where a multiplication costs less than a NumPy call.
    wtm_idx = [[atom(W[e, j] / d.M[j, j]) for e in range(ne)] for j in range(n)]
    y_idx = [[atom(Y[e, col]) for col in range(ncol)] for e in range(ne)]
    # The atoms so far are all that state_space needs; the rest (W itself,
    # masses, coefficients) serve the other builders and come after them, so
    # that state_space computes and packs the shorter prefix only.
    n_state_atoms = len(atoms)
    w_idx = [[atom(W[e, j]) for j in range(n)] for e in range(ne)]
    mass_idx = [atom(d.M[i, i]) for i in range(n)]
    k_idx = [atom(x) for x in k]
    c_idx = [atom(x) for x in c]
    atom_lines, atom_values = _cse_lines(atoms[2:])
    state_atom_lines, state_atom_values = _cse_lines(atoms[2:n_state_atoms])
    atom_structs, atom_pack = _packed("_PACK_ATOMS_", ["0.0", "1.0"] + atom_values)
    state_atom_structs, state_atom_pack = _packed("_PACK_STATE_ATOMS_", ["0.0", "1.0"] + state_atom_values)

    batch_lines, flat = _batch_planes([1 / d.M[i, i] for i in range(n)],
                                                     W.T * Y if ne else sp.zeros(n, ncol), n)

    # Batched element kinematics and coefficients (the output rows of travels, deflections, tyre loads):
    # the non-zero entries of W, k and c as CSE'd array expressions.
    w_nonzero = [(e, j) for e in range(ne) for j in range(n) if sp.expand(W[e, j]) != 0]
    k_nonzero = [e for e in range(ne) if sp.expand(k[e]) != 0]
    c_nonzero = [e for e in range(ne) if sp.expand(c[e]) != 0]
    element_lines, element_values = _cse_lines([sp.expand(W[e, j]) for e, j in w_nonzero]
                                               + [sp.expand(k[e]) for e in k_nonzero]
                                               + [sp.expand(c[e]) for e in c_nonzero])
    targets = ([f"_W[:, {e * n + j}]" for e, j in w_nonzero] + [f"_k[:, {e}]" for e in k_nonzero]
               + [f"_c[:, {e}]" for e in c_nonzero])
    element_writes = list(zip(targets, element_values))

    outputs = _outputs(d)
    output_rows = _output_rows(outputs, w_idx, k_idx, c_idx, E, n, m, r)
    road_names = d.road_inputs + [f"{x}_dot" for x in d.road_inputs]
    units = {p.name: p.unit for p in spec.parameters}
    descriptions = {p.name: p.description for p in spec.parameters}
    for co in spec.coordinates:
        units[co.name] = co.unit
        units[f"{co.name}_dot"] = f"{co.unit}/s"
        descriptions[co.name] = co.description
        descriptions[f"{co.name}_dot"] = f"rate of {co.name}"
    for s in spec.inputs:
        units[s.name], descriptions[s.name] = s.unit, s.description
    for s in spec.road_inputs:
        units[s.name], descriptions[s.name] = s.unit, s.description
        units[f"{s.name}_dot"], descriptions[f"{s.name}_dot"] = "m/s", f"rate of {s.name}"
    for name, _, _, unit, text in outputs:
        units[name], descriptions[name] = unit, text

    positive = [i for i, p in enumerate(spec.parameters) if p.range == "positive"]
    non_negative = [i for i, p in enumerate(spec.parameters) if p.range == "non-negative"]

    from fullcar import __version__ as fullcar_version

    return {
        "command": command,
        "model": spec.name,
        "title": spec.title,
        "description": spec.description,
        "spec_file": f"derive/models/{Path(spec.source).name}",
        "spec_sha256": spec.sha256,
        "generator_version": GENERATOR_VERSION,
        "codegen": int(GENERATOR_VERSION),
        "fullcar_version": fullcar_version,
        "sympy_version": sp.__version__,
        "parameters": spec.parameter_names,
        "coordinates": d.coordinates,
        "states": d.coordinates + [f"{x}_dot" for x in d.coordinates],
        "inputs": d.inputs,
        "road_inputs": road_names,
        "outputs": [o[0] for o in outputs],
        "units": units,
        "descriptions": descriptions,
        "n": n, "m": m, "r": r, "ne": ne, "ncol": ncol,
        "atom_lines": atom_lines,
        "state_atom_lines": state_atom_lines,
        "pack_arguments": PACK_ARGUMENTS,
        "pack_structs": atom_structs + state_atom_structs,
        "atom_pack": atom_pack,
        "state_atom_pack": state_atom_pack,
        "y_idx": _index_array(y_idx) if ne else "np.zeros((0, %d), dtype=np.intp)" % ncol,
        "w_idx": _index_array(w_idx),
        "wtm_idx": _index_array(wtm_idx),
        "mass_idx": _tuple_literal(mass_idx),
        "k_idx": _tuple_literal(k_idx),
        "c_idx": _tuple_literal(c_idx),
        "element_road": _index_array([[int(E[e, j]) for j in range(r)] for e in range(ne)]) if r else
        "np.zeros((%d, 0), dtype=np.intp)" % ne,
        "batch_lines": batch_lines,
        "ones_slice": f"{n}, {n + n * (ncol + 1)}, {ncol + 1}",
        "batch_chunk": BATCH_CHUNK,
        "batch_block": BATCH_BLOCK,
        "batch_planes": len(flat),
        "batch_places": _tuple_literal(flat),
        "element_lines": element_lines,
        "element_writes": element_writes,
        "output_rows": [(o[0], o[1], o[2]) for o in outputs],
        **output_rows,
        "elements": [line.name for line in lines],
        "element_roles": [(line.name, line.role) for line in lines],
        # Python literals: a quoted input name or None.
        "element_forces": [(line.name, literal(line.force)) for line in lines],
        "road_positions": [(_py(x), _py(y)) for x, y in _road_contact_positions(spec)],
        "mode_names": _mode_names(spec),
        "points": _points(spec),
        # The test of the parameters' ranges, on t (_values), on the values unpacked into local
        # names (the atom functions) and on each column's least value (_batch_values).
        "scalar_range_check": _range_test(positive, non_negative, lambda i: f"t[{i}]"),
        "named_range_check": _range_test(positive, non_negative, spec.parameter_names.__getitem__),
        "batch_range_check": _range_test(positive, non_negative, lambda i: f"low[{i}]"),
        "metadata": [(name, _METADATA_COMMENTS[name], _block(value)) for name, value in structure(spec).items()],
    }


def render_model(spec: ModelSpec, derivation: Derivation | None = None, command: str | None = None,
                 spec_file: str | None = None) -> str:
    """Source of the generated module of ``spec``.

    ``spec_file`` is the spec's path as the header records it (default: the
    shipped ``derive/models/<file>``).
    """
    d = derivation or derive(spec)
    command = command or f"fullcar generate {spec.name}"
    context = _context(d, command)
    context["spec_file"] = spec_file or context["spec_file"]
    context["module_hash_line"] = MODULE_HASH_LINE
    return seal(_environment().get_template("model.py.jinja").render(**context))


def seal(text: str) -> str:
    """``text`` with its header's last line, ``# module sha256: …``, the hash of every line after it.

    The runtime checks it before it imports a module from a file
    (:func:`fullcar.models.load_module_file`): an edited module is refused, not run.
    """
    head, _, body = text.partition(f"\n{MODULE_HASH_LINE}\n")
    return f"{head}\n# module sha256: {hashlib.sha256(body.encode('utf-8')).hexdigest()}\n{body}"


def render_index(models: list[str]) -> str:
    """Source of ``generated/__init__.py``, the index of generated models."""
    return _environment().get_template("index.py.jinja").render(
        models=models, generator_version=GENERATOR_VERSION
    )
