"""`cellsim.Simulation` against `cellsim run`, interruption, checkpoints and the readers."""

import _thread
import json
import signal
import threading

import numpy as np
import pytest

import cellsim

STEPS = 300
SEED = 11


def snapshot_columns(path):
    """cell, parent, node and the six coordinates of snapshot.csv, as numbers."""
    lines = path.read_text().splitlines()
    assert lines[0] == "cell,parent,node,x,y,z,vx,vy,vz"
    rows = [l.split(",") for l in lines[1:]]
    ids = np.array([int(r[0]) for r in rows])
    parents = np.array([int(r[1]) if r[1] else -1 for r in rows])
    values = np.array([[float(v) for v in r[3:]] for r in rows])
    return ids, parents, values


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory, cellsim_cli):
    """The demo preset as a file, run by the CLI for STEPS steps with SEED, with a trajectory."""
    d = tmp_path_factory.mktemp("demo")
    cfg = d / "demo.toml"
    cfg.write_text(cellsim_cli("presets", "show", "demo").stdout)
    out = d / "out"
    cellsim_cli(
        "run", cfg, "--steps", STEPS, "--seed", SEED, "--quiet", "--out", out, "--traj-every", 100,
        "--xyz-every", 100, "--xyz-nodes",
    )
    return cfg, out


def test_simulation_equals_the_cli_bit_for_bit(demo_run, tmp_path):
    cfg, out = demo_run
    sim = cellsim.Simulation(cfg, seed=SEED, steps=STEPS)
    sim.run()
    assert sim.step_count == STEPS
    mine = tmp_path / "snapshot.csv"
    sim.write_snapshot(mine)
    assert mine.read_bytes() == (out / "snapshot.csv").read_bytes()
    ids, parents, values = snapshot_columns(out / "snapshot.csv")
    pos = sim.positions()
    assert pos.shape == (sim.cell_count, 180, 3) and pos.dtype == np.float64
    np.testing.assert_array_equal(pos.reshape(-1, 3), values[:, :3])
    np.testing.assert_array_equal(sim.velocities().reshape(-1, 3), values[:, 3:])
    cells = sim.cells()
    np.testing.assert_array_equal(np.repeat(cells["id"], 180), ids)
    np.testing.assert_array_equal(np.repeat(cells["parent"], 180), parents)
    assert set(cells) == {"id", "parent", "kind", "centre", "volume", "pressure"}
    assert (cells["kind"] == 0).all() and (cells["volume"] > 0).all()


def test_same_from_the_preset_the_text_and_a_dict(demo_run):
    cfg, _ = demo_run
    a = cellsim.Simulation("demo", seed=SEED)
    b = cellsim.Simulation(cfg.read_text(), seed=SEED)
    assert a.config == b.config
    tomllib = pytest.importorskip("tomllib")
    c = cellsim.Simulation(tomllib.loads(a.config))
    assert c.config == a.config
    for s in (a, b):
        s.step(40)
    np.testing.assert_array_equal(a.positions(), b.positions())


def test_run_until_a_time():
    sim = cellsim.Simulation("demo")
    dt = float(next(l for l in sim.config.splitlines() if l.startswith("dt ")).split("=")[1])
    sim.run(until=25 * dt)
    assert sim.step_count == 25
    assert sim.time == 25 * dt


def test_keyboard_interrupt_leaves_a_whole_step(tmp_path):
    sim = cellsim.Simulation("demo", seed=3)
    # Python installs its KeyboardInterrupt handler only where SIGINT was not ignored at start
    # (a job started in the background by a shell ignores it), and interrupt_main does nothing
    # without one: install it for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step(10**9)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    done = sim.step_count
    assert 0 < done < 10**9
    sim.step(5)
    assert sim.step_count == done + 5
    # The state is that of an uninterrupted run of as many steps.
    fresh = cellsim.Simulation("demo", seed=3)
    fresh.step(done + 5)
    np.testing.assert_array_equal(sim.positions(), fresh.positions())
    np.testing.assert_array_equal(sim.velocities(), fresh.velocities())


def test_checkpoint_resume_continues_bit_for_bit(tmp_path):
    sim = cellsim.Simulation("demo", seed=5)
    sim.step(60)
    path = tmp_path / "state.ckpt"
    sim.checkpoint(path)
    back = cellsim.Simulation.resume(path)
    assert back.step_count == 60 and back.time == sim.time
    sim.step(60)
    back.step(60)
    np.testing.assert_array_equal(sim.positions(), back.positions())
    ck = cellsim.read_checkpoint(path)
    assert ck["step"] == 60
    assert ck["positions"].shape == (len(ck["ids"]), 180, 3)
    assert ck["config"] == sim.config


def test_read_trajectory(demo_run):
    _, out = demo_run
    traj = cellsim.read_trajectory(out / "trajectory.cellsim3d.bin")
    frames = traj["frames"]
    assert [f["step"] for f in frames] == [0, 100, 200, 300]
    last = frames[-1]
    assert last["positions"].dtype == np.float32
    assert last["positions"].shape == (len(last["ids"]), 180, 3)
    _, _, values = snapshot_columns(out / "snapshot.csv")
    np.testing.assert_allclose(last["positions"].reshape(-1, 3), values[:, :3], rtol=1e-6, atol=1e-5)


def test_errors_name_what_is_wrong(tmp_path):
    with pytest.raises(cellsim.Error, match="neither a preset .*demo"):
        cellsim.Simulation("no-such-preset")
    with pytest.raises(cellsim.Error, match=r"(?s)the configuration text: .*steps = -1"):
        cellsim.Simulation("[run]\nsteps = -1\n")
    with pytest.raises(cellsim.Error, match="unknown"):
        cellsim.Simulation({"run": {"stepz": 10}})
    with pytest.raises(OSError, match="missing.ckpt"):
        cellsim.Simulation.resume(tmp_path / "missing.ckpt")
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(cellsim.Error, match="bad.ckpt"):
        cellsim.read_checkpoint(bad)
    with pytest.raises(cellsim.Error, match="until"):
        cellsim.Simulation("demo").run(until=float("nan"))


def test_read_extended_xyz(demo_run):
    """The XYZ frames of the CLI's run: the last one is the final state, bit for bit."""
    _, out = demo_run
    traj = cellsim.read_trajectory(out / "colony.xyz")
    assert traj["format"] == "extxyz"
    frames = traj["frames"]
    assert [int(f["info"]["Step"]) for f in frames] == [0, 100, 200, 300]
    last = frames[-1]
    ids, _, values = snapshot_columns(out / "snapshot.csv")
    cells = last["columns"]["kind"] == 0
    np.testing.assert_array_equal(last["positions"][cells], values[:, :3])
    np.testing.assert_array_equal(last["columns"]["cell"][cells], ids)
    assert last["positions"].shape == (last["count"], 3)
    with pytest.raises(cellsim.Error, match=r"bad.xyz:2: "):
        bad = out / "bad.xyz"
        bad.write_text("1\nProperties=pos:Q:3\n0 0 0\n")
        cellsim.read_trajectory(bad)


def test_run_writes_the_folder_the_cli_writes(tmp_path, cellsim_cli):
    """`cellsim.run` and `cellsim run` write the same files with the same bytes (run.json
    apart, which holds timings), and `cellsim.resume` continues a checkpointed run from an
    earlier checkpoint to the same bytes."""
    cfg = tmp_path / "demo.toml"
    cfg.write_text(cellsim_cli("presets", "show", "demo").stdout)
    cli = tmp_path / "cli"
    cellsim_cli("run", cfg, "--out", cli, "--steps", STEPS, "--seed", SEED, "--quiet",
                "--checkpoint-every", 100, "--xyz-every", 100, "--traj-every", 100)
    py = tmp_path / "py"
    record = cellsim.run(str(cfg), py, steps=STEPS, seed=SEED, checkpoint_every=100,
                         xyz_every=100, traj_every=100)
    assert record["ended"] == "completed" and record["steps_done"] == STEPS
    assert record["outputs"]["checkpoint_every"] == 100 and record["replicate"] is None
    names = ["timeseries.csv", "snapshot.csv", "colony.png", "config.toml", "colony.xyz",
             "trajectory.cellsim3d.bin"]
    for name in names:
        assert (py / name).read_bytes() == (cli / name).read_bytes(), name
    with pytest.raises(cellsim.Error, match="earlier run"):
        cellsim.run(str(cfg), py, steps=STEPS, seed=SEED)
    with pytest.raises(cellsim.Error, match="nothing to resume"):
        cellsim.resume(py)
    # As if the run had been stopped after its checkpoint at step 200: the newest checkpoint
    # gone, run.json not completed. The resume cuts the appended files back and ends with the
    # same bytes.
    newest = sorted((py / "checkpoints").glob("*.ckpt"))[-1]
    assert newest.name.endswith("300.ckpt")
    newest.unlink()
    (py / "run.json").write_text(json.dumps({**record, "ended": "interrupted"}))
    resumed = cellsim.resume(py)
    assert resumed["ended"] == "completed" and resumed["resumed_from"].endswith("200.ckpt")
    for name in names:
        assert (py / name).read_bytes() == (cli / name).read_bytes(), name


def test_study_writes_the_files_cellsim_study_writes(tmp_path, cellsim_cli):
    """`cellsim.study` runs the replicates and writes the study as `cellsim study` does: the
    same tables and time series byte for byte; `cellsim.ensemble` skips the finished ones."""
    short = ["--steps", "2000", "--output-every", "250"]
    cli = tmp_path / "cli"
    cellsim_cli("study", "demo", "--runs", 2, "-q", "--out", cli, *short)
    py = tmp_path / "py"
    result = cellsim.study("demo", py, runs=2, steps=2000, output_every=250)
    assert "| this study (2 runs) | weak |" in result["table"]
    assert result["table"] == (py / "table.md").read_text()
    assert str(py / "table.json") in result["files"]
    for name in ["table.md", "replicates.csv", "centres.csv", "run-000/timeseries.csv",
                 "run-001/timeseries.csv", "run-001/divisions.csv"]:
        assert (py / name).read_bytes() == (cli / name).read_bytes(), name
    centres = cellsim.ensemble("demo", py, runs=2, steps=2000, output_every=250)
    assert centres == str(py / "centres.csv")
    with pytest.raises(cellsim.Error, match="runs = 0"):
        cellsim.ensemble("demo", tmp_path / "none", runs=0)
    with pytest.raises(cellsim.Error, match="threads = 0: give at least 1"):
        cellsim.ensemble("demo", tmp_path / "none", runs=1, threads=0)
    with pytest.raises(cellsim.Error, match="threads = 100000: at most"):
        cellsim.ensemble("demo", tmp_path / "none", runs=1, threads=100000)
    with pytest.raises(cellsim.Error, match="an ensemble of another configuration"):
        cellsim.ensemble("demo", py, runs=2, steps=1000)
