"""The quadruped protocol over several seeds: ratios per seed, their spread, paired tests."""
import json

import numpy as np
import pytest

from odolab import cli
from odolab.cli import commands
from odolab.experiments import quadruped as qx
from odolab.experiments import seeds as sx
from odolab.experiments import walks as wk

TRUE = np.array([1.0, 0.0, 0.0])                   # 1 m forward, in m and rad


def _case(group, mbo_mm, direct_mm, engine_mm=None):
    """A test walk whose methods err by the given distances (mm) along y."""
    def off(mm):
        return TRUE + [0.0, mm / 1000, 0.0]
    return qx.Case(f"walk {group}", group, TRUE, TRUE, off(direct_mm),
                   off(direct_mm if engine_mm is None else engine_mm), off(mbo_mm), off(direct_mm))


def _result(cases):
    return qx.QuadrupedResult(wk.WalkSetup(), (), (), tuple(cases), None, None, 0.0)


def test_median_of_ratios_and_ratio_of_medians_are_different_figures():
    cases = [_case("mixed", m, d) for m, d in ((1, 10), (10, 1), (10, 100))]   # ratios 0.1, 10, 0.1
    result = _result(cases)
    assert result.median_ratio("direct", ("mixed",)) == pytest.approx(0.1)
    assert sx.ratio_of_medians(result, "direct", ("mixed",)) == pytest.approx(1.0)   # 10 mm / 10 mm


def test_a_method_better_on_every_walk_of_every_seed_wins_its_paired_test():
    rng = np.random.default_rng(1)
    results = [_result([_case(g, 5 + rng.uniform(0, 2), 20 + rng.uniform(0, 20), 1 + rng.uniform(0, 1))
                        for g in sx.GROUPS for _ in range(4)]) for _ in range(3)]
    tests = {(t.group, t.baseline): t for t in sx.SeedStudy((0, 1, 2), tuple(results)).paired_tests()}
    assert set(tests) == {(g, b) for g in sx.GROUPS for b in sx.BASELINES}
    for group in sx.GROUPS:
        beats, loses = tests[group, "direct"], tests[group, "direct_engine"]
        assert beats.n == loses.n == 12                             # 4 walks × 3 seeds
        assert beats.wins == 12 and beats.median_difference < -10 and beats.p < 0.01
        assert loses.wins == 0 and loses.median_difference > 3 and loses.p < 0.01


def test_a_tie_is_not_significant():
    diffs = [-3, 3, -2, 2, -1, 1, -4, 4]
    results = [_result([_case(g, 10 + d, 10, 10 - d) for g in sx.GROUPS for d in diffs])]
    for t in sx.SeedStudy((0,), tuple(results)).paired_tests():
        assert t.wins == 4 and t.median_difference == pytest.approx(0.0, abs=1e-9) and t.p > 0.9


def test_summary_gives_each_ratios_median_and_range_over_the_seeds():
    results = [_result([_case(g, m, 10) for g in sx.GROUPS]) for m in (2, 4, 9)]    # ratios 0.2, 0.4, 0.9
    summary = sx.SeedStudy((0, 1, 2), tuple(results)).summary()
    for name in ("mbo_over_direct", "median_ratio/steady/direct", "ratio_of_medians/mixed/direct_engine"):
        assert summary[name] == pytest.approx({"median": 0.4, "min": 0.2, "max": 0.9})


@pytest.mark.parametrize("seeds", [0, 101, 2.5, True])
def test_seed_study_refuses_a_bad_number_of_seeds(seeds):
    with pytest.raises(ValueError, match="seeds"):
        sx.seed_study(seeds=seeds)


@pytest.fixture(scope="module")
def study():
    """Two seeds of the real protocol with a short search."""
    return sx.seed_study(seed=4, seeds=2, maxiter=2, popsize=2)


def test_each_seed_of_a_study_is_that_seeds_protocol(study):
    assert study.seeds == (4, 5)
    alone = qx.quadruped_protocol(seed=5, maxiter=2, popsize=2)
    assert study.per_seed()[1] == sx.ratios(alone)
    assert study.per_seed()[0] != study.per_seed()[1]


def test_cli_quadruped_seeds_json_has_per_seed_and_summary(study, monkeypatch, capsys):
    monkeypatch.setattr(commands, "seed_study", lambda setup, seed, seeds, maxiter, progress: study)
    assert cli.main(["quadruped", "--seed", "4", "--seeds", "2", "--generations", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [row["seed"] for row in out["per_seed"]] == [4, 5]
    for row in out["per_seed"]:                  # one object per seed, with a single run's keys
        assert {"experiment1", "experiment2", "mbo_over_direct", "mbo_over_direct_engine", "ratios"} <= set(row)
    assert out["summary"]["seeds"] == [4, 5]
    spread = out["summary"]["summary"]["mbo_over_direct"]
    assert spread["min"] <= spread["median"] <= spread["max"]
    assert len(out["summary"]["paired_tests"]) == 6
    assert cli.main(["quadruped", "--seeds", "2", "--generations", "2"]) == 0
    text = capsys.readouterr().out
    assert "Wilcoxon" in text and "median" in text and "     4" in text


def test_cli_refuses_zero_seeds(capsys):
    with pytest.raises(SystemExit):
        cli.main(["quadruped", "--seeds", "0"])
    assert "--seeds" in capsys.readouterr().err


def _assert_same_study(stored, fresh):
    assert stored["seeds"] == fresh["seeds"] and stored["generations"] == fresh["generations"]
    for a, b in zip(stored["per_seed"], fresh["per_seed"], strict=True):
        assert a.keys() == b.keys()
        assert np.allclose(list(a.values()), list(b.values()), atol=0.005), (a, b)
    for a, b in zip(stored["paired_tests"], fresh["paired_tests"], strict=True):
        assert (a["group"], a["baseline"], a["n"]) == (b["group"], b["baseline"], b["n"])
        assert abs(a["wins"] - b["wins"]) <= 1 and a["p"] == pytest.approx(b["p"], rel=0.2, abs=1e-6)


def test_the_stored_short_search_study_is_what_the_kit_computes():
    """Notebook 04 reads it; the whole study (about a minute) is recomputed."""
    fresh = sx.seed_study(seeds=sx.STORED_SEEDS, **sx.SEARCHES["notebook"]).to_dict()
    _assert_same_study(sx.stored()["notebook"], fresh)


def test_the_stored_long_search_study_begins_with_what_the_kit_computes():
    """Its first seed (the other five take minutes more)."""
    stored = sx.stored()["cli"]
    assert stored["seeds"] == list(range(sx.STORED_SEEDS))
    fresh = sx.ratios(qx.quadruped_protocol(seed=0, **sx.SEARCHES["cli"]))
    assert np.allclose([stored["per_seed"][0][k] for k in fresh], list(fresh.values()), atol=0.005)


@pytest.mark.parametrize("variant", list(sx.ABLATION))
def test_the_stored_ablation_begins_with_what_the_kit_computes(variant):
    """Each variant's first seed: the robot without the play, without the twist, or without both."""
    stored = sx.stored()["ablation"][variant]
    assert stored["seeds"] == list(range(sx.STORED_SEEDS))
    setup = wk.WalkSetup(**sx.ABLATION[variant])
    fresh = sx.ratios(qx.quadruped_protocol(setup, seed=0, **sx.SEARCHES["notebook"]))
    assert np.allclose([stored["per_seed"][0][k] for k in fresh], list(fresh.values()), atol=0.005)


def test_cli_quadruped_takes_the_two_terms_mbo_lacks(study, monkeypatch, capsys):
    seen = []
    monkeypatch.setattr(commands, "seed_study", lambda setup, **kw: seen.append(setup) or study)
    assert cli.main(["quadruped", "--seeds", "2", "--backlash", "0", "--knee-twist", "0.05", "--json"]) == 0
    assert (seen[0].backlash, seen[0].knee_twist) == (0.0, 0.05)
    assert json.loads(capsys.readouterr().out)["per_seed"][0]["knee_twist_rad"] == 0.08   # the study's own setup
    for bad in (["--backlash", "0.2"], ["--knee-twist", "-1"]):
        with pytest.raises(SystemExit):
            cli.main(["quadruped", *bad])
        assert bad[0] in capsys.readouterr().err
