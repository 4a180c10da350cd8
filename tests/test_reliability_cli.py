"""Issue 18: every hole found by a careless or hostile user, closed and kept closed, through the command line.

Each case runs ``python -m mbs_gearbox.cli`` as a subprocess (what a user sees) and asserts the exit code,
the first line of the error (the file, the key, the allowed range), that no traceback is printed, and what is
on disk afterwards (nothing half written, nothing outside what the user named). The reference of every check
is the issue's statement of the defect: each assertion fails on the code before the fix (a traceback, exit 0,
a file written through a link, a file's content in a message).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_gearbox.flex.cache import cached_body, load_body, save_body
from mbs_gearbox.measured import write_csv
from mbs_gearbox.record import Recorder, read_metadata, recording_state, run_metadata
from mbs_gearbox.studies.variation import dumps_toml

ROOT = Path(__file__).resolve().parents[1]
QUICK = ROOT / "models" / "quickstart.toml"
PASSWD_FIRST_LINE = "root:x:0:0"  # what /etc/passwd starts with on this kind of system


def cli(*args: str, timeout: float = 600, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mbs_gearbox.cli", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def first_error(p: subprocess.CompletedProcess) -> str:
    """The first line of stderr that reports (error/interrupted), after any warnings and progress."""
    lines = [ln for ln in p.stderr.splitlines() if re.match(r"(mbs-gearbox \w+: )?(error|interrupted)", ln)]
    assert lines, f"no error line in stderr:\n{p.stderr}"
    return lines[0]


def refused(p: subprocess.CompletedProcess, code: int, pattern: str) -> str:
    """Exit ``code``, no traceback, first error line matching ``pattern``; returns the whole stderr."""
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == code, (p.returncode, p.stderr)
    line = first_error(p)
    assert re.search(pattern, line), f"{line!r} does not match {pattern!r}"
    return p.stderr


def variant(tmp_path: Path, name: str, edit, source: Path = QUICK) -> Path:
    """The quick-start model (or ``source``) changed by ``edit(dict)``, written to ``tmp_path/name``."""
    data = tomllib.loads(source.read_text())
    edit(data)
    path = tmp_path / name
    path.write_text(dumps_toml(data))
    return path


def _bearing(d: dict, **keys) -> None:
    d["bearings"][0].update(keys)


# --- tracebacks instead of errors -------------------------------------------------------------------------


def test_run_output_that_is_a_directory_is_refused_before_the_build(tmp_path):
    """Before: IsADirectoryError after the model was built."""
    p = cli("run", QUICK, "--rigid-housing", "-o", tmp_path)
    refused(p, 2, rf"error: --output {re.escape(str(tmp_path))}: is a directory; give a file name")
    assert list(tmp_path.iterdir()) == []


def test_report_output_that_is_an_existing_file_is_refused(tmp_path, short_run):
    """Before: FileExistsError; the file must stay as it was."""
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    p = cli("report", short_run, "-o", target)
    refused(p, 2, r"error: --output .*notes\.txt: is a file; give a folder")
    assert target.read_text() == "keep me"


def test_simulation_failure_is_one_line_with_time_step_and_element(tmp_path):
    """Before: an uncaught SimulationFailure. A 10 ms step on the quick start fails after a few steps (from its
    steady start: at t = 0.05 s, so the run is made longer than that)."""
    out = tmp_path / "coarse.mcap"
    p = cli("run", QUICK, "--rigid-housing", "--duration", "0.1", "--step", "0.01", "-o", out, "--quiet")
    refused(p, 1, r"error: simulation failed at t = [0-9.e-]+ s \(last step size 0\.01 s\): .*most loaded element: \S+")
    assert out.is_file() and read_metadata(out)["run"]["status"].startswith("failed: simulation failed at t = ")


@pytest.mark.parametrize(
    "args, pattern",
    [
        (("--step", "0"), r"argument --step: must be a finite number > 0 and <= 0\.1 s, got '0'"),
        (("--speed", "inf"), r"argument --speed: must be a finite number > 0 and <= 100000 rpm, got 'inf'"),
        (("--speed", "nan"), r"argument --speed: must be a finite number > 0"),
        (("--torque", "-5"), r"argument --torque: must be a finite number >= 0 and <= 1e\+07 N m, got '-5'"),
        (("--duration", "0"), r"argument --duration: must be a finite number > 0 and <= 3600 s, got '0'"),
    ],
)
def test_bad_run_options_are_refused_with_the_allowed_range(tmp_path, args, pattern):
    """Before: --step 0 silently became the model's step, --speed inf gave an unrelated bearing error."""
    out = tmp_path / "x.mcap"
    refused(cli("run", QUICK, "--rigid-housing", "-o", out, *args), 2, pattern)
    assert not out.exists()


@pytest.mark.parametrize(
    "args, pattern",
    [
        (("--from", "-3000", "--to", "3000"), r"argument --from: must be a finite number >= 0 and <= 100000 rpm"),
        (("--from", "1000", "--to", "-1"), r"argument --to: must be a finite number >= 0"),
        (("--from", "1000", "--to", "1000"), r"error: --from and --to must differ"),
    ],
)
def test_bad_runup_speeds_are_refused(tmp_path, args, pattern):
    """Before: a negative run-up speed was accepted and diverged."""
    out = tmp_path / "x.mcap"
    refused(cli("runup", QUICK, "--rigid-housing", "--time", "0.05", "-o", out, *args), 2, pattern)
    assert not out.exists()


def test_cache_entry_whose_json_is_not_an_object_is_rebuilt(tmp_path):
    """Before: ``[]`` as the entry's JSON gave AttributeError and the entry was never rebuilt. Done on the cache
    functions themselves (through the CLI it would need a housing reduction): the entry is reported, removed,
    rebuilt and valid afterwards."""
    from mbs_gearbox.flex.reduced_body import FFRF_TERMS, ReducedBody

    body = ReducedBody(
        node_ids=np.arange(2),
        positions=np.zeros((2, 3)),
        modes=np.zeros((6, 1)),
        mass_matrix=np.eye(1),
        stiffness_matrix=np.eye(1),
        n_static=0,
        fixed_interface_hz=np.ones(1),
        total_mass=1.0,
        ffrf={k: np.zeros((1, 1)) for k in FFRF_TERMS},
        interfaces={},
        surface_trigs=np.zeros((0, 3), int),
        points={},
    )
    key = "k" * 64
    save_body(body, key, tmp_path)
    (tmp_path / f"{key}.json").write_text("[]")
    built = []
    with pytest.warns(RuntimeWarning, match=r"its JSON is a list, not an object; rebuilding"):
        got, hit = cached_body(key, lambda: built.append(1) or body, tmp_path)
    assert not hit and built == [1] and got is body
    assert load_body(key, tmp_path) is not None  # the rebuilt entry is valid


# --- silent wrong input -------------------------------------------------------------------------------------


def test_housing_point_far_from_the_housing_is_refused(tmp_path):
    """Before: a point 50 m away was snapped to the nearest node without a word."""

    def far(d):
        d["housing"]["points"][1]["position"] = [50.0, 0.0, 0.06]

    p = cli("modes", variant(tmp_path, "far_point.toml", far))
    refused(p, 2, r"error: housing\.points: point 'side_centre' lies 49\.8\d* m from the nearest surface node")


def test_mount_far_from_the_box_is_refused_with_its_key(tmp_path):
    """Before: a mount 100 m away grew a 100 m foot and changed the mount forces."""

    def far(d):
        d["housing"]["mounts"][3]["position"] = [100.0, -0.065, 0.12]

    out = tmp_path / "x.mcap"
    p = cli("run", variant(tmp_path, "far_mount.toml", far), "-o", out, "--quiet")
    err = refused(p, 2, r"error: .*far_mount\.toml: 1 error")
    assert re.search(
        r"housing\.mounts\[3\]\.position: lies 99\.8\d* m outside housing\.box; allowed: at most 0\.06 m", err
    )
    assert not out.exists()


def test_model_file_that_is_not_utf8_names_the_line(tmp_path):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(QUICK.read_bytes().replace(b'name = "quickstart"', b'name = "quickst\xe4rt"'))
    err = refused(cli("check", bad), 2, r"error: .*latin1\.toml: 1 error")
    assert re.search(r"not valid UTF-8 at line \d+, byte \d+ of the line \(0xe4\)", err)


def test_teeth_below_the_involute_minimum_names_the_range(tmp_path):
    def few(d):
        d["gears"][0]["teeth"] = 3

    err = refused(cli("check", variant(tmp_path, "teeth.toml", few)), 2, r"error: .*teeth\.toml")
    assert "gears[0].teeth: must be >= 5 for an involute gear" in err


def test_preload_on_a_single_bearing_is_an_error(tmp_path):
    """Before: ignored without a word (decision of issue 18: a single bearing's preload needs its counterpart)."""
    err = refused(cli("check", variant(tmp_path, "preload.toml", lambda d: _bearing(d, preload=300.0))), 2, "error")
    assert (
        "bearings[0].preload: applies only to type 'angular_contact_pair', got 300 N on type 'deep_groove_ball'" in err
    )


def test_info_refuses_an_unreadable_stiffness_map(tmp_path):
    """Before: info exited 0 without the bearing table while run refused the same file."""
    (tmp_path / "map.csv").write_text("this is no stiffness map\n")
    p = cli("info", variant(tmp_path, "m.toml", lambda d: _bearing(d, stiffness_map="map.csv")))
    err = refused(p, 2, r"error: .*m\.toml: 1 error")
    assert "bearings[0].stiffness_map: map.csv cannot be read as a stiffness map" in err
    assert "this is no stiffness map" not in err  # the content is never echoed
    assert p.stdout == ""


def test_missing_stiffness_map_names_the_key_and_the_file(tmp_path):
    """Before: a bare ``[Errno 2]``."""
    err = refused(
        cli("info", variant(tmp_path, "m.toml", lambda d: _bearing(d, stiffness_map="nowhere.csv"))), 2, "error"
    )
    assert re.search(
        r"bearings\[0\]\.stiffness_map: file 'nowhere\.csv' does not exist \(looked for .*nowhere\.csv\)", err
    )


# --- unclear errors -----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_run(tmp_path_factory) -> Path:
    """A synthetic recording (no simulation): 0.05 s of shaft speed and one bearing force, with the gearbox
    metadata a report needs."""
    d = tmp_path_factory.mktemp("rec")
    return _synthetic_run(d / "short.mcap", duration=0.05)


def _synthetic_run(path: Path, duration: float, rpm: float = 2000.0) -> Path:
    import json

    fs, w = 20_000.0, rpm * np.pi / 30
    t = np.arange(int(duration * fs)) / fs
    md = run_metadata(
        "synthetic", 1 / fs, {"kind": "operating_point", "speed_rpm": rpm, "torque": 1.0}, status="completed"
    )
    kin = {
        "input_shaft": "input",
        "shafts": {"input": {"ratio": 1.0}},
        "meshes": {},
        "bearings": {"B2": {"shaft": "input", "orders": {}}},
    }
    with Recorder(block_size=500, chunk_size=16 * 1024).open(path, md) as rec:  # many chunks: a cut keeps some
        rec.add_metadata("gearbox", {"json": json.dumps(kin)})
        rec.add_group("/shaft/input/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/input/speed", t, np.column_stack([w * t, np.full_like(t, w)]))
        rec.add_group("/bearing/B2/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N"] * 3 + ["N m"] * 3)
        f = 100.0 * np.cos(21 * w * t)
        rec.append("/bearing/B2/force", t, np.column_stack([f] + [np.zeros_like(t)] * 5))
    return path


@pytest.mark.parametrize(
    "content, pattern",
    [
        (b"", r"the file is empty"),
        (b"not an mcap file at all\n", r"not an MCAP file \(it does not start with the MCAP magic bytes\)"),
        (
            "truncated",
            r"the recording holds no samples \(partial: the writing process ended before the first samples\)",
        ),
    ],
)
def test_report_on_a_file_that_is_no_recording_says_so_and_leaves_no_folder(tmp_path, short_run, content, pattern):
    """Before: "has no 'gearbox' metadata record" and an empty output folder."""
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(short_run.read_bytes()[:200] if content == "truncated" else content)
    out = tmp_path / "report"
    refused(cli("report", bad, "-o", out), 2, rf"error: report: .*bad\.mcap: {pattern}")
    assert not out.exists()


def test_compare_against_less_than_one_revolution_says_what_it_needs(tmp_path):
    """Before: ``revolutions must be in 1..0, got 0``. 10 ms at 2000 rpm is a third of a revolution; one
    revolution takes 30 ms."""
    sim = _synthetic_run(tmp_path / "sim.mcap", duration=0.01)
    t = np.arange(2560) / 25_600.0
    write_csv(
        tmp_path / "meas.csv",
        {"F_ring": (np.cos(21 * 2000 * np.pi / 30 * t), "N"), "n_in": (np.full(t.size, 2000.0), "rpm")},
        time=t,
    )
    (tmp_path / "map.toml").write_text(
        '[speed]\nchannel = "n_in"\nshaft = "input"\n\n[channels.F_ring]\nbearing = "B2"\ndirection = "Fx"\n'
        'unit = "N"\n\n[compare]\norders = [21]\n'
    )
    p = cli("compare", sim, tmp_path / "meas.csv", "--map", tmp_path / "map.toml", "-o", tmp_path / "cmp")
    refused(
        p,
        2,
        r"error: the simulated record .*sim\.mcap covers 0\.3\d* revolutions of the tacho shaft; the order comparison "
        r"needs at least 1 whole revolution \(a record of at least 0\.03 s at this speed\)",
    )


# --- files outside what the user named ------------------------------------------------------------------------


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="needs /etc/passwd")
@pytest.mark.parametrize(
    "key, edit",
    [
        (
            "gear_pairs[0].table.file",
            lambda d: d["gear_pairs"][0].update(table={"file": "../../../../../../etc/passwd"}),
        ),
        ("bearings[0].stiffness_map", lambda d: _bearing(d, stiffness_map="/etc/passwd")),
    ],
)
def test_files_outside_the_model_folder_are_refused_and_never_echoed(tmp_path, key, edit):
    """Before: ``../../../../etc/passwd`` (and any absolute path) was read and its first line echoed."""
    err = refused(cli("info", variant(tmp_path, "evil.toml", edit)), 2, r"error: .*evil\.toml: 1 error")
    assert re.search(rf"{re.escape(key)}: file '.*etc/passwd' lies outside the model's folder .*--allow-path DIR", err)
    assert PASSWD_FIRST_LINE not in err


@pytest.mark.skipif(not Path("/etc/passwd").is_file(), reason="needs /etc/passwd")
def test_allowed_folder_is_read_but_its_content_never_echoed(tmp_path):
    """With --allow-path /etc the file is read; it is no stiffness map, and the message says what was expected
    without quoting a byte of it."""
    model = variant(tmp_path, "m.toml", lambda d: _bearing(d, stiffness_map="/etc/passwd"))
    err = refused(cli("info", model, "--allow-path", "/etc"), 2, r"error: .*m\.toml: 1 error")
    assert "bearings[0].stiffness_map: passwd cannot be read as a stiffness map (CSV or NPZ" in err
    assert "first line must be '# mbs_gearbox bearing map v1'" in err
    assert PASSWD_FIRST_LINE not in err and "/bin/" not in err


def test_symbolic_link_inside_the_tree_to_a_file_outside_is_refused(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "map.csv").write_text("secret\n")
    inside = tmp_path / "model"
    inside.mkdir()
    (inside / "map.csv").symlink_to(outside / "map.csv")
    model = variant(inside, "m.toml", lambda d: _bearing(d, stiffness_map="map.csv"))
    err = refused(cli("check", model), 2, "error")
    assert "bearings[0].stiffness_map: file 'map.csv' lies outside the model's folder" in err
    assert "secret" not in err
    # allowed explicitly, the link is followed
    assert cli("check", model, "--allow-path", outside).returncode == 0


def test_run_output_that_is_a_symbolic_link_is_not_followed(tmp_path):
    """Before: the link was followed and its target overwritten."""
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    link = tmp_path / "run.mcap"
    link.symlink_to(target)
    refused(cli("run", QUICK, "--rigid-housing", "-o", link), 2, r"error: --output .*run\.mcap: is a symbolic link")
    assert target.read_text() == "keep me" and link.is_symlink()


def test_report_folder_with_a_planted_link_is_refused(tmp_path, short_run):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    out = tmp_path / "report"
    out.mkdir()
    (out / "summary.md").symlink_to(target)
    refused(
        cli("report", short_run, "-o", out),
        2,
        r"error: --output .*report: the folder holds symbolic links \(summary\.md\)",
    )
    assert target.read_text() == "keep me"


def test_recover_never_writes_through_a_link(tmp_path, short_run):
    partial = tmp_path / "p.mcap"
    partial.write_bytes(short_run.read_bytes()[:-300])
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    (tmp_path / "out.mcap").symlink_to(target)
    refused(cli("recover", partial, "-o", tmp_path / "out.mcap"), 2, r"error: --output .*out\.mcap: is a symbolic link")
    assert target.read_text() == "keep me"


# --- partial files --------------------------------------------------------------------------------------------


def test_recover_makes_a_partial_file_complete_and_says_where_it_ended(tmp_path, short_run):
    """A file cut in the middle of its last chunk: recover keeps every complete chunk, the standard reader
    reads the result, and its status names the time of the last sample kept."""
    from mcap.reader import make_reader

    partial = tmp_path / "p.mcap"
    data = short_run.read_bytes()
    partial.write_bytes(data[: len(data) // 2])
    before = recording_state(partial)
    assert not before.complete and before.end_time is not None
    p = cli("recover", partial)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    after = recording_state(partial)
    assert after.complete and after.messages == before.messages and after.end_time == before.end_time
    assert after.status == f"recovered (process ended at t = {before.end_time:.6g} s)"
    with open(partial, "rb") as f:
        assert sum(1 for _ in make_reader(f).iter_messages()) == before.messages
    # a complete file has nothing to recover
    refused(cli("recover", short_run), 2, r"error: .*short\.mcap: the file is complete \(status 'completed'\)")


def test_report_warns_on_a_partial_file_in_summary_and_titles(tmp_path, short_run):
    """Before: a partial file was analysed with exit 0 and no warning."""
    partial = tmp_path / "p.mcap"
    data = short_run.read_bytes()
    partial.write_bytes(data[: int(len(data) * 0.6)])
    out = tmp_path / "report"
    p = cli("report", partial, "-o", out)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert re.search(r"warning: p\.mcap: partial recording: the process ended at t = [0-9.]+ s", p.stderr)
    md = (out / "summary.md").read_text()
    assert md.startswith("> **Warning: partial recording: the process ended at t = ")
    assert "partial recording" in __import__("json").loads((out / "summary.json").read_text())["warning"]


def test_internal_errors_are_one_line_without_traceback(tmp_path):
    """An unexpected exception (here: a sweep study file that is a folder) never shows a traceback."""
    p = cli("sweep", "--study", tmp_path)
    assert "Traceback" not in p.stderr and p.returncode in (1, 2), p.stderr
    assert first_error(p).startswith("error: ")


@pytest.fixture(autouse=True)
def _no_leftovers(tmp_path):
    yield
    leftovers = [q.name for q in tmp_path.rglob("*") if q.name.endswith((".tmp", ".recover", ".resume"))]
    assert leftovers == [], f"temporary files left behind: {leftovers}"
    shutil.rmtree(tmp_path, ignore_errors=True)
