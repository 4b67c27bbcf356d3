"""The quadruped protocol over several seeds: which of its conclusions hold for every seed.

One protocol (:func:`~odolab.experiments.quadruped.quadruped_protocol`) is one draw of
floors, servo wear, sensor noise and camera readings, and one evolutionary search.  A
:class:`SeedStudy` repeats it for consecutive seeds and reports each ratio per seed with its
median and range, and, per group of test walks, a paired test of MBO's per-walk error against
each baseline's (Wilcoxon signed-rank, the walks of every seed pooled).

Two ratios summarise a group, and they differ:

* the *median of ratios* (:meth:`~odolab.experiments.quadruped.QuadrupedResult.median_ratio`,
  the acceptance figure): the median over the walks of MBO's error over the baseline's;
* the *ratio of medians*: MBO's median error over the baseline's median error.

A study takes a minute or more, longer than a notebook may, so the ones that notebook 04 shows
are stored with the package (:data:`STORED`, read by :func:`stored`): seeds 0–5 with the
notebook's short search and with the CLI's long one (:data:`SEARCHES`), and the ablation of the
two terms the simulated robot has and MBO's leg model lacks (:data:`ABLATION`).
``tests/test_seeds.py`` recomputes them; after a change that moves them, :func:`write_stored`
writes them anew.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from typing import NamedTuple

import numpy as np

from odolab._validate import check_positive_int, check_seed
from odolab.experiments.quadruped import quadruped_protocol
from odolab.experiments.walks import WalkSetup

GROUPS = ("steady", "sequence", "mixed")
"""The groups of test walks (:attr:`~odolab.experiments.quadruped.Case.group`)."""
BASELINES = ("direct", "direct_engine")
"""MBO's baselines: the command map (GT04, the paper's) and the engine-speed map (the kit's)."""
SEARCHES = {"notebook": {"maxiter": 15, "popsize": 6}, "cli": {"maxiter": 60, "popsize": 8}}
"""The evolutionary searches of the stored studies: notebook 04's and ``odolab quadruped``'s defaults."""
STORED_SEEDS = 6
"""The stored studies' seeds: 0 to 5."""
ABLATION = {"none": {"backlash": 0.0, "knee_twist": 0.0}, "play": {"knee_twist": 0.0}, "twist": {"backlash": 0.0}}
"""The stored ablation, with the notebook's search: the robot without the two terms its leg model
lacks (:class:`~odolab.experiments.walks.WalkSetup`'s ``backlash`` and ``knee_twist``), with
the gearboxes' play only, and with the knees' twist only; with both it is the ``notebook`` study."""
STORED = resources.files("odolab.experiments") / "quadruped_seeds.json"
"""The stored studies: {search name: :meth:`SeedStudy.to_dict`, "ablation": {variant: the same}}."""


class GroupTest(NamedTuple):
    """MBO against one baseline on one group of walks, over every seed's walks.

    ``n`` walks, MBO's error the smaller in ``wins`` of them; ``median_difference`` is the
    median of MBO's combined error minus the baseline's (mm, 10 mm per °); ``statistic`` and
    ``p`` are scipy's two-sided Wilcoxon signed-rank test of those differences.
    """

    group: str
    baseline: str
    n: int
    wins: int
    median_difference: float
    statistic: float
    p: float


def ratio_of_medians(result, baseline="direct", groups=("sequence", "mixed")):
    """MBO's median combined error over ``baseline``'s, over the walks of ``groups``."""
    cases = [c for c in result.cases if c.group in groups]
    return float(np.median([c.error("mbo")["combined"] for c in cases])
                 / np.median([c.error(baseline)["combined"] for c in cases]))


def ratios(result):
    """{name: value} of one protocol's ratios: today's two acceptance figures, then per group and
    baseline the median of ratios (``median_ratio/…``) and the ratio of medians (``ratio_of_medians/…``).
    """
    out = {"mbo_over_direct": result.mbo_over_direct, "mbo_over_direct_engine": result.mbo_over_direct_engine}
    for group in GROUPS:
        for baseline in BASELINES:
            out[f"median_ratio/{group}/{baseline}"] = result.median_ratio(baseline, (group,))
            out[f"ratio_of_medians/{group}/{baseline}"] = ratio_of_medians(result, baseline, (group,))
    return out


@dataclass(frozen=True)
class SeedStudy:
    """The protocol's results for consecutive seeds (``results[i]`` used seed ``seeds[i]``)."""

    seeds: tuple
    results: tuple

    def to_dict(self):
        """The study's figures as JSON-ready data: its seeds and search, each seed's :func:`ratios`,
        their :meth:`summary` and the :meth:`paired_tests` (what :func:`stored` reads back).
        """
        fits = [r.fit for r in self.results]
        return {"seeds": list(self.seeds), "generations": fits[0].generations if fits[0] else None,
                "per_seed": self.per_seed(), "summary": self.summary(),
                "paired_tests": [t._asdict() for t in self.paired_tests()]}

    def per_seed(self):
        """[{name: value}, …]: :func:`ratios` of each seed's protocol."""
        return [ratios(r) for r in self.results]

    def summary(self):
        """{name: {"median", "min", "max"}} of each ratio over the seeds."""
        table = self.per_seed()
        return {name: {"median": float(np.median(v)), "min": float(np.min(v)), "max": float(np.max(v))}
                for name in table[0] for v in [[row[name] for row in table]]}

    def paired_tests(self):
        """[:class:`GroupTest`, …] for every group and baseline, the walks of all seeds pooled."""
        from scipy import stats  # here, not at the top: scipy.stats is slow to import
        out = []
        for group in GROUPS:
            cases = [c for r in self.results for c in r.cases if c.group == group]
            for baseline in BASELINES:
                d = np.array([c.error("mbo")["combined"] - c.error(baseline)["combined"] for c in cases])
                test = stats.wilcoxon(d)
                out.append(GroupTest(group, baseline, len(d), int((d < 0).sum()), float(np.median(d)),
                                     float(test.statistic), float(test.pvalue)))
        return out


def seed_study(setup=WalkSetup(), seed=0, seeds=6, maxiter=60, popsize=8, progress=False):
    """Run the quadruped protocol for ``seeds`` consecutive seeds from ``seed``; a :class:`SeedStudy`.

    ``setup``, ``maxiter``, ``popsize`` and ``progress`` as for
    :func:`~odolab.experiments.quadruped.quadruped_protocol`; ``seeds`` from 1 to 100.
    """
    chosen = tuple(range(check_seed(seed), check_seed(seed) + check_positive_int("seeds", seeds, 100)))
    return SeedStudy(chosen, tuple(quadruped_protocol(setup, seed=s, maxiter=maxiter, popsize=popsize,
                                                      progress=progress) for s in chosen))


def stored():
    """The studies stored with the package: {search name (:data:`SEARCHES`): :meth:`SeedStudy.to_dict`,
    "ablation": {variant (:data:`ABLATION`): the same}}.
    """
    return json.loads(STORED.read_text(encoding="utf-8"))


def write_stored(path=None):
    """Compute the stored studies (ten minutes) and write them to ``path`` (default :data:`STORED`)."""
    studies = {name: seed_study(seeds=STORED_SEEDS, **search).to_dict() for name, search in SEARCHES.items()}
    studies["ablation"] = {name: seed_study(WalkSetup(**terms), seeds=STORED_SEEDS, **SEARCHES["notebook"]).to_dict()
                           for name, terms in ABLATION.items()}
    with open(path or STORED, "w", encoding="utf-8") as f:
        json.dump(studies, f, indent=1, ensure_ascii=False)
        f.write("\n")
