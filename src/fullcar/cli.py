"""The ``fullcar`` command. Thin: it parses arguments and calls library functions.

The commands that need the symbolic layer (``check-paper``, ``generate`` and
``paper``, which runs the paper check first, and any command given a spec
``.toml`` as its model) import :mod:`fullcar.derive` when they run, so the
other commands never load SymPy or Jinja2.

Exit status (``docs/errors.md``): 0 success; 1 a finding (``generate --check``
found stale code, ``check-paper`` discrepancies unless ``--exit-zero``); 2 bad input of any kind, reported on one line naming the
argument, the value and the rule; 3 an internal error (a bug: traceback and a
request to report it); 130 and 143 interrupted by SIGINT or SIGTERM. Output
paths are validated before any work starts, and outputs are written
atomically (:mod:`fullcar.files`): an interrupted or failed command leaves the
old files, never half-written ones.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import signal
import sys
import threading
import traceback
from collections.abc import Sequence
from pathlib import Path

from fullcar.errors import FullcarError, InputError, one_line

__all__ = ["main"]

#: Exit statuses of :func:`main`.
EXIT_OK, EXIT_FINDING, EXIT_INPUT, EXIT_BUG = 0, 1, 2, 3


def _write(text: str, output: str | None) -> None:
    if output is None:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
        return
    from fullcar.files import write_text

    write_text(output, text)
    print(f"wrote {output}", file=sys.stderr)


def _model(arg: str):
    """The generated module a model argument means: a shipped name, a generated
    module's ``.py`` path, or a spec ``.toml`` path (generated, checked and
    imported on the fly by the resolver; this loads the symbolic layer)."""
    from fullcar.models import resolve

    return resolve(arg)


def _check_paper(args: argparse.Namespace) -> int:
    from fullcar.derive.errata import findings_json, findings_table, render_errata
    from fullcar.derive.paper_check import check_paper

    check = check_paper(args.transcription)
    if args.json:
        _write(findings_json(check), args.output)
    elif args.errata:
        command = " ".join(["fullcar check-paper", *([args.transcription] if args.transcription else []), "--errata",
                            *(["-o", args.output] if args.output else [])])
        _write(render_errata(check, command), args.output)
    else:
        _write(findings_table(check), args.output)
    return EXIT_FINDING if check.findings and not args.exit_zero else EXIT_OK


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
    if out_dir is None:
        written = writing.generate(args.models, out_dir)
    else:
        from fullcar.files import exclusive_lock

        with exclusive_lock(out_dir, flag="--out", notify=lambda line: print(line, file=sys.stderr)):
            written = writing.generate(args.models, out_dir)
    for path in written:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _params(args: argparse.Namespace) -> int:
    from fullcar.parameters import parameter_template

    _write(parameter_template(args.model, args.seat), args.output)
    return 0


def _export(args: argparse.Namespace) -> int:
    from fullcar.export import export_matrices
    from fullcar.parameters import parameters_from_file

    if args.format == "mat" and not args.output:
        raise InputError("--format mat writes a binary file: give -o FILE.mat")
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
        profile.to_csv(args.output, progress=sys.stderr.isatty())
        print(f"wrote {args.output}: {len(profile.time)} samples of {', '.join(names)}", file=sys.stderr)
    else:
        profile.to_csv(sys.stdout)
    return 0


def _modes(args: argparse.Namespace) -> int:
    from fullcar.parameters import parameters_from_file
    from fullcar.vehicle import Vehicle

    model = _model(args.model)
    params = parameters_from_file(args.params, model, args.seat) if args.params else None
    analysis = Vehicle(model, params, seat=args.seat).modes()
    if args.plot:
        import matplotlib

        from fullcar.files import atomic_file

        matplotlib.use("Agg")
        figure = analysis.plot()
        with atomic_file(args.plot, "wb", flag="--plot") as handle:
            figure.savefig(handle, dpi=120, format=Path(args.plot).suffix[1:].lower())
        print(f"wrote {args.plot}", file=sys.stderr)
    _write(analysis.to_json() if args.json else analysis.table(), None)
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from fullcar import road
    from fullcar.analysis.ride import ride
    from fullcar.parameters import parameters_from_file
    from fullcar.validation import seed, time_samples
    from fullcar.vehicle import Vehicle

    seed("--seed", args.seed)
    time_samples("--duration", args.duration, args.fs)  # the budget before any model is built
    params = parameters_from_file(args.params, args.model) if args.params else None
    system = car = Vehicle(args.model, params)
    label = f"{system.model}, passive"
    if args.gain:
        from fullcar.design import load_controller

        system = load_controller(args.gain).close(system)
        label = f"{system.model} under {args.gain}"
    added = None
    if system.law == "output-feedback":  # its sensors' noise, realised in the time domain
        from fullcar.design.estimation_cost import sensor_noise

        added = sensor_noise(system, args.seed)
    limits = _limits(args, car)
    spectrum = road.RoadSpectrum.from_class(args.road_class)
    report = ride(system, spectrum, args.speed, args.duration, fs=args.fs, seed=args.seed,
                  coherence=args.coherence, label=label, skip=args.skip, added=added, limits=limits)
    print(f"seed {report.setup['seed']} (give --seed {report.setup['seed']} for the same road)", file=sys.stderr)
    if system.feedback:
        from fullcar.analysis.validity import actuator_flags

        report.corners["validity"] = report.corners.get("validity", {}) | {"actuator": actuator_flags(system, limits)}
    if args.with_limits or args.semi_active:
        from fullcar.analysis.nonlinear import simulate_road_limits
        from fullcar.design import semi_active_law

        law = semi_active_law(car, args.semi_active, speed=args.speed) if args.semi_active else None
        limited = simulate_road_limits(car if law else system, spectrum, args.speed, args.duration, limits,
                                       fs=args.fs, seed=report.setup["seed"], coherence=args.coherence,
                                       semi_active=law)
        report.corners["with_limits"] = {"limits": limits.source, "semi_active": args.semi_active,
                                         **limited.summary(args.skip)}
    for path in report.write(args.out):
        print(f"wrote {path}", file=sys.stderr)
    for name, m in report.metrics.items():
        print(f"{name}: a_w {m['rms']:.4g} {m['unit']} ({m['weighting']}), MTVV {m['mtvv']:.4g}, "
              f"VDV {m['vdv']:.4g}, crest factor {m['crest_factor']:.3g}")
    if report.occupant:
        axes = ", ".join(f"{a} {report.occupant[a]}" for a in ("z", "rx", "ry") if a in report.occupant)
        print(f"point vibration total value a_v {report.occupant['a_v']:.4g} m/s^2 ({axes})")
    _print_corners(report.corners)
    return 0


def _limits(args, car):
    """The car's limits: --limits FILE, else the default car's."""
    from fullcar.limits import default_limits, load_limits

    return load_limits(args.limits, car) if args.limits else default_limits(car)


def _print_corners(corners: dict) -> None:
    for name, m in corners.get("travel", {}).items():
        print(f"{name}: rms {m['rms_m'] * 1000:.4g} mm, peak {m['peak_m'] * 1000:.4g} mm")
    for name, m in corners.get("tyre_load", {}).items():
        print(f"{name}: rms {m['rms_N']:.4g} N, smallest total {m['min_total_N']:.4g} N (static {m['static_N']:.4g} N)")
    if "validity" in corners:
        flags = {k: v for k, v in corners["validity"].items() if k != "actuator"}
        print("linear model valid: " + ", ".join(f"{k} {v:.3g}" if not isinstance(v, bool) else f"{k} {v}"
                                                 for k, v in flags.items()))
        if "actuator" in corners["validity"]:
            a = corners["validity"]["actuator"]
            assumed = ("ideal" if None in a["loop_bandwidth_Hz"]
                       else f"{max(a['loop_bandwidth_Hz']):.4g} Hz")
            print(f"actuator bandwidth assumed {assumed}, the car's {a['limit_bandwidth_Hz']:.4g} Hz"
                  + (" (the controller assumes a faster actuator)" if a["too_fast"] else ""))
    if "with_limits" in corners:
        m = corners["with_limits"]
        print(f"with limits: travel peak {m['travel_peak_m'] * 1000:.4g} mm, smallest tyre load "
              f"{m['min_tyre_load_N']:.4g} N, off the ground {m['time_off_ground_s'] * 1000:.4g} ms, actuator "
              f"mean power {max(m['actuator_mean_power_W']):.4g} W, damper power {sum(m['damper_mean_power_W']):.4g} W")


def _paper(args: argparse.Namespace) -> int:
    if "numpy" not in sys.modules:
        # The paper's matrices are at most ~50 x 50: BLAS threads only add synchronisation (7 s of CPU against
        # 11 s with two threads here). A user's own setting wins.
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from fullcar.paper.checkcache import paper_findings
    from fullcar.paper.reproduce import PaperSetup, reproduce

    setup = PaperSetup(road_class=args.road_class, speed=args.speed)
    findings = paper_findings()
    print(f"paper check: {len(findings)} discrepancies between the printed eqs. (1)-(8) and the derivation "
          "(details: fullcar check-paper, docs/paper-errata.md)")
    results = reproduce(setup, out_dir=args.out, findings=findings)
    print(results.summary())
    return 0


def _design_vehicle(model: str, params: str | None, seat: str):
    from fullcar.parameters import parameters_from_file
    from fullcar.vehicle import Vehicle

    module = _model(model)
    values = parameters_from_file(params, module, seat) if params else None
    return Vehicle(module, values, seat=seat)


def _variant(args: argparse.Namespace) -> str | None:
    if args.coherence_form is not None:
        return "preview+coherence"
    if args.preview:
        return "preview"
    return "independent" if args.no_preview else None


def _design(args: argparse.Namespace) -> int:
    import json

    from fullcar.design import design
    from fullcar.design.evaluate import margins
    from fullcar.road import COHERENCE_FORMS, RoadSpectrum

    vehicle = _design_vehicle(args.model, args.params, args.seat)
    form = COHERENCE_FORMS[0] if args.coherence_form is _BARE else args.coherence_form
    options = dict(variant=_variant(args), speed=args.speed, spectrum=RoadSpectrum.from_class(args.road_class),
                   coherence_form=form)
    if args.sensors:
        from fullcar.design import lqg
        from fullcar.design.estimation import input_margins

        margins = input_margins  # broken at the plant input, the estimator keeping its own command
        controller = lqg(vehicle, args.scheme, args.sensors, recovery=args.recovery, **options)
    elif args.rate is not None or args.recovery:
        raise InputError("--rate, --recovery: need --sensors (an output feedback)")
    else:
        controller = design(vehicle, args.scheme, **options)
    stated = {vehicle.model: margins(controller.close(vehicle))}
    if args.plant:
        plant = _design_vehicle(args.plant, args.params, args.seat)
        loop = controller.close(plant)
        stated[plant.model] = margins(loop) | {"max_pole_real_per_s": float(loop.poles().real.max())}
    if args.rate is not None:
        from fullcar.design.discrete import discretise

        ecu = discretise(controller, args.rate)
        if args.output:
            ecu.save(args.output)
            print(f"wrote {args.output}: {ecu.label}, {ecu.A.shape[0]} states, {len(ecu.inputs)} measured signals",
                  file=sys.stderr)
        else:
            sys.stdout.write(json.dumps(ecu.to_dict(), indent=2, allow_nan=False) + "\n")
        return 0
    if args.output and str(args.output).endswith(".mat"):
        raise InputError(f"-o {args.output}: a .mat file holds a discrete controller; give --rate HZ")
    for values in stated.values():
        # Strict JSON has no infinity: an unbounded upper gain margin is written as null.
        values["gain_margin"] = [v if v != float("inf") else None for v in values["gain_margin"]]
    if args.output:
        from fullcar.files import write_text

        write_text(args.output, json.dumps(controller.to_dict(stated), indent=2, allow_nan=False) + "\n")
        print(f"wrote {args.output}: {controller.label}, gain {controller.K.shape[0]}x{controller.K.shape[1]}"
              if args.sensors else f"wrote {args.output}: {controller.label}, gain "
              f"{controller.gain.shape[0]}x{controller.gain.shape[1]}", file=sys.stderr)
    else:
        sys.stdout.write(json.dumps(controller.to_dict(stated), indent=2, allow_nan=False) + "\n")
    for model, values in stated.items():
        gain = ", ".join("none" if v is None else f"{v:.5g}" for v in values["gain_margin"])  # none: unbounded
        where = ("DC (0 Hz)" if values["at_hz"] == 0 else f"{values['at_hz']:.3g} Hz"
                 + (", the grid's edge: the minimum may lie beyond" if values["at_grid_edge"] else ""))
        print(f"margins on {model}: sigma_min(I+L) = {values['sigma_min']:.3g} at {where}, "
              f"gain margin [{gain}], phase margin {values['phase_margin_deg']:.1f} deg", file=sys.stderr)
    return 0


def _compare(args: argparse.Namespace) -> int:
    from fullcar.design.compare import compare, write_comparison
    from fullcar.road import VARIANTS, RoadSpectrum

    plant = _design_vehicle(args.plant, args.params, args.seat)
    design_model = _design_vehicle(args.design_model, args.params, args.seat)
    from fullcar.design.limited import table_flags

    table = compare(args.schemes, plant, design_model, variants=args.variants or VARIANTS, speed=args.speed,
                    spectrum=RoadSpectrum.from_class(args.road_class), absolute=not args.no_absolute,
                    time_domain=args.time_domain)
    limits = _limits(args, plant)
    table_flags(table.rows, limits)
    files = write_comparison(table, args.out)
    keys = [k for k in table.rows[0] if k.startswith(("seat a_w", "travel rms", "tyre load", "force rms",
                                                       "step final travel", "sigma_min", "time-domain saturated",
                                                       "P(lift-off)", "P(stop)"))]
    width = max(len(r["case"]) for r in table.rows) + 2
    print(f"{'case':<{width}}" + "".join(f"{k:>32}" for k in keys))
    for row in table.rows:
        print(f"{row['case']:<{width}}" + "".join(f"{row[k]:>32.4g}" for k in keys))
    if args.sensors:
        from fullcar.design.estimation_cost import estimation_cost, write_estimation_cost

        rows = estimation_cost(design_model, args.schemes, args.sensors, plant=plant, rate=args.rate,
                               spectrum=RoadSpectrum.from_class(args.road_class), speed=args.speed)
        files.append(write_estimation_cost(rows, Path(args.out) / "estimation.csv"))
        keys = [k for k in rows[0] if k.endswith("/ LQ [-]") or k.startswith("sigma_min")]
        width = max(len(r["case"]) for r in rows) + 2
        print(f"\n{'scheme':<14}{'case':<{width}}" + "".join(f"{k:>36}" for k in keys))
        for row in rows:
            print(f"{row['scheme']:<14}{row['case']:<{width}}" + "".join(f"{row[k]:>36.4g}" for k in keys))
    if args.with_limits or args.semi_active:
        _compare_limits(args, plant, limits)
    print("wrote: " + ", ".join(str(p) for p in files), file=sys.stderr)
    return 0


def _compare_limits(args, plant, limits) -> None:
    """The passive car and each semi-active scheme, with and without the limits, on one road and a step."""
    import numpy as np

    from fullcar.design import semi_active_law
    from fullcar.design.limited import limited_comparison
    from fullcar.road import RoadSpectrum, step

    cases = {"passive": plant} | {name: semi_active_law(plant, name, speed=args.speed) for name in args.semi_active}
    duration = args.time_domain or 10.0
    rows = limited_comparison(plant, cases, limits, spectrum=RoadSpectrum.from_class(args.road_class),
                              speed=args.speed, duration=duration, fs=500.0, seed=1, skip=min(2.0, duration / 4),
                              event=step(0.05, plant.road_input_positions(), args.speed, start=0.1),
                              event_time=np.arange(0.0, 3.0005, 0.002))
    keys = [k for k in rows[0] if k not in ("case", "limits")]
    print("\nwith limits (" + limits.source + "; seed 1): " + ", ".join(keys))
    for row in rows:
        print(f"{row['case']:<18}{row['limits'][:10]:<12}" + "".join(f"{row[k]:>11.4g}" for k in keys))


def _sweep(args: argparse.Namespace) -> int:
    from fullcar.errors import ExecutionError
    from fullcar.sweep import run
    from fullcar.sweep.run import as_spec

    spec = as_spec(args.spec)
    client = None
    if args.scheduler:
        from fullcar.sweep.run import distributed_module

        try:
            client = distributed_module().Client(args.scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InputError(f"--scheduler: cannot reach a Dask scheduler at {args.scheduler!r} ({exc}); give an "
                             "address such as tcp://127.0.0.1:8786") from None
    try:
        table = run(spec, client, output=args.output, resume=args.resume, workers=args.workers)
    finally:
        if client is not None:
            client.close()
    failed = table["error"] != ""
    folder = args.output or spec.output
    if failed.all():
        raise ExecutionError(f"every one of the {len(table)} cases failed; the rows are in {folder}; the first "
                             f"case's error: {table['error'].iloc[0]}")
    print(f"wrote {folder}: {len(table)} cases, {int(failed.sum())} failed", file=sys.stderr)
    return 0


def _sweep_report(args: argparse.Namespace) -> int:
    from fullcar.sweep.report import sweep_report
    from fullcar.sweep.store import audit

    files = sweep_report(args.results, args.out)
    missing = audit(args.results).summary()
    if missing:
        print(f"fullcar sweep-report: {missing}; the report covers the finished cases only (finish the sweep "
              "with --resume)", file=sys.stderr)
    print("wrote: " + ", ".join(str(p) for p in files), file=sys.stderr)
    return 0


_MODEL_HELP = "a shipped model name, a generated module's .py path or a spec .toml path"
_PARAMS_HELP = ("TOML file: a parameter set ([set], [values.<name>]; a full8 set serves every model) "
                "or plain name = value overrides of the default car (SI units)")


class _Parser(argparse.ArgumentParser):
    """Reports a malformed command line as an :class:`~fullcar.errors.InputError` (one line, exit 2)
    instead of argparse's usage dump and ``sys.exit``."""

    def error(self, message: str):
        error = InputError(f"{message} (see `{self.prog} --help`)")
        error.prog = self.prog
        raise error


class _Renamed(argparse.Action):
    """A flag that was renamed: using it is one usage error naming the new spelling."""

    def __init__(self, option_strings, dest, new: str, allowed: Sequence[str], **kwargs):
        super().__init__(option_strings, dest, nargs="?", help=argparse.SUPPRESS, **kwargs)
        self.new, self.allowed = new, allowed

    def __call__(self, parser, namespace, values, option_string=None):
        value = values or self.allowed[0]
        spelling = value if value in self.allowed else f"[{'|'.join(self.allowed)}]"
        parser.error(f"{option_string} is now {self.new}: use {self.new} {spelling}")


class _Choices(Sequence):
    """An option's allowed values, the constant ``name`` of ``module``, imported when argparse first reads them.

    Every command builds the whole parser, and the road package, which defines
    most of these, takes longer to import than a light command takes to run
    (``fullcar --help`` would wait for NumPy and SciPy). The options that use
    it name a metavar and list the values in their help (``%(choices)s``), so
    that building the parser does not read them.
    """

    def __init__(self, module: str, name: str):
        self.module, self.name = module, name

    @functools.cached_property
    def _values(self) -> tuple[str, ...]:
        import importlib

        return tuple(getattr(importlib.import_module(self.module), self.name))

    def __getitem__(self, index):
        return self._values[index]

    def __len__(self) -> int:
        return len(self._values)


#: The value of an option given without its optional argument (a non-string, which argparse does not check
#: against the choices): the command takes the first choice.
_BARE = object()
COHERENCE = _Choices("fullcar.road", "COHERENCE")
COHERENCE_FORMS = _Choices("fullcar.road", "COHERENCE_FORMS")
VARIANTS = _Choices("fullcar.road", "VARIANTS")
METHODS = _Choices("fullcar.road.synthesis", "METHODS")
SEAT_RULES = _Choices("fullcar.parameters", "SEAT_RULES")


def number(text: str) -> float:
    """An argparse type: a finite float (``nan``, ``inf`` and overflowing literals are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def integer(text: str) -> int:
    """An argparse type: a decimal integer."""
    try:
        return int(text.strip(), 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def output_file(parser: argparse.ArgumentParser, *flags: str, suffixes: Sequence[str] | None = None,
                **kwargs) -> None:
    """Add an output-file option; :func:`main` validates it before the command runs."""
    action = parser.add_argument(*flags, **kwargs)
    parser._fullcar_outputs = getattr(parser, "_fullcar_outputs", []) + [("file", action.dest, flags[-1], suffixes)]
    parser.set_defaults(_outputs=parser._fullcar_outputs)


def output_dir(parser: argparse.ArgumentParser, *flags: str, **kwargs) -> None:
    """Add an output-folder option; :func:`main` validates it before the command runs."""
    action = parser.add_argument(*flags, **kwargs)
    parser._fullcar_outputs = getattr(parser, "_fullcar_outputs", []) + [("dir", action.dest, flags[-1], None)]
    parser.set_defaults(_outputs=parser._fullcar_outputs)


def _figure_suffixes() -> tuple[str, ...]:
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(f".{k}" for k in FigureCanvasBase.get_supported_filetypes()))


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:
    """The command-line parser; built once per process (argparse parsers are reusable)."""
    parser = _Parser(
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
    output_file(p, "-o", "--output", help="write to this file instead of standard output")
    p.add_argument("--exit-zero", action="store_true", help="exit 0 even when there are findings (default: 1)")
    p.set_defaults(run=_check_paper)

    p = sub.add_parser("generate", help="render the NumPy model modules from the specs into generated/")
    p.add_argument("models", nargs="*", metavar="MODEL", help="shipped model names or spec .toml paths (default: all)")
    p.add_argument("--check", action="store_true", help="exit 1 with a diff if generated/ is stale")
    output_dir(p, "--out", help="output folder (default: the generated/ package)")
    p.set_defaults(run=_generate)

    p = sub.add_parser("params", help="write a complete, commented parameter set for a model (TOML), to edit")
    p.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    p.add_argument("--seat", choices=SEAT_RULES, default="lump", metavar="SEAT_RULE",
                   help="seatless models: lump the default car's seat into the body or drop it (%(choices)s; "
                   "default %(default)s, as in modes and design)")
    output_file(p, "-o", "--output", suffixes=(".toml",), help="TOML file (default: standard output)")
    p.set_defaults(run=_params)

    p = sub.add_parser("export", help="write a model's numeric matrices (JSON, MATLAB .mat or CSV)")
    p.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--format", choices=("json", "mat", "csv"), default="json")
    output_file(p, "-o", "--output", help="output file (default: standard output; .mat needs a file)")
    p.set_defaults(run=_export)

    p = sub.add_parser("road", help="synthesize an ISO 8608 random road under a model's wheels (CSV)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class A-H (default C)")
    p.add_argument("--gd0", type=number, help="G_d(n0) in m^3 instead of a class")
    p.add_argument("--waviness", type=number, default=2.0, help="w (default 2)")
    p.add_argument("--speed", type=number, required=True, help="m/s")
    p.add_argument("--length", type=number, required=True, help="distance, m")
    p.add_argument("--dx", type=number, default=0.05, help="distance step, m (default 0.05)")
    p.add_argument("--seed", type=integer, help="random seed, an integer >= 0 (same seed, same road)")
    p.add_argument("--coherence", choices=COHERENCE, default="isotropic", metavar="COHERENCE",
                   help="left/right coherence of the tracks: %(choices)s (default %(default)s)")
    p.add_argument("--method", choices=METHODS, default="ifft", metavar="METHOD",
                   help="synthesis: %(choices)s (default %(default)s)")
    p.add_argument("--model", default="full8", help="model whose wheel positions to use (default full8): " + _MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    output_file(p, "-o", "--output", help="CSV file (default: standard output)")
    p.set_defaults(run=_road)

    p = sub.add_parser("modes", help="natural frequencies, damping ratios and mode shapes of a model")
    p.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--seat", choices=SEAT_RULES, default="lump", metavar="SEAT_RULE",
                   help="seatless models: lump the default car's seat into the body or drop it (%(choices)s; "
                   "default %(default)s, as in design and compare)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    output_file(p, "--plot", metavar="PNG", suffixes=_LAZY_FIGURE_SUFFIXES,
                help="also save a mode-shape figure (.png, .pdf, .svg ...)")
    p.set_defaults(run=_modes)

    p = sub.add_parser("simulate", help="random-road time simulation with ISO 2631-1 metrics (CSV, PNG, JSON)")
    p.add_argument("model", metavar="MODEL")
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--road", dest="road_class", default="C", help="ISO 8608 class A-H (default C)")
    p.add_argument("--speed", type=float, default=20.0, help="m/s (default 20)")
    p.add_argument("--duration", type=float, default=60.0, help="s (default 60)")
    p.add_argument("--fs", type=float, default=500.0, help="sampling rate, Hz (default 500)")
    p.add_argument("--seed", type=int, help="random seed >= 0 (same seed, same road; default: drawn and recorded)")
    p.add_argument("--coherence", choices=COHERENCE, default="isotropic", metavar="COHERENCE",
                   help="left/right coherence of the tracks: %(choices)s (default %(default)s)")
    p.add_argument("--skip", type=float, default=5.0, help="seconds left out of the metrics (default 5)")
    p.add_argument("--gain", help="controller JSON written by `fullcar design` (default: passive)")
    p.add_argument("--limits", help="TOML file with a [limits] table (default: the default car's limits)")
    p.add_argument("--with-limits", action="store_true",
                   help="also simulate the same road with the limits (stops, lift-off, dampers, actuators)")
    p.add_argument("--semi-active", metavar="SCHEME",
                   help="with limits, semi-active dampers under this scheme (e.g. skyhook) on the passive car")
    output_dir(p, "-o", "--out", default="out/simulate", help="folder for ride.csv, ride.png and summary.json, "
               "written as one set (default out/simulate)")
    p.set_defaults(run=_simulate)

    p = sub.add_parser("paper", help="reproduce Li & Chen (2002): models, LQ control, random and step roads")
    output_dir(p, "-o", "--out", default="out/paper", help="folder for figures, CSV and JSON (default out/paper)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 road class (default C)")
    p.add_argument("--speed", type=number, default=20.0, help="m/s (default 20, the paper's 72 km/h)")
    p.set_defaults(run=_paper)

    p = sub.add_parser("design", help="design a road-aware LQ controller on a model (gain JSON)")
    p.add_argument("model", metavar="MODEL", help="the design model, e.g. full7: " + _MODEL_HELP)
    p.add_argument("--scheme", required=True, help="a shipped scheme (comfort, balanced, road-holding, li-chen) "
                   "or a scheme .toml file")
    road = p.add_mutually_exclusive_group()
    road.add_argument("--preview", action="store_true", help="wheelbase preview in the road model")
    road.add_argument("--coherence-form", nargs="?", const=_BARE, choices=COHERENCE_FORMS, metavar="FORM",
                      help="preview plus left/right coherence in the road model; FORM: %(choices)s (default "
                      "the first, the coherence filters; correlated: correlated noise)")
    p.add_argument("--coherence", action=_Renamed, new="--coherence-form", allowed=COHERENCE_FORMS)
    road.add_argument("--no-preview", action="store_true", help="no road knowledge (independent wheel inputs)")
    p.add_argument("--speed", type=number, default=20.0, help="m/s: the wheelbase delays (default 20)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class for the design RMS (default C)")
    p.add_argument("--plant", help="also state the margins on this model (e.g. full8)")
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--seat", choices=SEAT_RULES, default="lump", metavar="SEAT_RULE",
                   help="seatless models: lump the default car's seat into the body or drop it (%(choices)s; "
                   "default %(default)s)")
    p.add_argument("--sensors", metavar="FILE|NAME", help="an output feedback (LQG) from this sensor set: "
                   "production, production+preview, full-state, or a sensor-set .toml file")
    p.add_argument("--rate", type=number, metavar="HZ", help="with --sensors: the discrete controller at this "
                   "sample rate (1 Hz to 100 kHz), one sample of computation delay (-o .json or .mat)")
    p.add_argument("--recovery", type=number, default=0.0, metavar="N2_PER_HZ",
                   help="with --sensors: loop-transfer recovery noise at the actuators (default 0: none)")
    output_file(p, "-o", "--output", suffixes=(".json", ".mat"), help="gain JSON file, or with --rate .json/.mat "
                "(default: standard output)")
    p.set_defaults(run=_design)

    p = sub.add_parser("compare", help="compare passive and control schemes x road models on a plant")
    p.add_argument("--schemes", nargs="+", default=["comfort", "balanced", "road-holding", "li-chen"],
                   help="shipped scheme names or .toml files (default: the four shipped)")
    p.add_argument("--variants", nargs="+", choices=VARIANTS, metavar="VARIANT",
                   help="road models of the designs: %(choices)s (default: all)")
    p.add_argument("--plant", default="full8", help="the car the controllers act on (default full8): " + _MODEL_HELP)
    p.add_argument("--design-model", default="full7", help="the model they are designed on (default full7)")
    p.add_argument("--seat", choices=SEAT_RULES, default="lump", metavar="SEAT_RULE",
                   help="seatless models: %(choices)s (default %(default)s)")
    p.add_argument("--params", help=_PARAMS_HELP)
    p.add_argument("--speed", type=number, default=20.0, help="m/s (default 20)")
    p.add_argument("--class", dest="road_class", default="C", help="ISO 8608 road class (default C)")
    p.add_argument("--no-absolute", action="store_true", help="leave out the paper's absolute-law contrast")
    p.add_argument("--time-domain", type=number, default=0.0, metavar="SECONDS",
                   help="also simulate this long a random road with saturating actuators (default 0: skip)")
    p.add_argument("--sensors", metavar="FILE|NAME", help="also per scheme: full-state LQ, LQG with this sensor "
                   "set and at --rate, on one road model (estimation.csv)")
    p.add_argument("--rate", type=number, default=1000.0, metavar="HZ", help="sample rate with --sensors (default 1000)")
    p.add_argument("--limits", help="TOML file with a [limits] table (default: the default car's limits)")
    p.add_argument("--with-limits", action="store_true",
                   help="also simulate the passive car with and without the limits (random road and step)")
    p.add_argument("--semi-active", nargs="+", default=[], metavar="SCHEME",
                   help="semi-active schemes to add to the run with limits (e.g. skyhook clipped-optimal)")
    output_dir(p, "-o", "--out", default="out/compare", help="folder for comparison.csv/.json and plots")
    p.set_defaults(run=_compare)

    p = sub.add_parser("sweep", help="run a parameter x speed x road x scheme sweep on Dask (Parquet chunks)")
    p.add_argument("spec", metavar="SPEC", help="sweep spec .toml (see docs/sweeps.md)")
    output_dir(p, "-o", "--output", help="results folder (default: the spec's output)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 "
                   "(default: a local cluster of worker processes)")
    p.add_argument("--workers", type=integer, help="worker processes of the local cluster (default 2)")
    p.add_argument("--resume", action="store_true", help="finish a sweep started in the results folder")
    p.set_defaults(run=_sweep)

    p = sub.add_parser("sweep-report", help="trade-off plots, Pareto front, sensitivity and summary of a sweep")
    p.add_argument("results", metavar="RESULTS", help="a sweep results folder")
    output_dir(p, "-o", "--out", required=True, help="folder for the plots and summary.csv")
    p.set_defaults(run=_sweep_report)
    return parser


_LAZY_FIGURE_SUFFIXES = "figure"  # resolved by matplotlib when the option is used


def _check_outputs(args: argparse.Namespace) -> None:
    """Every output path of the command is writable, before any work starts."""
    from fullcar.files import check_output_dir, check_output_file

    for kind, dest, flag, suffixes in getattr(args, "_outputs", ()):
        value = getattr(args, dest, None)
        if value is None:
            continue
        if kind == "dir":
            check_output_dir(value, flag=flag)
        else:
            check_output_file(value, flag=flag,
                              suffixes=_figure_suffixes() if suffixes == _LAZY_FIGURE_SUFFIXES else suffixes)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so that partial outputs are cleaned up."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    raise Terminated(signum)


def _install_signal_handlers() -> dict:
    if threading.current_thread() is not threading.main_thread():
        return {}
    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signum = getattr(signal, name)
            previous[signum] = signal.signal(signum, _terminate)
    return previous


def _interruption(exc: BaseException) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt (or :class:`Terminated`) among ``exc``'s causes and contexts, if any."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _interrupted(command: str, exc: KeyboardInterrupt) -> int:
    signum = exc.signum if isinstance(exc, Terminated) else signal.SIGINT
    print(f"{command}: interrupted ({signal.Signals(signum).name}); no output file was changed "
          "unless its 'wrote' line was printed", file=sys.stderr)
    return 128 + int(signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring).

    Bad input of any kind is a :class:`~fullcar.errors.FullcarError`, printed on
    one line; any other exception is a bug, printed with its traceback.
    """
    command = "fullcar"
    # The CLI only writes figures to files: a non-interactive backend, unless the user chose one.
    os.environ.setdefault("MPLBACKEND", "Agg")
    previous = _install_signal_handlers()
    try:
        try:
            args = _parser().parse_args(argv)
        except SystemExit as exc:  # --help and --version
            return exc.code if isinstance(exc.code, int) else EXIT_OK
        command = f"fullcar {args.command}"
        _check_outputs(args)
        return args.run(args)
    except FullcarError as exc:
        print(f"{getattr(exc, 'prog', command)}: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except BrokenPipeError:
        # The reader of standard output went away (`fullcar road ... | head`): not an error.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return EXIT_OK
    except OSError as exc:  # the environment (disk full, permissions), not the program
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_INPUT
    except MemoryError:
        print(f"{command}: error: out of memory: the input asks for more memory than this machine has free; "
              "give smaller sizes (the budgets in docs/errors.md say which)", file=sys.stderr)
        return EXIT_INPUT
    except RecursionError:
        print(f"{command}: error: the input is nested too deeply to process (a recursion limit was reached); "
              "simplify it", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt as exc:
        return _interrupted(command, exc)
    except Exception as exc:
        cause = _interruption(exc)
        if cause is not None:  # a signal inside an extension module's import surfaces as its ImportError
            return _interrupted(command, cause)
        traceback.print_exc()
        print(f"{command}: internal error: this is a bug in fullcar, not a problem with your input. Please "
              "report it with the command line and the traceback above.", file=sys.stderr)
        return EXIT_BUG
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == "__main__":
    sys.exit(main())
