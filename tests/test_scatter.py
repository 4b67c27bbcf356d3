"""How much the line and spin tests scatter, beside the TwinCAT paper's Tables 1–5 (issue 20, item 9)."""
import numpy as np
import pytest

from odolab.calibration import twincat
from odolab.course import tables
from odolab.errors import FloorNoise, MeasurementNoise
from odolab.experiments import Setup
from odolab.experiments import scatter as sc


def test_the_stored_study_is_what_the_kit_computes():
    fresh = sc.scatter_study(seeds=2, runs=sc.STORED_RUNS)
    stored = sc.stored()
    assert stored.seeds == tuple(range(sc.STORED_SEEDS)) and stored.runs == sc.STORED_RUNS
    assert np.allclose(stored.per_seed[:2], fresh.per_seed, rtol=0.02)


def test_each_test_scatters_like_each_of_the_papers_tables_within_a_factor_of_2():
    study = sc.stored()
    kit, paper = study.pooled(), twincat.paper_scatter()
    assert study.dof == 180
    for table, test in twincat.PAPER_SCATTER_TESTS.items():
        assert 0.5 <= kit[test] / paper[table] <= 2, (table, kit[test], paper[table])
    for test, sd in kit.items():                     # and so does the whole 95 % interval of the kit's σ
        low, high = sc.interval(sd, study.dof)
        tables_of_test = [paper[t] for t, x in twincat.PAPER_SCATTER_TESTS.items() if x == test]
        assert low >= max(tables_of_test) / 2 and high <= 2 * min(tables_of_test), (test, low, high)


def test_the_study_recovers_the_protractors_sigma_on_an_ideal_robot():
    sigma = np.radians(0.8)
    setup = Setup(floor=FloorNoise(texture=0.0),
                  measurement=MeasurementNoise(protractor_sigma=sigma, protractor_resolution=0.0,
                                               ruler_sigma=0.001, ruler_resolution=0.0))
    study = sc.scatter_study(seeds=3, runs=20, setup=setup, model="kinematic")
    pooled = study.pooled()
    for test, truth in (("spin360", np.degrees(sigma)), ("spin1080", np.degrees(sigma)), ("line", np.sqrt(2))):
        low, high = sc.interval(pooled[test], study.dof, level=0.999)
        assert low <= truth <= high, (test, pooled[test], truth)


def test_a_study_round_trips_through_json():
    study = sc.ScatterStudy((3, 4), 5, np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]), np.array([[1, 2, 3], [4, 5, 6.]]))
    again = sc.ScatterStudy.from_dict(study.to_dict())
    assert again.seeds == study.seeds and again.runs == 5
    assert np.array_equal(again.per_seed, study.per_seed) and np.array_equal(again.offsets, study.offsets)
    assert study.pooled()["line"] == pytest.approx(np.sqrt((0.1 ** 2 + 0.4 ** 2) / 2))


def test_sessions_that_differ_by_more_than_their_runs_scatter_have_a_between_part():
    rng = np.random.default_rng(3)
    offsets = rng.normal(0.0, 2.0, (400, 3))                   # each session's own offset: s.d. 2
    offsets[:, 0] = rng.normal(0.0, 1.0 / np.sqrt(10), 400)    # the line: only its ten runs' scatter
    study = sc.ScatterStudy(tuple(range(400)), 10, np.ones((400, 3)), offsets)
    between, of_mean = study.between(), study.of_mean(3)
    assert between["spin360"] == pytest.approx(np.sqrt(4 - 0.1), rel=0.1) and between["line"] < 0.1
    assert of_mean["line"] == pytest.approx(1 / np.sqrt(3), rel=0.05)
    assert of_mean["spin1080"] == pytest.approx(np.hypot(1 / np.sqrt(3), between["spin1080"]))


@pytest.mark.parametrize("kwargs, match", [({"runs": 1}, "runs must be an integer in \\[2, 100\\]"),
                                           ({"runs": 101}, "runs must be an integer"),
                                           ({"seeds": 0}, "seeds must be an integer"),
                                           ({"seed": -1}, "seed")])
def test_a_bad_study_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sc.scatter_study(**kwargs)


def test_the_table_gives_the_kits_figure_once_per_test_and_every_papers_table():
    text = tables.format_scatter({"line": 0.5, "spin360": 0.7, "spin1080": 0.6}, twincat.paper_scatter(),
                                 twincat.PAPER_SCATTER_TESTS)
    rows = text.splitlines()[2:]
    assert [r.split()[0] for r in rows if r.split()[0] in ("1", "360°", "1080°")] == ["1", "360°", "1080°"]
    assert [f"Table {i}" in text for i in range(1, 6)] == [True] * 5
    assert "0.50 mm" in rows[0] and "0.65" in rows[0] and "1.73" in rows[1]     # 0.5 / 0.76, 0.5 / 0.29
