"""The reproduction of Li & Chen (2002): the runs, the claims' verdicts, the figures and the paper check's cache.

* :mod:`.reproduce` — :func:`reproduce`, the runs behind ``fullcar paper``.
* :mod:`.report` — the paper's claims, each with the numbers that bear on it and a verdict.
* :mod:`.figures` — the paper's figures.
* :mod:`.checkcache` — the printed equations' check, cached by the derivation's inputs.
"""

from .reproduce import PaperResults, PaperSetup, reproduce

__all__ = ["PaperResults", "PaperSetup", "reproduce"]
