"""Write a model's numeric matrices for other tools: JSON, MATLAB ``.mat`` or CSV."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from fullcar.errors import ParameterError

__all__ = ["export_matrices"]


def export_matrices(model, params: Mapping[str, float] | None, fmt: str, output: str | None) -> str | None:
    """Build A, B, G of ``model`` and write them in ``fmt``.

    Returns the text when ``output`` is None (JSON, CSV), else writes the file
    and returns None. ``params``: the model's parameters (SI units); default,
    the default car's set for the model.
    """
    from fullcar.models import resolve
    from fullcar.parameters import default_parameters, validate

    module = resolve(model)
    model = module.MODEL
    values = dict(params) if params is not None else default_parameters(module).to_dict()
    validate(values, module)
    A, B, G = module.state_space(values)
    payload = {
        "model": model,
        "parameters": {name: values[name] for name in module.PARAMETERS},
        "units": {name: module.UNITS[name] for name in module.PARAMETERS},
        "states": list(module.STATES),
        "inputs": list(module.INPUTS),
        "road_inputs": list(module.ROAD_INPUTS),
        "A": A.tolist(),
        "B": B.tolist(),
        "G": G.tolist(),
    }
    if fmt == "json":
        text = json.dumps(payload, indent=2) + "\n"
    elif fmt == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["matrix", "row", "column", "value"])
        for name, matrix, cols in (("A", A, module.STATES), ("B", B, module.INPUTS), ("G", G, module.ROAD_INPUTS)):
            for i, row_name in enumerate(module.STATES):
                for j, col_name in enumerate(cols):
                    writer.writerow([name, row_name, col_name, repr(float(matrix[i, j]))])
        text = buffer.getvalue()
    elif fmt == "mat":
        if output is None:
            raise ParameterError(model, ["--format mat writes a binary file: give -o FILE.mat"])
        from scipy.io import savemat

        savemat(output, {
            "A": A, "B": B, "G": G,
            "states": np.array(module.STATES, dtype=object),
            "inputs": np.array(module.INPUTS, dtype=object),
            "road_inputs": np.array(module.ROAD_INPUTS, dtype=object),
            "parameter_names": np.array(module.PARAMETERS, dtype=object),
            "parameter_values": np.array([values[n] for n in module.PARAMETERS]),
        })
        return None
    else:
        raise ValueError(f"format must be json, mat or csv, got {fmt!r}")
    if output is None:
        return text
    Path(output).write_text(text, encoding="utf-8")
    return None

