"""The reproduction of Li & Chen (2002): the runs, the claims' verdicts, the figures and the paper check's cache.

* :mod:`.reproduce` — :func:`~fullcar.paper.reproduce.reproduce`, the runs behind ``fullcar paper``.
* :mod:`.report` — the paper's claims, each with the numbers that bear on it and a verdict.
* :mod:`.figures` — the paper's figures.
* :mod:`.checkcache` — the printed equations' check, cached by the derivation's inputs.

Import from the modules (``from fullcar.paper.reproduce import reproduce``): the
package re-exports nothing, so that no name hides its module.
"""
