"""Shared helpers of the Python tests: the microbed executable (MICROBED_EXE, set by ctest) run as the
reference the module must equal, and short run options."""
import json
import os
import subprocess

import pytest

EXE = os.environ.get("MICROBED_EXE", "")
SOURCE_DIR = os.environ.get("MICROBED_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def cli_args(options):
    """run keyword arguments -> command-line arguments (the option's name, '_' as '-')."""
    args = []
    for k, v in options.items():
        if isinstance(v, bool):
            if v:
                args.append("--" + k.replace("_", "-"))
            continue
        args += ["--" + k.replace("_", "-"), str(v)]
    return args


def cli_run_json(**options):
    """`microbed run --json --quiet` with these options, parsed."""
    if not EXE:
        pytest.fail("MICROBED_EXE is not set (ctest sets it)")
    out = subprocess.run([EXE, "run", "--json", "--quiet"] + cli_args(options), capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


def cli_fails(command, *args):
    """Runs a failing command; returns its one stderr line without the 'microbed <command>: ' prefix."""
    p = subprocess.run([EXE, command, "--quiet"] + list(args), capture_output=True, text=True)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.splitlines()
    assert len(lines) == 1, p.stderr
    prefix = f"microbed {command}: "
    assert lines[0].startswith(prefix)
    return lines[0][len(prefix):]


# Keys whose values are wall-clock measurements (the same run takes a different time twice).
WALL_KEYS = {"wall_s", "collisions_per_s"}


def same_bits(a, b, path="", skip=WALL_KEYS):
    """Recursive equality of two JSON values, floats bit for bit (NaN is JSON null in both)."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        ka = set(a) - (skip if path == "" else set())
        kb = set(b) - (skip if path == "" else set())
        assert ka == kb, f"{path}: keys differ: {sorted(ka ^ kb)}"
        for k in ka:
            same_bits(a[k], b[k], f"{path}.{k}", skip)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same_bits(x, y, f"{path}[{i}]", skip)
    elif isinstance(a, float) or isinstance(b, float):
        assert type(a) is type(b) and a.hex() == b.hex(), f"{path}: {a!r} != {b!r}"
    else:
        assert type(a) is type(b) and a == b, f"{path}: {a!r} != {b!r}"


@pytest.fixture
def r_table_file(tmp_path):
    """A measured law for law table (v,r rows: m/s, restitution)."""
    f = tmp_path / "r_table.csv"
    f.write_text("v,r\n0.001,0.99\n0.05,0.96\n0.3,0.92\n")
    return str(f)


@pytest.fixture
def pdf_file(tmp_path):
    """A PDF of r for law random (r_lo,r_hi,density)."""
    f = tmp_path / "pdf.csv"
    f.write_text("r_lo,r_hi,density\n0.5,0.8,1\n0.8,1.0,4\n")
    return str(f)
