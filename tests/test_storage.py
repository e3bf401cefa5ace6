"""OpenSim Storage (.sto/.mot) I/O: round trips, header fields, units, error messages."""
from __future__ import annotations

import math

import numpy as np
import pytest

from paretoexo.errors import InputError
from paretoexo.io.storage import Table, converted_to_radians, read_table, write_table


def _table():
    t = np.linspace(0.0, 1.0, 11)
    data = np.column_stack([30 * np.sin(2 * np.pi * t), 0.9 + 0.01 * t, -45 + 90 * t])
    return t, ["hip_flexion_r", "pelvis_ty", "knee_angle_r"], data


def test_round_trip_keeps_values_and_header(tmp_path):
    t, cols, data = _table()
    path = write_table(tmp_path / "ik.mot", time=t, columns=cols, data=data, in_degrees=True,
                       extra_header={"DataType": "double"})
    text = path.read_text().splitlines()
    assert text[:6] == ["ik", "version=1", "nRows=11", "nColumns=4", "inDegrees=yes",
                        "DataType=double"]
    table = read_table(path)
    assert table.in_degrees and table.columns == cols and table.header["nRows"] == "11"
    np.testing.assert_allclose(table.time, t, rtol=1e-12)
    np.testing.assert_allclose(table.data, data, rtol=1e-11)
    again = read_table(write_table(tmp_path / "again.sto", table))
    np.testing.assert_allclose(again.data, data, rtol=1e-11)
    assert again.in_degrees


def test_degrees_to_radians_spares_translations(tmp_path):
    t, cols, data = _table()
    path = write_table(tmp_path / "ik.mot", time=t, columns=cols, data=data, in_degrees=True)
    rad = read_table(path, to_radians=True)
    assert not rad.in_degrees and rad.header["inDegrees"] == "no"
    np.testing.assert_allclose(rad.column("hip_flexion_r"), np.radians(data[:, 0]))
    np.testing.assert_allclose(rad.column("knee_angle_r"), np.radians(data[:, 2]))
    np.testing.assert_allclose(rad.column("pelvis_ty"), data[:, 1])  # metres, untouched
    table = read_table(path)
    assert converted_to_radians(table).column("knee_angle_r")[0] == pytest.approx(-math.pi / 4)


def test_radians_file_is_not_converted(tmp_path):
    t, cols, data = _table()
    path = write_table(tmp_path / "rad.sto", time=t, columns=cols, data=data, in_degrees=False)
    np.testing.assert_allclose(read_table(path, to_radians=True).data, data, rtol=1e-11)


def test_real_opensim_files(raw_data):
    ik = read_table(raw_data / "Pipelines" / "Gait10dof18musc" / "OutputReference" / "IK" /
                    "subject01_walk_IK.mot", to_radians=True)
    assert len(ik.time) == 151 and len(ik.columns) == 10
    assert np.ptp(ik.column("knee_angle_r")) == pytest.approx(math.radians(65), abs=0.2)
    grf = read_table(raw_data / "Pipelines" / "Gait10dof18musc" / "ExperimentalData" /
                     "subject01_walk_grf.mot")  # trailing tabs on every line
    assert len(grf.columns) == 18 and len(grf.time) == 1501


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


HEAD = "x\nversion=1\nnRows={r}\nnColumns={c}\ninDegrees=no\nendheader\n"


def test_missing_and_misspelt_column(tmp_path):
    t, cols, data = _table()
    table = read_table(write_table(tmp_path / "ik.mot", time=t, columns=cols, data=data))
    with pytest.raises(InputError) as err:
        table.column("knee_angle_l")
    assert str(err.value) == (f"{tmp_path / 'ik.mot'}, column 'knee_angle_l': missing; expected "
                              "a column named 'knee_angle_l' (did you mean knee_angle_r?)")
    with pytest.raises(InputError, match=r"column 'lumbar': missing; expected a column named "
                                         r"'lumbar'$"):
        table.require(["hip_flexion_r", "lumbar"])


def test_nan_value(tmp_path):
    path = _write(tmp_path, "nan.sto", HEAD.format(r=2, c=2) + "time\ta\n0\t1\n0.1\tnan\n")
    with pytest.raises(InputError) as err:
        read_table(path)
    assert str(err.value) == f"{path}, column 'a': row 2 (time 0.1) is not finite; expected a number"


def test_non_increasing_time(tmp_path):
    path = _write(tmp_path, "t.sto", HEAD.format(r=3, c=2) + "time\ta\n0\t1\n0.2\t2\n0.2\t3\n")
    with pytest.raises(InputError) as err:
        read_table(path)
    assert str(err.value) == f"{path}, time: not increasing at row 3 (0.2 s then 0.2 s)"


def test_header_counts_must_match(tmp_path):
    rows = _write(tmp_path, "rows.sto", HEAD.format(r=5, c=2) + "time\ta\n0\t1\n0.1\t2\n")
    with pytest.raises(InputError, match=r"rows\.sto, nRows: header says 5 but the file has 2 rows"):
        read_table(rows)
    cols = _write(tmp_path, "cols.sto", HEAD.format(r=2, c=3) + "time\ta\n0\t1\n0.1\t2\n")
    with pytest.raises(InputError, match=r"cols\.sto, nColumns: header says 3 but the file has 2"):
        read_table(cols)


def test_structural_errors(tmp_path):
    no_end = _write(tmp_path, "noend.sto", "x\nversion=1\ntime\ta\n0\t1\n")
    with pytest.raises(InputError, match=r"noend\.sto, header: no 'endheader' line"):
        read_table(no_end)
    text = _write(tmp_path, "text.sto", HEAD.format(r=1, c=2) + "time\ta\n0\tabc\n")
    with pytest.raises(InputError, match=r"text\.sto, column 'a': row 1: value 'abc' is not a number"):
        read_table(text)
    short = _write(tmp_path, "short.sto", HEAD.format(r=1, c=2) + "time\ta\n0\n")
    with pytest.raises(InputError, match=r"short\.sto, row 1: has 1 values; expected 2"):
        read_table(short)
    first = _write(tmp_path, "first.sto", HEAD.format(r=1, c=2) + "t\ta\n0\t1\n")
    with pytest.raises(InputError, match=r"first\.sto, column labels: first label is 't'"):
        read_table(first)
    dup = _write(tmp_path, "dup.sto", HEAD.format(r=1, c=3) + "time\ta\ta\n0\t1\t2\n")
    with pytest.raises(InputError, match=r"dup\.sto, column 'a': appears more than once"):
        read_table(dup)
    with pytest.raises(InputError, match=r"absent\.sto: cannot be read"):
        read_table(tmp_path / "absent.sto")


def test_table_contains():
    table = Table(np.array([0.0, 1.0]), ["a"], np.zeros((2, 1)))
    assert "a" in table and "b" not in table


def test_source_digest_follows_the_code_not_its_docstrings(tmp_path):
    """A cache key's code digest: a docstring or comment edit keeps it (every finished
    simulation and solve is reused), a changed constant, operator or name changes it, and a
    non-Python set-up file counts byte for byte."""
    from paretoexo.io.source import source_digest

    module = tmp_path / "scores.py"
    table = tmp_path / "setup.toml"
    table.write_text("weight = 1\n")
    code = ('"""Scores."""\n\nSCALE = 2.0\n\n\nclass Score:\n    """A score."""\n\n'
            '    def value(self, x):\n        """Eq. 3."""\n        return SCALE * x  # W/kg\n')
    module.write_text(code)
    reference = source_digest([module, table])
    for edit in (code.replace("Eq. 3.", "Eq. 3 of the paper."),
                 code.replace("# W/kg", "# in W per kg"),
                 code.replace('    """A score."""\n\n', "")):
        module.write_text(edit)
        assert source_digest([module, table]) == reference, edit
    for edit in (code.replace("SCALE = 2.0", "SCALE = 2.5"),
                 code.replace("SCALE * x", "SCALE + x"),
                 code.replace("def value", "def rate")):
        module.write_text(edit)
        assert source_digest([module, table]) != reference, edit
    module.write_text(code)
    table.write_text("weight = 2\n")
    assert source_digest([module, table]) != reference
