"""microbed.Session: chunking does not change a bit; snapshots are the trajectory export's state;
live changes; the comparison's columns equal lone columns."""
import math

import numpy as np
import pytest

import microbed
from conftest import WALL_KEYS, cli_args, EXE, same_bits

import subprocess

SHORT = dict(n=6, cycles=30, warmup=300, seed=4)


def state(s):
    snap = s.snapshot()
    return snap["z"].tobytes() + snap["v"].tobytes(), snap


@pytest.mark.parametrize("chunks", [1, 7, 1000])
def test_advance_in_chunks_is_bit_identical_to_run(chunks):
    s = microbed.Session(**SHORT)
    total = SHORT["cycles"]
    for i in range(1, chunks + 1):
        s.advance_to(total * i / chunks)  # off the sample grid for 7 and 1000 chunks
    assert s.t == total
    same_bits(microbed.run(**SHORT).to_dict(), s.result().to_dict())
    if chunks == 1000:
        # Some chunk ends fell where the engine would rebase its clock: reached through the exact copy.
        assert s._s._views > 0


def test_advance_chunks_end_in_the_same_state():
    ends = set()
    for chunks in (1, 7, 1000):
        s = microbed.Session(live=True, **SHORT)
        for i in range(1, chunks + 1):
            s.advance_to(5 * i / chunks)
        ends.add(state(s)[0])
    assert len(ends) == 1


def test_advance_by_cycles_adds_up():
    s = microbed.Session(live=True, **SHORT)
    s.advance(1.5).advance(0.5)
    assert s.t == 2.0


def read_xyz(path):
    """Frames of an extended-XYZ trajectory: (cycle, z, vz) per frame."""
    frames = []
    with open(path) as f:
        while True:
            head = f.readline()
            if not head:
                break
            n = int(head)
            info = f.readline()
            cycle = float(info.split("cycle=")[1].split()[0])
            z, vz = [], []
            for _ in range(n):
                cols = f.readline().split()
                z.append(float(cols[3]))
                vz.append(float(cols[6]))
            frames.append((cycle, np.array(z), np.array(vz)))
    return frames


def test_snapshot_matches_the_trajectory_export(tmp_path):
    opts = dict(n=5, cycles=3, warmup=200, seed=2)
    xyz = tmp_path / "t.xyz"
    subprocess.run([EXE, "run", "--quiet", "--trajectory", str(xyz)] + cli_args(opts), check=True,
                   capture_output=True)
    frames = read_xyz(xyz)
    spc = microbed.run(**opts)["params"]["samples_per_cycle"]
    assert len(frames) == opts["cycles"] * spc
    s = microbed.Session(**opts)
    for k in (0, 1, 7, len(frames) - 1):
        s.advance_to(k / spc)
        snap = s.snapshot()
        cycle, z, vz = frames[k]
        assert len(snap["z"]) == len(snap["v"]) == opts["n"]
        # The export prints 17 significant digits: the same doubles read back exactly.
        assert snap["t_cycles"] == cycle
        assert np.array_equal(snap["z"], z) and np.array_equal(snap["v"], vz)


def test_snapshot_keys():
    s = microbed.Session(live=True, n=4, gamma=6, g_scale=1e-2, law="crc")
    s.advance(2)
    snap = s.snapshot()
    for k in ("plate_z", "plate_v", "lambda", "lambda_err", "zbar", "zbar_err", "tau_d_f", "tau_d_f_err",
              "tc_fraction", "contact_time_fraction", "collisions", "samples"):
        assert k in snap
    assert (snap["gamma"], snap["g_scale"], snap["law"], snap["n"]) == (6, 1e-2, "crc", 4)
    # Samples at t = 0, 1/spc, ..., 2: both ends on the grid.
    assert snap["samples"] == 2 * snap["params"]["samples_per_cycle"] + 1


def test_set_gamma_takes_effect():
    # At fixed A0, Γ = A0 ω² / g: doubling Γ makes ω √2 times larger, and the plate then moves with the new
    # ω: plate_v = A0 ω cos(phase). Tolerance: round-off of ω and of the phase ωt mod 2π over a few cycles
    # (~1e-15 each), far below the 41 % the old ω would be off by.
    s = microbed.Session(live=True, n=5, gamma=4, seed=7).advance(1.3)
    w_old = s.snapshot()["params"]["omega"]
    s.set(gamma=8).advance(0.37)
    snap = s.snapshot()
    p = snap["params"]
    assert snap["gamma"] == 8 and p["gamma"] == 8
    assert abs(p["omega"] / w_old - math.sqrt(2)) < 1e-12
    assert abs(snap["plate_v"] - p["a0_m"] * p["omega"] * math.cos(snap["phase"])) < 1e-9 * p["a0_m"] * p["omega"]
    # The column goes on differently from the unchanged one, and the statistics restarted at the change.
    same = microbed.Session(live=True, n=5, gamma=4, seed=7).advance(1.67)
    assert state(s)[0] != state(same)[0]
    assert snap["samples"] < same.snapshot()["samples"]


def test_set_n_reinitialises_the_column_and_other_options_raise():
    s = microbed.Session(live=True, n=5).advance(1)
    s.set(n=8)
    assert len(s.snapshot()["z"]) == 8
    with pytest.raises(ValueError, match="cycles"):
        s.set(cycles=10)
    with pytest.raises(ValueError, match="--gamma 0"):
        s.set(gamma=0)
    assert s.snapshot()["gamma"] == 10  # nothing changed by the refused value


def test_reset_statistics_and_step():
    s = microbed.Session(live=True, n=5).advance(2)
    s.reset_statistics()
    assert s.snapshot()["samples"] == 0
    c0 = s.snapshot()["t_cycles"]
    for _ in range(50):
        s.step()
    assert s.snapshot()["t_cycles"] > c0


def test_bad_times_raise():
    s = microbed.Session(live=True, n=3).advance(1)
    for bad in (-1, float("nan"), "x"):
        with pytest.raises(ValueError):
            s.advance(bad)
    with pytest.raises(ValueError):
        s.advance_to(0.5)


def test_compare_columns_equal_lone_columns():
    opts = dict(n=6, g_scale=1e-4, gamma=10, seed=3)
    c = microbed.compare("crc,vdrc", **opts)
    assert c.laws == ["crc", "vdrc"]
    c.advance(2).advance(1.5)
    snaps = c.snapshot()
    assert [s["law"] for s in snaps] == ["crc", "vdrc"]
    for law, snap in zip(c.laws, snaps):
        lone = microbed.Session(live=True, law=law, **opts).advance(3.5).snapshot()
        assert snap["t_cycles"] == lone["t_cycles"]
        assert np.array_equal(snap["z"], lone["z"]) and np.array_equal(snap["v"], lone["v"])
        assert snap["lambda"] == lone["lambda"] or (math.isnan(snap["lambda"]) and math.isnan(lone["lambda"]))


def test_compare_bad_laws():
    with pytest.raises(ValueError, match="foo"):
        microbed.compare("crc,foo")
    with pytest.raises(ValueError):
        microbed.compare(["crc"])
