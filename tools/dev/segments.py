"""Command-line options shared by the per-segment diagnosis tools of tools/dev
(segment_accuracy.py, igmsra_weights.py): the training seeds and the segment
edges, checked the same way in both."""
from __future__ import annotations

import argparse
import os


def add_options(ap: argparse.ArgumentParser) -> None:
    """Positional scenario and radar, and --edges, --seed0, --seeds."""
    ap.add_argument('scenario', help='a scenario of scenarios/, without .toml (e.g. outliers)')
    ap.add_argument('radar', type=int, help='radar id (not the main radar)')
    ap.add_argument('--edges', default='0,600,1200,1801',
                    help='segment edges, s of scenario time, comma separated')
    ap.add_argument('--seed0', type=int, default=int(os.environ.get('SEED0', '1000')),
                    help='first seed (1000 and up)')
    ap.add_argument('--seeds', type=int, default=int(os.environ.get('NSEEDS', '16')),
                    help='number of seeds')


def checked_edges(ap: argparse.ArgumentParser, a: argparse.Namespace) -> list[float]:
    """The segment edges; exits through ap.error on a reported seed (0..999)
    or edges that are not at least two increasing values."""
    if a.seed0 < 1000:
        ap.error('seeds 0..999 are the reported ones: --seed0 must be 1000 or more')
    try:
        edges = [float(x) for x in a.edges.split(',')]
    except ValueError:
        ap.error(f'--edges: not a comma-separated list of numbers: {a.edges!r}')
    if len(edges) < 2 or any(b <= e for e, b in zip(edges, edges[1:])):
        ap.error('--edges needs at least two increasing values')
    return edges
