"""Write a model's numeric matrices for other tools: JSON, MATLAB ``.mat`` or CSV."""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import choice, finite_matrices, time_scales

__all__ = ["export_matrices", "FORMATS"]

FORMATS = ("json", "mat", "csv")


def export_matrices(model, params: Mapping[str, float] | None, fmt: str, output: str | None) -> str | None:
    """Build A, B, G of ``model`` and write them in ``fmt``.

    Parameters
    ----------
    model : str or module
        A generated model's name, module or path.
    params : mapping of str to float, optional
        The model's parameters (SI units); default, the default car's set for the model.
    fmt : {"json", "mat", "csv"}
        JSON (keys ``model``, ``parameters``, ``units``, ``states``,
        ``inputs``, ``road_inputs``, ``A``, ``B``, ``G``), MATLAB ``.mat``, or
        CSV rows ``matrix,row,column,value``.
    output : str or path, optional
        File to write (atomically: a failure leaves any old file as it was);
        None returns the text (JSON, CSV; ``"mat"`` needs a file).

    Returns
    -------
    str or None
        The text when ``output`` is None, else None.

    Raises
    ------
    NumericalError
        The matrices hold non-finite entries; strict JSON cannot carry them and
        no other tool could use them.

    Examples
    --------
    The quarter car's body row of A: −k_s/m_s and k_s/m_s, then −c_s/m_s and c_s/m_s:

    >>> import json
    >>> from fullcar.export import export_matrices
    >>> params = {"m_s": 400.0, "m_u": 40.0, "k_s": 2e4, "c_s": 1500.0, "k_t": 2e5, "c_t": 0.0}
    >>> data = json.loads(export_matrices("quarter2", params, "json", None))
    >>> print(data["states"], data["A"][2])
    ['z_s', 'z_u', 'z_s_dot', 'z_u_dot'] [-50.0, 50.0, -3.75, 3.75]
    >>> print(export_matrices("quarter2", params, "csv", None).splitlines()[9])
    A,z_s_dot,z_s,-50.0
    """
    from fullcar.files import atomic_file, json_text
    from fullcar.models import resolve
    from fullcar.parameters import default_parameters, validate

    choice("format", fmt, FORMATS)
    if fmt == "mat" and output is None:
        raise InputError("output: format 'mat' writes a binary file: give output=FILE.mat (CLI: -o FILE.mat)")
    module = resolve(model)
    model = module.MODEL
    values = dict(params) if params is not None else default_parameters(module).to_dict()
    validate(values, module)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is refused just below, by name
        A, B, G = module.state_space(values)
    columns = {"A": module.STATES, "B": module.INPUTS, "G": module.ROAD_INPUTS}
    finite_matrices(model, {"A": A, "B": B, "G": G}, module.STATES, columns)
    time_scales(model, A)  # what modes refuses, export refuses: no tool could use such matrices
    if fmt == "mat":
        from scipy.io import savemat

        with atomic_file(output, "wb") as handle:
            savemat(handle, {
                "A": A, "B": B, "G": G,
                "states": np.array(module.STATES, dtype=object),
                "inputs": np.array(module.INPUTS, dtype=object),
                "road_inputs": np.array(module.ROAD_INPUTS, dtype=object),
                "parameter_names": np.array(module.PARAMETERS, dtype=object),
                "parameter_values": np.array([values[n] for n in module.PARAMETERS]),
            })
        return None
    if fmt == "json":
        text = json_text({
            "model": model,
            "parameters": {name: float(values[name]) for name in module.PARAMETERS},
            "units": {name: module.UNITS[name] for name in module.PARAMETERS},
            "states": list(module.STATES),
            "inputs": list(module.INPUTS),
            "road_inputs": list(module.ROAD_INPUTS),
            "A": A.tolist(),
            "B": B.tolist(),
            "G": G.tolist(),
        }, what=f"{model} matrices")
    else:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["matrix", "row", "column", "value"])
        for name, matrix in (("A", A), ("B", B), ("G", G)):
            for i, row_name in enumerate(module.STATES):
                for j, col_name in enumerate(columns[name]):
                    writer.writerow([name, row_name, col_name, repr(float(matrix[i, j]))])
        text = buffer.getvalue()
    if output is None:
        return text
    with atomic_file(output, "w") as handle:
        handle.write(text)
    return None
