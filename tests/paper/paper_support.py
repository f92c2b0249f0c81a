"""What the paper tests share: the quick setup, stand-in findings and a CSV reader."""

import csv

from fullcar.paper.reproduce import PaperSetup

#: A coarser grid and sampling than the default: the same pipeline, a fraction of the cost.
QUICK = PaperSetup(n_frequencies=300, step_dt=0.002)
FINDINGS = [{"equation": 5, "term": "y5", "kind": "missing-term"},
            {"equation": 0, "term": "y2", "kind": "text-definition"}]


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))
