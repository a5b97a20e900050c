"""`cellsim.analyze` against `cellsim analyze` on the same data, and its errors."""

import csv
import json
import math

import numpy as np
import pytest

import cellsim


def growing_fronts(runs=4, times=12, n=64, seed=1):
    """Rough growing fronts: a random deposition with a little smoothing, (runs, times, n)."""
    rng = np.random.default_rng(seed)
    h = np.zeros((runs, times, n))
    cur = np.zeros((runs, n))
    for t in range(times):
        for _ in range(20):
            cur = cur + rng.random((runs, n))
            cur = 0.6 * cur + 0.2 * (np.roll(cur, 1, axis=1) + np.roll(cur, -1, axis=1))
        h[:, t, :] = cur
    return h


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([repr(v) if isinstance(v, float) else v for v in r])


def profile_rows(h, times, x):
    for r in range(h.shape[0]):
        for ti, t in enumerate(times):
            for i, xv in enumerate(x):
                yield (r, float(t), float(xv), float(h[r, ti, i]))


def cli_result(cellsim_cli, path, out, *args):
    cellsim_cli("analyze", path, "--out", out, "--no-plots", *args)
    report = json.loads((out / "exponents.json").read_text())
    return report


def same(a, b):
    """Equal JSON values, floats compared exactly (NaN never appears: serde writes null)."""
    assert type(a) is type(b) or (isinstance(a, (int, float)) and isinstance(b, (int, float))), (a, b)
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            same(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y)
    else:
        assert a == b, (a, b)


def compare_curves(result, out):
    """Every curve CSV the CLI wrote equals the arrays, value for value (empty field = NaN)."""
    assert result.curves, "no curves returned"
    for name, cols in result.curves.items():
        with open(out / f"{name}.csv") as f:
            rows = list(csv.reader(f))
        assert rows[0] == list(cols.keys()), name
        data = rows[1:]
        for k, col in enumerate(cols.values()):
            assert len(col) == len(data), name
            want = np.array([float(r[k]) if r[k] != "" else math.nan for r in data])
            np.testing.assert_array_equal(col, want, err_msg=f"{name}.csv column {rows[0][k]}")


def test_heights_equal_the_cli(tmp_path, cellsim_cli):
    h = growing_fronts()
    times = np.arange(1, 13) * 0.5
    x = np.arange(64) * 0.25
    path = tmp_path / "fronts.csv"
    write_csv(path, ["run", "t", "x", "h"], profile_rows(h, times, x))
    want = cli_result(cellsim_cli, path, tmp_path / "cli")
    got = cellsim.analyze(h, times, dx=0.25, name=str(path))
    same(got.report, want)
    assert got.exponents["beta"]["value"] == want["exponents"]["beta"]["value"]
    compare_curves(got, tmp_path / "cli")
    # The grid given as coordinates is read as the CSV reader reads it.
    same(cellsim.analyze(h, times, x=x, name=str(path)).report, want)


def test_options_reach_the_analysis(tmp_path, cellsim_cli):
    h = growing_fronts(seed=2)
    times = np.arange(1, 13, dtype=float)
    x = np.arange(64, dtype=float)
    path = tmp_path / "fronts.csv"
    write_csv(path, ["run", "t", "x", "h"], profile_rows(h, times, x))
    args = ["--open", "--detrend", "linear", "--beta-window", "2:10", "--per-decade", "6", "--all-times"]
    want = cli_result(cellsim_cli, path, tmp_path / "cli", *args)
    got = cellsim.analyze(
        h, times, x=x, name=str(path), open=True, detrend="linear", beta_window=(2, 10),
        per_decade=6, all_times=True,
    )
    same(got.report, want)
    assert got.report["periodic"] is False
    assert got.exponents["beta"]["window"]["lo"] == 2.0
    compare_curves(got, tmp_path / "cli")


def test_radial_equal_the_cli(tmp_path, cellsim_cli):
    n = 64
    theta = np.arange(n) * (2 * math.pi / n)
    r = 10.0 + growing_fronts(runs=3, times=10, n=n, seed=3) * 0.1
    times = np.arange(1, 11, dtype=float)
    path = tmp_path / "radial.csv"
    rows = (
        (k, float(t), float(theta[i]), float(r[k, ti, i]))
        for k in range(3) for ti, t in enumerate(times) for i in range(n)
    )
    write_csv(path, ["run", "t", "theta", "r"], rows)
    want = cli_result(cellsim_cli, path, tmp_path / "cli")
    got = cellsim.analyze(r, times, x=theta, geometry="radial", name=str(path))
    same(got.report, want)
    compare_curves(got, tmp_path / "cli")


class FakeFrame:
    """What analyze takes of a pandas DataFrame: `.columns` and `frame[name]`."""

    def __init__(self, data):
        self._data = data
        self.columns = list(data)

    def __getitem__(self, k):
        return self._data[k]


def test_point_table_equals_the_cli(tmp_path, cellsim_cli):
    rng = np.random.default_rng(4)
    run, t, x, y = [], [], [], []
    for k in range(3):
        for ti in range(1, 9):
            px = rng.random(400) * 32
            py = rng.random(400) * ti + 0.1 * ti * ti
            run += [k] * 400
            t += [float(ti)] * 400
            x += px.tolist()
            y += py.tolist()
    path = tmp_path / "points.csv"
    write_csv(path, ["run", "t", "x", "y"], zip(run, t, x, y))
    want = cli_result(cellsim_cli, path, tmp_path / "cli", "--geometry", "linear", "--dx", "1")
    frame = FakeFrame({"run": np.array(run), "t": np.array(t), "x": np.array(x), "y": np.array(y)})
    got = cellsim.analyze(frame, geometry="linear", dx=1.0, name=str(path))
    same(got.report, want)
    assert got.report["extraction"] is not None
    compare_curves(got, tmp_path / "cli")
    # A dict of columns is a table too.
    same(cellsim.analyze(dict(run=run, t=t, x=x, y=y), geometry="linear", dx=1.0, name=str(path)).report, want)


def test_point_table_needs_a_geometry():
    with pytest.raises(cellsim.Error, match="needs geometry linear"):
        cellsim.analyze({"run": [0] * 8, "t": [1.0] * 8, "x": list(range(8)), "y": [0.0] * 8})


@pytest.mark.parametrize(
    "heights, times, match",
    [
        (np.zeros((4, 64)), np.arange(4.0), r"shape \(4, 64\).*expected 3 dimensions"),
        (np.zeros((2, 3, 64), dtype=np.int64), np.arange(3.0), "dtype.*expected float64"),
        (np.zeros((2, 3, 64), dtype=np.float32), np.arange(3.0), "dtype.*expected float64"),
        ([[[1.0] * 64]], np.arange(1.0), "not a numpy array"),
        (np.zeros((2, 3, 64)), np.arange(4.0), "times has 4 value.*3 times"),
        (np.zeros((2, 3, 4)), np.arange(3.0), "too few points"),
        (np.zeros((2, 3, 64)), np.array([1.0, 1.0, 2.0]), "appears twice"),
    ],
)
def test_bad_arrays_raise_clear_errors(heights, times, match):
    with pytest.raises(cellsim.Error, match=match):
        cellsim.analyze(heights, times)


def test_nan_is_named():
    h = growing_fronts(runs=2, times=3, n=16)
    h[1, 2, 5] = np.nan
    with pytest.raises(cellsim.Error, match=r"heights\[1, 2, 5\] is NaN"):
        cellsim.analyze(h, np.arange(3.0))
    with pytest.raises(ValueError, match=r"times\[0\] is inf"):
        cellsim.analyze(h, np.array([np.inf, 1.0, 2.0]))


def test_bad_options_raise_clear_errors():
    h = growing_fronts(runs=2, times=5, n=16)
    t = np.arange(1.0, 6.0)
    with pytest.raises(cellsim.Error, match="unknown option 'beta'; valid options: geometry"):
        cellsim.analyze(h, t, beta=(1, 2))
    with pytest.raises(cellsim.Error, match="detrend 'cubic': expected 'mean' or 'linear'"):
        cellsim.analyze(h, t, detrend="cubic")
    with pytest.raises(cellsim.Error, match="beta_window"):
        cellsim.analyze(h, t, beta_window="soon")
    with pytest.raises(cellsim.Error, match="per_decade"):
        cellsim.analyze(h, t, per_decade=0)
    with pytest.raises(cellsim.Error, match="times is missing"):
        cellsim.analyze(h)


def test_table_errors_name_the_row():
    table = {"run": [0] * 8, "t": [1.0] * 8, "x": list(range(8)), "h": [0.0] * 7 + [math.nan]}
    with pytest.raises(cellsim.Error, match=r"<table>:8:4 \(column 'h'\).*not finite"):
        cellsim.analyze(table)
    with pytest.raises(cellsim.Error, match=r"the columns \[run,t,q\] are none of the layouts 'run,t,x,h'"):
        cellsim.analyze({"run": [0], "t": [1.0], "q": [1.0]})
    with pytest.raises(cellsim.Error, match=r"missing column 'y' \(layout run,t,x,y\)"):
        cellsim.analyze({"run": [0], "t": [1.0], "x": [1.0]}, layout="points")
    with pytest.raises(cellsim.Error, match="missing column.*run"):
        cellsim.analyze({"t": [1.0], "x": [1.0], "h": [1.0]})
