"""Shared helpers: the release `cellsim` binary the module is compared with."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli_path() -> pathlib.Path:
    """The `cellsim` binary: $CELLSIM_BIN, or target/release/cellsim of $CARGO_TARGET_DIR or the repository."""
    if os.environ.get("CELLSIM_BIN"):
        return pathlib.Path(os.environ["CELLSIM_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / "release" / "cellsim"


@pytest.fixture(scope="session")
def cellsim_cli():
    """Runs the CLI with the given arguments; fails (not skips) when the binary is missing."""
    exe = cli_path()
    if not exe.is_file():
        pytest.fail(
            f"the release binary {exe} is missing: build it with `cargo build --release -p cellsim-cli` "
            "or name it in CELLSIM_BIN"
        )

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"cellsim {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
        return r

    return run
