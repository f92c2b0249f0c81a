"""forked.beside: a forked process and the in-process fallback give the same result; a failure there is
computed again here, so an error raises with its own type. robustness.other_conditions + assemble: one table
per condition, in conditions' order."""

import os
import sys

import pytest

from fullcar.paper.claims import claims, evaluate_claims
from fullcar.paper.forked import beside
from fullcar.paper.robustness import assemble, conditions, other_conditions
from paper_support import QUICK


class _Flat:
    """A stand-in run: every number the claims read is 1 (the verdicts then follow from the rules alone)."""

    def results(self):
        keys = {key for claim in claims(QUICK.scheme) for c in claim.conditions for key in (c.a, c.b)}
        return [{"case": c, "signal": s, "statistic": t, "unit": "-", "value": 1.0} for c, s, t in keys]


def _where(tag):
    return tag, os.getpid()


def test_result_comes_from_a_forked_process_and_equals_the_in_process_one(monkeypatch):
    tag, pid = beside(_where, "x")()
    assert tag == "x" and pid != os.getpid()  # computed in another process
    monkeypatch.setattr(sys, "platform", "win32")
    assert beside(_where, "x")() == ("x", os.getpid())


def test_a_failure_in_the_forked_process_is_computed_again_here():
    parent = os.getpid()

    def only_here():
        if os.getpid() != parent:
            raise RuntimeError("fails in the child only")
        return 42

    assert beside(only_here)() == 42

    def always():
        raise ValueError("bad")

    with pytest.raises(ValueError, match="bad"):
        beside(always)()


def test_other_conditions_and_assemble_give_one_table_per_condition_in_order():
    headline = evaluate_claims(_Flat().results(), QUICK.scheme)
    others = beside(other_conditions, QUICK, lambda s: _Flat())()
    table = assemble(QUICK, headline, others)
    assert list(table.claims) == conditions(QUICK)
    assert all([c.verdict for c in v] == [c.verdict for c in headline] for v in table.claims.values())


def test_the_forked_process_dies_on_sigterm_even_where_the_parent_raises_on_it():
    """The parent (the CLI) turns SIGTERM into an exception; the child must not inherit that, or at the
    parent's exit (which terminates it) it could block sending to a pipe no one reads."""
    import multiprocessing
    import signal
    import time

    def raising(signum, frame):
        raise RuntimeError("SIGTERM")

    previous = signal.signal(signal.SIGTERM, raising)
    try:
        before = set(multiprocessing.active_children())
        beside(time.sleep, 30.0)
        (child,) = set(multiprocessing.active_children()) - before
        time.sleep(0.2)  # into the sleep, past the handler's reset
        child.terminate()
        child.join(timeout=5.0)
        assert child.exitcode == -signal.SIGTERM
    finally:
        signal.signal(signal.SIGTERM, previous)


@pytest.mark.slow
def test_the_forked_process_ends_when_its_parent_is_killed_outright():
    """SIGKILL gives the parent no exit to terminate its children at: the kernel's parent-death signal does."""
    import signal
    import subprocess
    import textwrap
    import time

    code = textwrap.dedent("""
        import multiprocessing, time
        from fullcar.paper.forked import beside
        beside(time.sleep, 60.0)
        print(multiprocessing.active_children()[0].pid, flush=True)
        time.sleep(60.0)
    """)
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())

    def state():
        try:
            with open(f"/proc/{child}/stat") as handle:
                return handle.read().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return "gone"

    for _ in range(100):  # into its work (the sleep), past its start-up checks
        if state() == "S":
            break
        time.sleep(0.02)
    time.sleep(0.2)
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=10)
    for _ in range(100):
        if state() in ("Z", "X", "gone"):  # a zombie has ended
            break
        time.sleep(0.05)
    else:
        os.kill(child, signal.SIGKILL)
        raise AssertionError("the forked process outlived its killed parent")
