"""The ``fullcar`` command. Thin: it parses arguments and calls library functions.

The commands that need the symbolic layer (``check-paper``, ``generate`` and
``paper``, which runs the paper check first, and any command given a spec
``.toml`` as its model) import :mod:`fullcar.derive` when they run, so the
other commands never load SymPy or Jinja2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from fullcar.errors import FullcarError

__all__ = ["main"]


def _write(text: str, output: str | None) -> None:
    if output is None:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
        return
    path = Path(output)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    print(f"wrote {path}", file=sys.stderr)


def _model(arg: str):
    """The generated module a model argument means: a shipped name, a generated
    module's ``.py`` path, or a spec ``.toml`` path (generated, checked and
    imported on the fly; this loads the symbolic layer)."""
    if arg.endswith(".toml"):
        from fullcar.derive.writing import module_from_spec

        return module_from_spec(arg)
    from fullcar.models import resolve

    return resolve(arg)


def _check_paper(args: argparse.Namespace) -> int:
    from fullcar.derive.errata import findings_json, findings_table, render_errata
    from fullcar.derive.paper_check import check_paper, load_transcription

    check = check_paper(load_transcription(args.transcription) if args.transcription else None)
    if args.json:
        _write(findings_json(check), args.output)
    elif args.errata:
        _write(render_errata(check), args.output)
    else:
        _write(findings_table(check), args.output)
    return 0


def _generate(args: argparse.Namespace) -> int:
    from fullcar.derive import writing

    out_dir = Path(args.out) if args.out else None
    if args.check:
        diffs = writing.check(args.models, out_dir)
        if diffs:
            for diff in diffs:
                sys.stdout.write(diff)
            print(f"generated code is stale, missing or stray in {len(diffs)} file(s): run `fullcar generate`",
                  file=sys.stderr)
            return 1
        note = writing.numeric_check_note(out_dir)
        if note:
            print(note, file=sys.stderr)
        print(f"{out_dir or writing.GENERATED_DIR}: up to date", file=sys.stderr)
        return 0
    for path in writing.generate(args.models, out_dir):
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _export(args: argparse.Namespace) -> int:
    from fullcar.export import export_matrices
    from fullcar.parameters import parameters_from_file

    model = _model(args.model)
    params = parameters_from_file(args.params, model) if args.params else None
    data = export_matrices(model, params, args.format, args.output)
    if data is not None:
        sys.stdout.write(data)
    return 0


def _road(args: argparse.Namespace) -> int:
    from fullcar import road
    from fullcar.parameters import default_parameters, parameters_from_file

    module = _model(args.model)
    params = parameters_from_file(args.params, module) if args.params else default_parameters(module)
    spectrum = (road.RoadSpectrum(args.gd0, args.waviness) if args.gd0 is not None
                else road.RoadSpectrum.from_class(args.road_class, args.waviness))
    names = module.ROAD_INPUTS[: len(module.ROAD_INPUTS) // 2]
    profile = road.wheel_inputs(
        spectrum, module.road_input_positions(params), args.speed, args.length, dx=args.dx,
        coherence=args.coherence, method=args.method, seed=args.seed, names=names,
    )
    if args.output:
        profile.to_csv(args.output)
        print(f"wrote {args.output}: {len(profile.time)} samples of {', '.join(names)}", file=sys.stderr)
    else:
        import io

        buffer = io.StringIO()
        profile.to_csv(buffer)
        sys.stdout.write(buffer.getvalue())
    return 0


def _modes(args: argparse.Namespace) -> int:
    from fullcar.parameters import parameters_from_file
    from fullcar.vehicle import Vehicle

    model = _model(args.model)
    params = parameters_from_file(args.params, model, args.seat) if args.params else None
    analysis = Vehicle(model, params, seat=args.seat).modes()
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        analysis.plot().savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}", file=sys.stderr)
    _write(analysis.to_json() if args.json else analysis.table(), None)
    return 0


def _paper(args: argparse.Namespace) -> int:
    from fullcar.derive.paper_check import check_paper
    from fullcar.paper import PaperSetup, reproduce

    setup = PaperSetup(road_class=args.road_class, speed=args.speed)
    findings = check_paper().findings
    print(f"paper check: {len(findings)} discrepancies between the printed eqs. (1)-(8) and the derivation "
          "(details: fullcar check-paper, docs/paper-errata.md)")
    results = reproduce(setup, out_dir=args.out)
    print(results.summary())
    return 0


def _design_vehicle(model: str, params: str | None, seat: str):
    from fullcar.parameters import parameters_from_file
    from fullcar.vehicle import Vehicle

    module = _model(model)
    values = parameters_from_file(params, module, seat) if params else None
    return Vehicle(module, values, seat=seat)


def _variant(args: argparse.Namespace) -> str | None:
    if args.coherence:
        return "preview+coherence"
    if args.preview:
        return "preview"
    return "independent" if args.no_preview else None


def _design(args: argparse.Namespace) -> int:
    import json

    from fullcar.design import design
    from fullcar.design.evaluate import margins
    from fullcar.road import RoadSpectrum

    vehicle = _design_vehicle(args.model, args.params, args.seat)
    controller = design(vehicle, args.scheme, variant=_variant(args), speed=args.speed,
                        spectrum=RoadSpectrum.from_class(args.road_class), coherence=args.coherence or None)
    stated = {vehicle.model: margins(controller.close(vehicle))}
    if args.plant:
        plant = _design_vehicle(args.plant, args.params, args.seat)
        loop = controller.close(plant)
        stated[plant.model] = margins(loop) | {"max_pole_real_per_s": float(loop.poles().real.max())}
    for values in stated.values():
        values["gain_margin"] = [v if v != float("inf") else "inf" for v in values["gain_margin"]]
    if args.output:
        controller.save(args.output, margins=stated)
        print(f"wrote {args.output}: {controller.label}, gain {controller.gain.shape[0]}x{controller.gain.shape[1]}",
              file=sys.stderr)
    else:
        sys.stdout.write(json.dumps(controller.to_dict(stated), indent=2, allow_nan=False) + "\n")
    for model, values in stated.items():
        print(f"margins on {model}: sigma_min(I+L) = {values['sigma_min']:.3f} at {values['at_hz']:.3g} Hz, "
              f"gain margin {values['gain_margin']}, phase margin {values['phase_margin_deg']:.1f} deg", file=sys.stderr)
    return 0


def _compare(args: argparse.Namespace) -> int:
    from fullcar.design.compare import compare, write_comparison
    from fullcar.road import RoadSpectrum

    plant = _design_vehicle(args.plant, args.params, args.seat)
    design_model = _design_vehicle(args.design_model, args.params, args.seat)
    table = compare(args.schemes, plant, design_model, variants=args.variants, speed=args.speed,
                    spectrum=RoadSpectrum.from_class(args.road_class), absolute=not args.no_absolute,
                    time_domain=args.time_domain)
    files = write_comparison(table, args.out)
    keys = [k for k in table.rows[0] if k.startswith(("seat a_w", "travel rms", "tyre load", "force rms",
                                                       "step final travel", "sigma_min", "time-domain saturated"))]
    width = max(len(r["case"]) for r in table.rows) + 2
    print(f"{'case':<{width}}" + "".join(f"{k:>32}" for k in keys))
    for row in table.rows:
        print(f"{row['case']:<{width}}" + "".join(f"{row[k]:>32.4g}" for k in keys))
    print("wrote: " + ", ".join(str(p) for p in files), file=sys.stderr)
    return 0


_MODEL_HELP = "a shipped model name, a generated module's .py path or a spec .toml path"
_PARAMS_HELP = ("TOML file: a parameter set ([set], [values.<name>]; a full8 set serves every model) "
                "or plain name = value overrides of the default car (SI units)")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fullcar", description="Exact ride models and active-suspension controllers."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser(
        "check-paper",
        help="compare printed equations of motion (default: Li & Chen's (1)-(8)) with the derivation, term by term",
    )
    p.add_argument("transcription", nargs="?", metavar="TRANSCRIPTION.toml",
                   help="a transcription of printed equations (docs/paper-check.md; default: Li & Chen 2002)")
    form = p.add_mutually_exclusive_group()
    form.add_argument("--json", action="store_true", help="print the findings as a JSON list")
    form.add_argument("--errata", action="store_true", help="print the errata document (Markdown)")
    p.add_argument("-o", "--output", help="write to this file instead of standard output")
    p.set_defaults(run=_check_paper)

    p = sub.add_parser("generate", help="render the NumPy model modules from the specs into generated/")
    p.add_argument("models", nargs="*", metavar="MODEL", help="shipped model names or spec .toml paths (default: all)")
    p.add_argument("--check", action="store_true", help="exit 1 with a diff if generated/ is stale")
    p.add_argument("--out", help="output folder (default: the generated/ package)")
    p.set_defaults(run=_generate)

    p = sub.add_parser("export", help="write a model's numeric matrices (JSON, MATLAB .mat or CSV)")
    p.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--format", choices=("json", "mat", "csv"), default="json")
    p.add_argument("-o", "--output", help="output file (default: standard output; .mat needs a file)")
    p.set_defaults(run=_export)

    p = sub.add_parser("road", help="synthesize an ISO 8608 random road under a model's wheels (CSV)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class A-H (default C)")
    p.add_argument("--gd0", type=float, help="G_d(n0) in m^3 instead of a class")
    p.add_argument("--waviness", type=float, default=2.0, help="w (default 2)")
    p.add_argument("--speed", type=float, required=True, help="m/s")
    p.add_argument("--length", type=float, required=True, help="distance, m")
    p.add_argument("--dx", type=float, default=0.05, help="distance step, m (default 0.05)")
    p.add_argument("--seed", type=int, help="random seed (same seed, same road)")
    p.add_argument("--coherence", choices=("isotropic", "none", "identical"), default="isotropic")
    p.add_argument("--method", choices=("ifft", "harmonic"), default="ifft")
    p.add_argument("--model", default="full8", help="model whose wheel positions to use (default full8): " + _MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("-o", "--output", help="CSV file (default: standard output)")
    p.set_defaults(run=_road)

    p = sub.add_parser("modes", help="natural frequencies, damping ratios and mode shapes of a model")
    p.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--seat", choices=("drop", "lump"), default="drop",
                   help="seatless models: drop the default car's seat or lump it into the body")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--plot", metavar="PNG", help="also save a mode-shape figure")
    p.set_defaults(run=_modes)

    p = sub.add_parser("paper", help="reproduce Li & Chen (2002): models, LQ control, random and step roads")
    p.add_argument("-o", "--out", default="out/paper", help="folder for figures, CSV and JSON (default out/paper)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 road class (default C)")
    p.add_argument("--speed", type=float, default=20.0, help="m/s (default 20, the paper's 72 km/h)")
    p.set_defaults(run=_paper)

    p = sub.add_parser("design", help="design a road-aware LQ controller on a model (gain JSON)")
    p.add_argument("model", metavar="MODEL", help="the design model, e.g. full7: " + _MODEL_HELP)
    p.add_argument("--scheme", required=True, help="a shipped scheme (comfort, balanced, road-holding, li-chen) "
                   "or a scheme .toml file")
    road = p.add_mutually_exclusive_group()
    road.add_argument("--preview", action="store_true", help="wheelbase preview in the road model")
    road.add_argument("--coherence", nargs="?", const="filters", choices=("filters", "correlated"),
                      help="preview plus left/right coherence in the road model (default form: filters)")
    road.add_argument("--no-preview", action="store_true", help="no road knowledge (independent wheel inputs)")
    p.add_argument("--speed", type=float, default=20.0, help="m/s: the wheelbase delays (default 20)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class for the design RMS (default C)")
    p.add_argument("--plant", help="also state the margins on this model (e.g. full8)")
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--seat", choices=("drop", "lump"), default="lump",
                   help="seatless models: lump the default car's seat into the body (default) or drop it")
    p.add_argument("-o", "--output", help="gain JSON file (default: standard output)")
    p.set_defaults(run=_design)

    p = sub.add_parser("compare", help="compare passive and control schemes x road models on a plant")
    p.add_argument("--schemes", nargs="+", default=["comfort", "balanced", "road-holding", "li-chen"],
                   help="shipped scheme names or .toml files (default: the four shipped)")
    p.add_argument("--variants", nargs="+", choices=("independent", "preview", "preview+coherence"),
                   default=["independent", "preview", "preview+coherence"])
    p.add_argument("--plant", default="full8", help="the car the controllers act on (default full8): " + _MODEL_HELP)
    p.add_argument("--design-model", default="full7", help="the model they are designed on (default full7)")
    p.add_argument("--seat", choices=("drop", "lump"), default="lump", help="seatless models: lump (default) or drop")
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--speed", type=float, default=20.0, help="m/s (default 20)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 road class (default C)")
    p.add_argument("--no-absolute", action="store_true", help="leave out the paper's absolute-law contrast")
    p.add_argument("--time-domain", type=float, default=0.0, metavar="SECONDS",
                   help="also simulate this long a random road with saturating actuators (default 0: skip)")
    p.add_argument("-o", "--out", default="out/compare", help="folder for comparison.csv/.json and plots")
    p.set_defaults(run=_compare)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except FullcarError as exc:
        print(f"fullcar {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
