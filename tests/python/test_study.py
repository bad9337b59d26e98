"""microbed.map and microbed.sweep give the commands' tables."""
import csv
import math
import subprocess

import numpy as np

import microbed
from conftest import EXE


def cells(text):
    return list(csv.reader(text.splitlines()))


def test_map_quick_rows_equal_the_command_s(tmp_path):
    subprocess.run([EXE, "map", "--quick", "--quiet", "--jobs", "2", "--out", str(tmp_path / "cli")], check=True,
                   capture_output=True)
    want = (tmp_path / "cli" / "map.csv").read_text()
    rows = microbed.map(quick=True, jobs=2)
    assert rows.csv == want
    # --quick: 4 Γ x 3 g x 2 laws, one row per cell (seeds combined).
    assert len(rows) == len(cells(want)) - 1 == 24
    head = cells(want)[0]
    for row, line in zip(rows, cells(want)[1:]):
        assert list(row) == head
        for k, text in zip(head, line):
            v = row[k]
            assert (str(v) == text) or (isinstance(v, float) and (float(text) == v or
                                                                  (math.isnan(v) and text.lower() == "nan")))
    arr = rows.to_numpy()
    assert arr.dtype.names == tuple(head) and len(arr) == 24
    assert np.array_equal(arr["gamma"], [r["gamma"] for r in rows])


def test_map_out_folder(tmp_path):
    d = tmp_path / "m"
    rows = microbed.map(quick=True, gammas="5", g_scales="1", laws="crc", seeds=1, jobs=1, out=d)
    assert (d / "map.csv").read_text() == rows.csv
    assert (d / "map.json").exists()


def test_sweep_rows_equal_the_command_s(tmp_path):
    args = ["--gamma", "4,8", "--n", "4", "--cycles", "20", "--warmup", "200"]
    subprocess.run([EXE, "sweep", "--quiet", "--jobs", "2", "--out", str(tmp_path / "cli")] + args, check=True,
                   capture_output=True)
    want = (tmp_path / "cli" / "results.csv").read_text()
    rows = microbed.sweep(gamma=[4, 8], n=4, cycles=20, warmup=200, jobs=2)
    # The table is the command's but for the wall-clock columns.
    wall = {"result.wall_s", "result.collisions_per_s", "wall_s", "collisions_per_s"}
    head = cells(want)[0]
    assert cells(rows.csv)[0] == head
    keep = [i for i, h in enumerate(head) if h not in wall]
    assert [[r[i] for i in keep] for r in cells(rows.csv)] == [[r[i] for i in keep] for r in cells(want)]
    assert [r["params.gamma"] for r in rows] == [4, 8]


def test_bad_grid_raises():
    import pytest
    with pytest.raises(ValueError, match="seeds"):
        microbed.map(quick=True, seeds=0)
    with pytest.raises(ValueError, match="jobs"):
        microbed.sweep(gamma=[1, 2], jobs=-1)
