"""Import of measured runs: unit table, CSV, UFF 58/58b (written by pyuff itself), MCAP,
and the channel map."""

import numpy as np
import pytest
import pyuff

from mbs_gearbox.measured import (
    UnitError,
    load_channel_map,
    load_measured,
    read_csv,
    read_mcap_run,
    read_uff,
    unit_info,
    write_csv,
    write_uff,
)
from mbs_gearbox.record import Recorder


def test_unit_table_factors():
    # SI prefixes (BIPM SI Brochure, 9th ed., 2019, Table 7); standard gravity
    # g_n = 9.80665 m/s^2 (3rd CGPM, 1901); 1 rpm = 2 pi / 60 rad/s
    assert unit_info("kN", "x")[1:] == ("force", 1e3)
    assert unit_info("mN", "x")[1:] == ("force", 1e-3)
    assert unit_info("mV", "x")[1:] == ("voltage", 1e-3)
    assert unit_info("g", "x")[1:] == ("acceleration", 9.80665)
    assert unit_info("mm/s", "x")[1:] == ("velocity", 1e-3)
    assert unit_info("rpm", "x")[2] == pytest.approx(2 * np.pi / 60, rel=1e-15)
    assert unit_info("Hz", "x")[2] == pytest.approx(2 * np.pi, rel=1e-15)
    assert unit_info("m/s2", "x")[0] == "m/s^2"
    with pytest.raises(UnitError, match=r"run\.csv, channel 'A1': unknown unit 'furlong'"):
        unit_info("furlong", "run.csv, channel 'A1'")


def test_csv_sample_rate_header(tmp_path):
    x = np.linspace(-1.0, 1.0, 101)
    p = tmp_path / "a.csv"
    write_csv(p, {"B1_Fx": (x, "kN"), "acc": (x, "g")}, sample_rate=2048.0, metadata={"rig": "ISMA 2018 bearing rig"})
    text = p.read_text().splitlines()
    assert text[:3] == ["# rig: ISMA 2018 bearing rig", "# sample_rate_hz: 2048.0", "B1_Fx [kN],acc [g]"]
    run = read_csv(p)
    assert run.metadata["rig"] == "ISMA 2018 bearing rig"
    fx = run.channel("B1_Fx")
    assert (fx.unit, fx.source_unit, fx.quantity, fx.sample_rate) == ("N", "kN", "force", 2048.0)
    np.testing.assert_allclose(fx.values, 1e3 * x, rtol=1e-9)
    np.testing.assert_allclose(run.channel("acc").values, 9.80665 * x, rtol=1e-9)
    np.testing.assert_allclose(fx.time[:3], [0, 1 / 2048, 2 / 2048])


def test_csv_time_column_nan_and_errors(tmp_path):
    p = tmp_path / "b.csv"
    p.write_text("time_s,F [N],v [mm/s]\n0.0,1,2\n0.001,,3\n0.002,nan,4\n0.003,5,6\n")
    run = read_csv(p)
    f = run.channel("F")
    assert f.sample_rate == pytest.approx(1000.0) and f.t0 == 0.0
    assert np.isnan(f.values[1:3]).all()
    np.testing.assert_allclose(run.channel("v").values, [2e-3, 3e-3, 4e-3, 6e-3])
    with pytest.raises(ValueError, match=r"no channel 'x'.*F, v"):
        run.channel("x")
    bad = tmp_path / "bad.csv"
    bad.write_text("# sample_rate_hz: 100\nB1_Fx [kN],A2 [furlong]\n1,2\n")
    with pytest.raises(UnitError, match=r"bad\.csv, channel 'A2': unknown unit 'furlong'"):
        read_csv(bad)
    bad.write_text("B1_Fx [kN]\n1\n2\n")
    with pytest.raises(ValueError, match="no time base"):
        read_csv(bad)
    bad.write_text("# sample_rate_hz: 100\nB1_Fx\n1\n2\n")
    with pytest.raises(ValueError, match=r"must be 'name \[unit\]'"):
        read_csv(bad)


@pytest.mark.parametrize("binary", [0, 1])
def test_uff58_written_by_pyuff(tmp_path, binary):
    """A file written by pyuff's own prepare_58 (not by our writer) is read with its units."""
    p = tmp_path / "c.uff"
    fs = 512.0
    t = np.arange(256) / fs
    v = np.sin(2 * np.pi * 8 * t)
    uff = pyuff.UFF(str(p))
    for name, unit, scale in (("acc_P1_z", "g", 1.0), ("vel_P2_x", "mm/s", 3.0)):
        uff.write_sets(
            pyuff.prepare_58(
                binary=binary,
                func_type=1,
                id1=name,
                rsp_node=1,
                rsp_dir=3,
                ref_node=0,
                ref_dir=0,
                data=scale * v,
                x=t,
                abscissa_spacing=1,
                abscissa_spec_data_type=17,
                abscissa_axis_units_lab="s",
                ordinate_spec_data_type=12,
                ordinate_axis_units_lab=unit,
                orddenom_spec_data_type=0,
                z_axis_spec_data_type=0,
            ),
            mode="add",
        )
    run = read_uff(p)
    a, w = run.channel("acc_P1_z"), run.channel("vel_P2_x")
    assert (a.unit, a.source_unit, w.unit) == ("m/s^2", "g", "m/s")
    # record 7 stores the abscissa increment as E13.5 (6 significant digits), also in 58b
    assert a.sample_rate == pytest.approx(fs, rel=1e-5)
    # ASCII 58 stores E20.12 (12 digits): 1e-10 relative
    np.testing.assert_allclose(a.values, 9.80665 * v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(w.values, 3e-3 * v, rtol=0, atol=1e-12)


def test_uff_writer_round_trip_and_missing_unit(tmp_path):
    p = tmp_path / "d.uff"
    x = np.cos(np.arange(300) * 0.1)
    write_uff(p, {"SG1": (x, "mV/V")}, 1000.0, binary=True)
    ch = load_measured(p).channel("SG1")
    assert (ch.source_unit, ch.unit, ch.quantity) == ("mV/V", "V/V", "bridge")
    np.testing.assert_allclose(ch.values, 1e-3 * x, rtol=1e-12)
    with pytest.raises(ValueError, match="exists"):
        write_uff(p, {"SG1": (x, "mV/V")}, 1000.0)
    q = tmp_path / "e.uff"
    pyuff.UFF(str(q)).write_sets(
        pyuff.prepare_58(
            binary=1,
            func_type=1,
            id1="nounit",
            rsp_node=1,
            rsp_dir=1,
            ref_node=0,
            ref_dir=0,
            data=x,
            x=np.arange(300) / 1e3,
            abscissa_spacing=1,
            abscissa_spec_data_type=17,
            ordinate_spec_data_type=1,
            orddenom_spec_data_type=0,
            z_axis_spec_data_type=0,
        ),
        mode="add",
    )
    with pytest.raises(ValueError, match=r"e\.uff: dataset 0 \('nounit'\) has no ordinate"):
        read_uff(q)


def test_mcap_run_as_measurement(tmp_path):
    p = tmp_path / "other.mcap"
    t = np.arange(1000) * 1e-4
    with Recorder(block_size=300).open(p, {"model_hash": "abc"}) as rec:
        rec.add_group("/bearing/B3/force", ["Fx", "Fy", "Fz", "Mx", "My", "Mz"], ["N", "N", "N", "N m", "N m", "N m"])
        rec.append("/bearing/B3/force", t, np.column_stack([t, 2 * t, 3 * t, t, t, t]))
        rec.add_group("/shaft/in/speed", ["angle", "speed"], ["rad", "rad/s"])
        rec.append("/shaft/in/speed", t, np.column_stack([100 * t, np.full_like(t, 100)]))
    run = read_mcap_run(p)
    assert set(run.channels) == {
        "/bearing/B3/force/Fx",
        "/bearing/B3/force/Fy",
        "/bearing/B3/force/Fz",
        "/shaft/in/speed/speed",
    }
    fy = run.channel("/bearing/B3/force/Fy")
    assert fy.sample_rate == pytest.approx(1e4) and fy.unit == "N"
    np.testing.assert_allclose(fy.values, 2 * t)
    assert run.metadata["run.model_hash"] == "abc"
    with pytest.raises(ValueError, match="unknown measured-data suffix '.txt'"):
        load_measured(tmp_path / "x.txt")


MAP = """
[tacho]
channel = "tacho"
pulses_per_rev = 21
shaft = "input"

[channels.B1_Fx]
bearing = "B1"
direction = "Fx"
sign = -1
calibration = 1.01
unit = "kN"

[channels.acc1]
point = "P3"
direction = "z"
unit = "g"

[compare]
orders = [21, 42]
"""


def test_channel_map(tmp_path):
    p = tmp_path / "map.toml"
    p.write_text(MAP)
    m = load_channel_map(p)
    fx, acc = m.entries
    assert (fx.kind, fx.item, fx.direction, fx.sign, fx.calibration) == ("bearing", "B1", "Fx", -1.0, 1.01)
    assert (acc.kind, acc.item, acc.label) == ("point", "P3", "point P3 z")
    assert (m.tacho.pulse_channel, m.tacho.pulses_per_rev, m.tacho.shaft) == ("tacho", 21, "input")
    assert m.orders == (21.0, 42.0)


@pytest.mark.parametrize(
    "edit, message",
    [
        (('direction = "Fx"', 'direction = "Fw"'), r"\[channels\.B1_Fx\]: direction must be"),
        (
            ('unit = "kN"', 'unit = "m/s^2"'),
            r"\[channels\.B1_Fx\]: unit 'm/s\^2' is a "
            r"acceleration unit, but a force is needed",
        ),
        (('unit = "g"', 'unit = "kN"'), r"\[channels\.acc1\]: unit 'kN' is a force unit"),
        (("sign = -1", "sign = 2"), "sign must be"),
        (("pulses_per_rev = 21", "pulses_per_rev = 0"), "pulses_per_rev must be >= 1"),
        (('point = "P3"', 'point = "P3"\nbearing = "B2"'), "exactly one of 'bearing'"),
    ],
)
def test_channel_map_errors(tmp_path, edit, message):
    p = tmp_path / "map.toml"
    p.write_text(MAP.replace(*edit))
    with pytest.raises(ValueError, match=message):
        load_channel_map(p)
