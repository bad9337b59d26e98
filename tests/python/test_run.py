"""microbed.run equals `microbed run --json` key for key and bit for bit; its arrays; bad input."""
import glob
import os

import numpy as np
import pytest

import microbed
from conftest import SOURCE_DIR, cli_fails, cli_run_json, same_bits

# Short statistics: equality does not need long runs, and every preset and law must fit the CI budget.
SHORT = dict(cycles=40, warmup=300)
PRESETS = sorted(os.path.splitext(os.path.basename(f))[0]
                 for f in glob.glob(os.path.join(SOURCE_DIR, "assets", "presets", "*.toml")))


def test_presets_found():
    assert "paper-default" in PRESETS


@pytest.mark.parametrize("preset", PRESETS)
def test_run_equals_cli_on_every_preset(preset):
    r = microbed.run(preset=preset, **SHORT)
    same_bits(cli_run_json(preset=preset, **SHORT), r.to_dict())


LAWS = ["crc", "vdrc", "bizon", "mcnamara-falcon", "random", "table"]


@pytest.mark.parametrize("law", LAWS)
def test_run_equals_cli_on_every_law(law, pdf_file, r_table_file):
    extra = {"r_pdf": pdf_file} if law == "random" else {"r_table": r_table_file} if law == "table" else {}
    r = microbed.run(law=law, seed=3, **SHORT, **extra)
    assert r["params"]["law"] == law
    same_bits(cli_run_json(law=law, seed=3, **SHORT, **extra), r.to_dict())


def test_a_float_reaches_the_run_to_the_last_bit():
    # 0.1 + 0.2 needs 17 significant digits: a keyword value must reach the table as the same double.
    g = 0.1 + 0.2
    r = microbed.run(g_scale=g, **SHORT)
    assert r["params"]["g_scale"] == g
    same_bits(cli_run_json(g_scale=repr(g), **SHORT), r.to_dict())


def test_run_without_arrays_equals_cli():
    r = microbed.run(r_sequence=False, series=False, **SHORT)
    assert len(r.r_sequence) == 0 and len(r.series) == 0
    same_bits(cli_run_json(**SHORT), r.to_dict())


def test_law_list_is_the_cli_s():
    # Every law the option table lists is tested above (the table is the source; a new law shows here).
    help_text = next(o for o in microbed.options() if o["key"] == "law")["help"]
    for law in LAWS:
        assert law in help_text


def test_options_are_the_table():
    keys = [o["key"] for o in microbed.options()]
    assert {"g_scale", "samples_per_cycle", "r_pdf", "gamma", "n", "law"} <= set(keys)
    # Every keyword reaches the run: a non-default value of each numeric option shows in params.
    r = microbed.run(g_scale=1e-2, samples_per_cycle=5, gamma=7.5, n=4, **SHORT)
    assert (r["params"]["g_scale"], r["params"]["samples_per_cycle"], r["params"]["gamma"], r["params"]["n"]) == \
        (1e-2, 5, 7.5, 4)


def test_result_arrays():
    r = microbed.run(n=5, **SHORT)
    spc = r["params"]["samples_per_cycle"]
    assert len(r.series) == r["samples"] == SHORT["cycles"] * spc
    assert r.series.dtype.names == ("t_cycles", "lambda", "zbar", "zcm_d", "energy", "n_resting")
    # The mean of the sampled λ is the run's λ (the same samples; round-off of a mean of 400 values).
    assert abs(np.mean(r.series["lambda"]) - r["lambda"]) <= 1e-12 * abs(r["lambda"])
    assert len(r.r_sequence) == r["collisions"]
    # ⟨r⟩ over the sequence is the run's mean_r (same values; round-off of the sums).
    assert abs(np.mean(r.r_sequence) - r["mean_r"]) <= 1e-12
    for pdf, x in ((r.pdf_r, "r"), (r.pdf_v, "v")):
        assert {x + "_lo", x + "_hi", x}.issubset(pdf.dtype.names)
        dens = pdf["density_all" if x == "r" else "density_v"]
        width = pdf[x + "_hi"] - pdf[x + "_lo"]
        # A density integrates to 1 over its range (round-off of a sum of ~100 bins).
        assert abs(np.sum(dens * width) - 1) < 1e-9
    assert int(np.sum(r.pdf_r["count_all"])) <= r["collisions"]


def test_events():
    r = microbed.run(n=4, events=True, **SHORT)
    assert r.events is not None and len(r.events) == r["events_written"] == r["collisions"]
    assert r["events_dropped"] == 0
    cli = cli_run_json(n=4, **SHORT)
    assert r["lambda"] == cli["lambda"]


# Every kind of bad input: (keyword arguments, the CLI arguments that give the same message).
BAD = [
    (dict(n=0), ["--n", "0"]),
    (dict(n=1.5), ["--n", "1.5"]),
    (dict(gamma=float("nan")), ["--gamma", "nan"]),
    (dict(gamma="abc"), ["--gamma", "abc"]),
    (dict(law="foo"), ["--law", "foo"]),
    (dict(law="random"), ["--law", "random"]),
    (dict(cycles=0), ["--cycles", "0"]),
    (dict(g_scale=-1), ["--g-scale", "-1"]),
    (dict(preset="no-such-preset"), ["--preset", "no-such-preset"]),
    (dict(config="/no/such/file.toml"), ["--config", "/no/such/file.toml"]),
    (dict(r_pdf="/no/such/pdf.csv", law="random"), ["--r-pdf", "/no/such/pdf.csv", "--law", "random"]),
]


@pytest.mark.parametrize("kwargs,args", BAD, ids=[str(k) for k, _ in BAD])
def test_bad_input_raises_the_cli_message(kwargs, args):
    with pytest.raises(ValueError) as e:
        microbed.run(**kwargs)
    assert str(e.value) == cli_fails("run", *args)


@pytest.mark.parametrize("kwargs,names", [
    (dict(no_such_option=1), "no_such_option"),
    (dict(gamma=[1, 2]), "gamma"),
    (dict(validate=3), "validate"),
    (dict(events_max=-1, events=True), "events_max"),
])
def test_bad_keywords_raise_naming_them(kwargs, names):
    with pytest.raises(ValueError, match=names):
        microbed.run(**kwargs)
