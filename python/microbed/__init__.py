"""microbed from Python: the event-driven column of inelastic rods on a vibrating plate.

run(), Session, compare(), sweep() and map() drive the C++ core (microbed._core) with the options of
`microbed run`: every run option is a keyword argument named as on the command line with '-' as '_'
(g_scale, r_pdf, samples_per_cycle, ...), plus preset= and config=. Defaults, parsing and validation are
the option table's (src/options.cpp); bad input raises ValueError with the command line's one-line
message. The GIL is released while the engine runs; Ctrl-C raises KeyboardInterrupt within a sample.
docs/PYTHON.md has the API with one example per function.
"""

import collections.abc as _abc
import csv as _csv
import io as _io
import json as _json
import math as _math
import os as _os
import tempfile as _tempfile

import numpy as _np

from . import _core

__all__ = ["run", "Session", "compare", "Compare", "sweep", "map", "Result", "Rows", "options", "version"]

version = _core.version

_OPTIONS = _core.options()
_BY_KEY = {o["key"]: o for o in _OPTIONS}


def options():
    """The run options (the one table): a list of dicts with name, key (the keyword), type, help, default."""
    return [dict(o) for o in _OPTIONS]


def _text(key, value, lists=False):
    """One keyword argument as the option text the command line would get."""
    if isinstance(value, bool) or isinstance(value, _np.bool_):
        return "true" if value else "false"
    if lists and isinstance(value, (list, tuple, _np.ndarray)):
        return ",".join(_text(key, v) for v in value)
    if isinstance(value, (list, tuple, dict, set, _np.ndarray)):
        raise ValueError(f"{key}={value!r}: one value expected (a list is a grid: use sweep or map)")
    if isinstance(value, (_np.integer, _np.floating)):
        value = value.item()
    if isinstance(value, _os.PathLike):
        value = _os.fspath(value)
    return str(value)


def _texts(kwargs, lists=False, extra=()):
    """kwargs -> {option name: text}; unknown keywords raise ValueError naming them."""
    texts = {}
    for key, value in kwargs.items():
        if value is None:
            continue
        if key in ("preset", "config"):
            texts[key] = _text(key, value)
            continue
        opt = _BY_KEY.get(key)
        if opt is None:
            allowed = ", ".join(list(_BY_KEY) + ["preset", "config"] + list(extra))
            raise ValueError(f"{key}: not a run option (allowed: {allowed})")
        if opt["flag"]:
            if not isinstance(value, (bool, _np.bool_)):
                raise ValueError(f"{key}={value!r}: must be True or False")
        texts[opt["name"]] = _text(key, value, lists)
    return texts


def _struct(columns, dtypes=None):
    """A numpy structured array from {name: 1-D array}."""
    dtypes = dtypes or {}
    names = list(columns)
    n = len(columns[names[0]]) if names else 0
    arr = _np.empty(n, dtype=[(c, dtypes.get(c, "f8")) for c in names])
    for c in names:
        arr[c] = columns[c]
    return arr


def _pdf(name, parts):
    """The columns of pdf_<name>.csv: <x>_lo, <x>_hi, <x>, then density_<part>, count_<part>."""
    first = next(iter(parts.values()))
    cols = {f"{name}_lo": first["lo"], f"{name}_hi": first["hi"], name: first["center"]}
    for part, h in parts.items():
        cols[f"density_{part}"] = h["density"]
        cols[f"count_{part}"] = h["count"]
    return _struct(cols)


class Result(_abc.Mapping):
    """A run's result: a mapping with exactly the keys and values of `microbed run --json`, plus numpy
    arrays: r_sequence (f8), series (the columns of series.csv), pdf_r and pdf_v (the columns of
    pdf_r.csv and pdf_v.csv) and, from run(events=True), events (the --events file's records)."""

    def __init__(self, raw, events=None):
        self._d = _json.loads(raw["json"])
        self.r_sequence = raw["r_sequence"]
        s = raw["series"]
        self.series = _struct(s, {"n_resting": "i8"})
        self.pdf_r = _pdf("r", {"all": raw["pdf_r_all"], "pair": raw["pdf_r_pair"], "plate": raw["pdf_r_plate"]})
        self.pdf_v = _pdf("v", {"v": raw["pdf_v"]})
        self.events = events

    def __getitem__(self, k):
        return self._d[k]

    def __iter__(self):
        return iter(self._d)

    def __len__(self):
        return len(self._d)

    def to_dict(self):
        """The mapping as a plain dict (run --json's object)."""
        return _json.loads(_json.dumps(self._d))

    def __repr__(self):
        p = self._d.get("params", {})
        return (f"<microbed.Result law={p.get('law')} N={p.get('n')} gamma={p.get('gamma')} "
                f"g_scale={p.get('g_scale')} lambda={self._d.get('lambda')}>")


def run(*, events=False, events_max=10_000_000, r_sequence=True, series=True, **options):
    """One parameter point with the paper's protocol, as `microbed run --json`.

    events=True also records every collision of the measurement (Result.events, the dtype of --events);
    r_sequence=False keeps no r sequence (Result.r_sequence empty; one f8 less per collision), series=False no
    time series (Result.series empty; one row less per sample): the run then does exactly what
    `microbed run --json` does."""
    texts = _texts(options)
    if not events:
        return Result(_core.run(texts, "", 0, bool(r_sequence), bool(series)))
    if not isinstance(events_max, int) or isinstance(events_max, bool) or events_max < 0:
        raise ValueError(f"events_max {events_max!r}: must be an integer >= 0")
    with _tempfile.TemporaryDirectory(prefix="microbed-events-") as d:
        f = _os.path.join(d, "events.npy")
        raw = _core.run(texts, f, events_max, bool(r_sequence), bool(series))
        ev = _np.load(f)
    return Result(raw, events=ev)


def _snapshot(d):
    d = dict(d)
    d["params"] = _json.loads(d["params"])
    d["pdf_v"] = _pdf("v", {"v": d["pdf_v"]})
    d["pdf_r"] = _pdf("r", {"all": d["pdf_r"]})
    return d


def _check_cycles(cycles):
    if isinstance(cycles, bool) or not isinstance(cycles, (int, float, _np.integer, _np.floating)):
        raise ValueError(f"cycles {cycles!r}: must be a number of cycles >= 0")
    if not (cycles >= 0) or not _math.isfinite(cycles):
        raise ValueError(f"cycles {cycles}: must be a number of cycles >= 0")
    return float(cycles)


class Session:
    """One column, advanced from Python.

    Session(**options): the protocol of `run` (the warm-up happens here; then the measurement, sampled on
    the grid of samples_per_cycle, at most cycles · samples_per_cycle samples: advance(cycles=cycles)
    then result() equals run(**options)). Session(live=True, **options): the dashboard's column, measured
    from t = 0 with no warm-up and no sample limit. Times are cycles of measurement (t = 0 at its start)."""

    def __init__(self, *, live=False, **options):
        self._s = _core.Session(_texts(options), bool(live))

    @property
    def t(self):
        """Cycles of measurement so far."""
        return self._s.t

    @property
    def live(self):
        return self._s.live

    def advance(self, cycles):
        """On by `cycles` plate cycles (sampling on the grid on the way)."""
        self._s.advance_to(self._s.t + _check_cycles(cycles))
        return self

    def advance_to(self, t_cycles):
        """On to measurement time t_cycles (>= t)."""
        self._s.advance_to(_check_cycles(t_cycles))
        return self

    def step(self):
        """One event (a collision, a release or a search step)."""
        self._s.step()
        return self

    def snapshot(self):
        """The column now: z, v (numpy, length N, bottom to top), plate_z, plate_v, the running λ, Z̄,
        τ_D f with errors, the TC and contact shares, gamma, g_scale, law, params, pdf_v, pdf_r."""
        return _snapshot(self._s.snapshot())

    def set(self, **options):
        """Live changes, as the dashboard's keys: gamma, g_scale, law, n, r, eps, tc, seed. The statistics
        restart; n re-initialises the column (as the dashboard does), seed gives a fresh column. Any other
        option raises ValueError (make a new Session)."""
        self._s.set(_texts(options))
        return self

    def reset_statistics(self):
        """The counters and the measurement restart now; the sample grid continues."""
        self._s.reset_statistics()
        return self

    def result(self):
        """The protocol's result (a Result) over `cycles` cycles of measurement: run()'s, once t = cycles."""
        return Result(self._s.result())


class Compare:
    """Lock-stepped columns of explore --compare: the same options, seed and initial column, one law
    each, advanced together (each on its own thread)."""

    def __init__(self, laws, *, live=True, **options):
        if isinstance(laws, (list, tuple)):
            laws = ",".join(str(x) for x in laws)
        self._c = _core.Compare(str(laws), _texts(options), bool(live))

    @property
    def laws(self):
        return list(self._c.laws)

    @property
    def t(self):
        return self._c.t

    def advance(self, cycles):
        self._c.advance_to(self._c.t + _check_cycles(cycles))
        return self

    def advance_to(self, t_cycles):
        self._c.advance_to(_check_cycles(t_cycles))
        return self

    def snapshot(self):
        """One snapshot mapping per law, in the order of `laws`."""
        return [_snapshot(c.snapshot()) for c in self._c.columns()]

    def results(self):
        return [Result(c.result()) for c in self._c.columns()]


def compare(laws, *, live=True, **options):
    """Compare(laws, **options): laws is "crc,vdrc" or a list of 2-4 distinct laws."""
    return Compare(laws, live=live, **options)


def _number(s):
    for conv in (int, float):
        try:
            return conv(s)
        except ValueError:
            pass
    return s


class Rows(list):
    """The rows of a table (results.csv of sweep, map.csv of map) as a list of dicts; `csv` is the table's
    text as the command writes it, to_numpy() a structured array."""

    def __init__(self, rows, csv_text, errors):
        super().__init__(rows)
        self.csv = csv_text
        self.errors = list(errors)

    def to_numpy(self):
        cols = list(self[0]) if self else []
        for r in self:
            for k in r:
                if k not in cols:
                    cols.append(k)
        dt = []
        for c in cols:
            vals = [r.get(c) for r in self]
            if all(isinstance(v, (int, bool)) and not isinstance(v, bool) for v in vals if v is not None) and \
                    all(v is not None for v in vals):
                dt.append((c, "i8"))
            elif all(isinstance(v, (int, float)) or v is None for v in vals):
                dt.append((c, "f8"))
            else:
                dt.append((c, object))
        arr = _np.empty(len(self), dtype=dt)
        for c, t in dt:
            arr[c] = [(_math.nan if r.get(c) is None else r.get(c)) for r in self] if t == "f8" else \
                [r.get(c) for r in self]
        return arr


def _grid_text(key, v):
    return _text(key, v, lists=True)


def sweep(*, jobs=0, out=None, point_dirs=False, **options):
    """A grid of run points, as `microbed sweep`: an option given a list (or a text with ',' or ':', e.g.
    gamma="log:1:100:5") is an axis. Returns the rows of results.csv (every observable of run --json,
    full precision, as results.jsonl holds them); out=DIR keeps the resumable folder."""
    texts = _texts(options, lists=True)
    raw = _core.sweep(texts, _int("jobs", jobs), "" if out is None else _os.fspath(out), bool(point_dirs))
    rows = [_json.loads(line) for line in raw["jsonl"].splitlines() if line.strip()]
    return Rows(rows, raw["csv"], raw["errors"])


def _int(key, v):
    if isinstance(v, bool) or not isinstance(v, (int, _np.integer)):
        raise ValueError(f"{key} {v!r}: must be an integer >= 0 (0 = all cores)")
    return int(v)


_MAP_GRID = {"gammas": "gammas", "g_scales": "g-scales", "laws": "laws", "ns": "ns", "seeds": "seeds"}


def map(*, quick=False, jobs=0, out=None, gammas=None, g_scales=None, laws=None, ns=None, seeds=None, **options):
    """The (Γ, g) phase map, as `microbed map`: gammas, g_scales, laws, ns (lists or list texts), seeds
    (K: seeds 1..K), quick=True (the coarse CI grid). Returns the rows of map.csv; out=DIR keeps the
    resumable map folder (points/, map.json, map.csv, manifest.json)."""
    grid = {}
    for key, v in (("gammas", gammas), ("g_scales", g_scales), ("laws", laws), ("ns", ns), ("seeds", seeds)):
        if v is not None:
            grid[_MAP_GRID[key]] = _grid_text(key, v)
    grid["quick"] = "true" if quick else "false"
    raw = _core.map(_texts(options, extra=list(_MAP_GRID) + ["quick", "jobs", "out"]), grid, _int("jobs", jobs),
                    "" if out is None else _os.fspath(out))
    return Rows(_csv_rows(raw["csv"]), raw["csv"], raw["errors"])


def _csv_rows(text):
    rows = []
    for r in _csv.DictReader(_io.StringIO(text)):
        rows.append({k: _number(v) for k, v in r.items()})
    return rows
