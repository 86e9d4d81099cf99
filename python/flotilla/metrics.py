"""A training run's metrics.csv (RUN_DIR/metrics.csv, written by flotilla-learner)."""

import csv
import os

import numpy as np


def read_metrics(run_dir):
    """Returns {column: numpy array} for RUN_DIR/metrics.csv, one entry per row, in order.

    Numeric columns are float64 arrays; others stay strings. A curriculum run keeps one
    metrics.csv per stage folder: pass the stage's folder."""
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no metrics.csv (is {run_dir} a run folder?)")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty (no header line)")
    header, body = rows[0], rows[1:]
    for n, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{n}: {len(row)} fields, the header has {len(header)}")
    out = {}
    for c, name in enumerate(header):
        column = [row[c] for row in body]
        try:
            out[name] = np.array([float(v) for v in column], dtype=np.float64)
        except ValueError:
            out[name] = np.array(column)
    return out
