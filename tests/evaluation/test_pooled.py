"""Pooling `rrs ablate` seeds: success mean +- standard error, probe means, bad input."""

from __future__ import annotations

import json

import pytest

from examples.evaluation.pooled import pool_ablations
from rrs.cli import main
from rrs.core.errors import DatasetError


def _entry(outcomes: list[str], probe: dict | None = None) -> dict:
    per = [{"episode": f"id-{k:02d}", "outcome": o} for k, o in enumerate(outcomes)]
    entry = {"successes": outcomes.count("success"), "episodes": len(outcomes),
             "per_episode": per}  # fmt: skip
    return entry | ({"probe": probe} if probe else {})


def _probe(samples: int, new: float) -> dict:
    return {"samples": samples, "new_error_m": new, "orig_error_m": 0.1,
            "closer_fraction": 0.5, "completion": 0.2}  # fmt: skip


def _seed_dir(root, name, results):
    d = root / name
    d.mkdir()
    (d / "eval.json").write_text(json.dumps({"results": results, "splits": list(results)}))
    return d


@pytest.fixture
def two_seeds(tmp_path):
    s, t = "success", "timeout"
    a = _seed_dir(tmp_path, "seed0", {  # rrs first, as `rrs eval --json` sorts the names
        "rrs": {"id": _entry([s, s, s, s], _probe(30, 0.10)), "layout": _entry([s, t])},
        "plain": {"id": _entry([s, s, s, t], _probe(10, 0.20)), "layout": _entry([t, t])},
    })  # fmt: skip
    b = _seed_dir(tmp_path, "seed1", {
        "plain": {"id": _entry([s, t, t, t], _probe(10, 0.40)), "layout": _entry([t, t])},
        "rrs": {"id": _entry([s, s, s, s], _probe(10, 0.30)), "layout": _entry([s, s])},
    })  # fmt: skip
    return a, b


def test_pooled_success_is_the_mean_of_all_episodes_with_its_standard_error(two_seeds):
    pooled = pool_ablations(two_seeds)
    assert pooled.variants == ["plain", "rrs"] and pooled.splits == ["id", "layout"]
    plain_id = pooled.cells["plain"]["id"]
    # 4 of 8 episodes: p = 0.5, SE = sqrt(0.5 * 0.5 / 7)
    assert (plain_id.successes, plain_id.episodes) == (4, 8)
    assert plain_id.mean == 0.5 and plain_id.stderr == pytest.approx(0.188982, abs=1e-6)
    assert plain_id.per_seed == ((3, 4), (1, 4))
    # every success: no spread
    assert pooled.cells["rrs"]["id"].stderr == 0.0
    # all splits: rrs 8 + 3 of 12 = 11/12, SE = sqrt(11/12 * 1/12 / 11)
    every = pooled.cells["rrs"]["all"]
    assert (every.successes, every.episodes) == (11, 12)
    assert every.stderr == pytest.approx(0.083333, abs=1e-6)
    assert pooled.cells["plain"]["all"].per_seed == ((3, 6), (1, 6))


def test_pooled_probe_weights_seeds_by_queries_and_spreads_over_seeds(two_seeds):
    probe = pool_ablations(two_seeds).probe
    assert set(probe["rrs"]) == {"id"}  # layout has no probe entries
    rrs = probe["rrs"]["id"]
    # (30 * 0.10 + 10 * 0.30) / 40; SE of the seed means 0.10, 0.30: 0.1414 / sqrt(2)
    assert rrs.samples == 40 and rrs.mean["new_error_m"] == pytest.approx(0.15)
    assert rrs.stderr["new_error_m"] == pytest.approx(0.1, abs=1e-9)
    assert rrs.stderr["orig_error_m"] == 0.0


def test_pooling_rejects_seeds_that_evaluated_other_splits(two_seeds, tmp_path):
    odd = _seed_dir(tmp_path, "odd", {"plain": {"id": _entry(["success"])},
                                      "rrs": {"id": _entry(["success"])}})  # fmt: skip
    with pytest.raises(DatasetError, match="odd/eval.json: variants/splits"):
        pool_ablations([*two_seeds, odd])
    twice = _seed_dir(
        tmp_path,
        "twice",
        {"plain": {"id": {"per_episode": [{"episode": "id-00", "outcome": "success"}] * 2}}},
    )
    with pytest.raises(DatasetError, match="plain/id lists an episode twice"):
        pool_ablations([twice])


def test_rrs_ablate_report_writes_table_chart_and_json(two_seeds, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["ablate-report", *map(str, two_seeds), "--out", str(out)]) == 0
    md = (out / "pooled.md").read_text()
    assert "| plain | 50.0 ± 18.9 (4/8) | 0.0 ± 0.0 (0/4) | 33.3 ± 14.2 (4/12) |" in md
    assert "| rrs | id | 40 | 15.0 ± 10.0 |" in md
    assert (out / "pooled.png").read_bytes()[:4] == b"\x89PNG"
    back = json.loads((out / "pooled.json").read_text())
    assert back["success"]["rrs"]["layout"]["per_seed"] == [[1, 2], [2, 2]]
    assert main(["ablate-report", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "missing: no eval.json" in capsys.readouterr().err
