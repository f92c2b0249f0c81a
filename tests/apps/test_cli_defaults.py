"""Small CLI contracts: margins printed rounded with "none" for an unbounded one, and one
``--seat`` default (lump) across the commands that take a seatless model.

Reference: the LQ guarantee itself: a full-state LQ loop keeps its gain margin
interval [1/2, ∞) (Safonov & Athans 1977), so the printed interval is "[0.5, none]".
"""

import pytest

from fullcar.cli import _parser


@pytest.mark.slow
def test_design_prints_the_lq_gain_margin_rounded_and_none_for_unbounded(cli):
    result = cli("design", "full7", "--scheme", "comfort", "--no-preview")
    assert result.returncode == 0, result.stderr
    assert "gain margin [0.5, none]" in result.stderr


def test_seat_defaults_agree_across_commands():
    sub = next(a for a in _parser()._actions if a.dest == "command").choices
    defaults = {name: next(a.default for a in sub[name]._actions if a.dest == "seat")
                for name in ("modes", "design", "compare", "params")}
    assert set(defaults.values()) == {"lump"}, defaults


def test_a_signal_inside_an_import_is_an_interruption_not_a_bug(monkeypatch, capsys):
    """SIGTERM raised while an extension module initialises reaches the CLI as that module's ImportError, its
    cause the Terminated exception: the exit status is 128 + 15 with the one-line interruption message."""
    import signal

    from fullcar import cli

    def run(args):
        try:
            raise cli.Terminated(signal.SIGTERM)
        except cli.Terminated as exc:
            raise ImportError("initialization failed") from exc

    monkeypatch.setattr(cli, "_check_outputs", lambda args: None)
    parser = cli._parser()
    monkeypatch.setattr(cli, "_parser", lambda: parser)
    monkeypatch.setattr(parser, "parse_args", lambda argv: type("A", (), {"command": "paper", "run": staticmethod(run)})())
    assert cli.main(["paper"]) == 128 + signal.SIGTERM
    err = capsys.readouterr().err
    assert "interrupted (SIGTERM)" in err and "Traceback" not in err
