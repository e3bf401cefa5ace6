"""The fast writers of a study's files give the bytes of the reference writers: a float table's
CSV is ``DataFrame.to_csv(index=False, float_format="%.10g")`` byte for byte (pandas is the
reference), and an OpenSim Storage file's rows are Python's own ``f"{v:.12g}"`` of every value."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from paretoexo.io.storage import read_table, write_table
from paretoexo.sweep.outputs import FLOAT_FORMAT, csv_text


def _reference(frame: pd.DataFrame) -> str:
    return frame.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n")


def test_float_table_csv_is_pandas_bytes():
    rng = np.random.default_rng(11)
    values = rng.normal(size=(300, 6)) * 10.0 ** rng.integers(-300, 300, (300, 6))
    values[:6, 0] = [-0.0, 0.0, np.inf, -np.inf, 5e-324, 100.0]   # signed zero, inf, subnormal
    frame = pd.DataFrame(values, columns=["percent_cycle", "hip_r_actuator_torque",
                                          "knee_r_joint_torque", "a.b", "c-d", "E9"])
    assert csv_text(frame) == _reference(frame)
    assert csv_text(frame.iloc[:0]) == _reference(frame.iloc[:0])


@pytest.mark.parametrize("frame", [
    pd.DataFrame({"x": [1.0, np.nan], "y": [2.0, 3.0]}),          # NaN: written empty
    pd.DataFrame({"label": ["Aa", "b,c"], "v": [1.5, 2.5]}),      # text needing quotes
    pd.DataFrame({"n": [1, 2], "v": [0.1, 0.2]}),                  # integers
    pd.DataFrame({"a b": [1.0], "v": [2.0]}),                       # a name pandas quotes
])
def test_other_tables_are_pandas_bytes(frame):
    assert csv_text(frame) == _reference(frame)


def test_storage_rows_are_pythons_own_format(tmp_path):
    rng = np.random.default_rng(12)
    time = np.linspace(0.2, 1.4, 57)
    data = rng.normal(size=(57, 4)) * 10.0 ** rng.integers(-200, 200, (57, 4))
    data[:5, 0] = [-0.0, np.inf, -np.inf, np.nan, 5e-324]
    path = write_table(tmp_path / "t.sto", time=time, columns=["a", "b_tx", "c", "d"],
                       data=data, name="t", in_degrees=False)
    rows = path.read_text().split("endheader\n", 1)[1].splitlines()[1:]
    assert rows == ["\t".join(f"{v:.12g}" for v in (t, *row)) for t, row in zip(time, data)]
    finite = write_table(tmp_path / "f.sto", time=time[5:], columns=["a", "b_tx", "c", "d"],
                         data=data[5:], name="f", in_degrees=False)
    np.testing.assert_allclose(read_table(finite, check_time=False).data, data[5:], rtol=1e-11)
