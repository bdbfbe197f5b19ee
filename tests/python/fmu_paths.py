"""Where the FMUs built by `cargo fmu` are: ${CARGO_TARGET_DIR:-<repo>/target}/fmu/."""

import os
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[2]


def fmu_dir() -> pathlib.Path:
    """The directory `cargo fmu` writes to (CARGO_TARGET_DIR is taken relative to the
    current directory, as cargo does)."""
    target = os.environ.get("CARGO_TARGET_DIR")
    base = pathlib.Path(target).resolve() if target else REPO / "target"
    return base / "fmu"


def fmu_path(name: str) -> pathlib.Path:
    """Path of `<name>.fmu`; a missing FMU is an error telling how to build it."""
    path = fmu_dir() / f"{name}.fmu"
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: run `cargo fmu` first")
    return path
