"""Paths the tests share: the checkout's scenarios and the build's executables (set by the
ctest entry; running pytest by hand, set FLOTILLA_SOURCE_DIR and FLOTILLA_BIN_DIR)."""

import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("FLOTILLA_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
BIN = pathlib.Path(os.environ.get("FLOTILLA_BIN_DIR", SOURCE / "build" / "bin"))


def scenario(name):
    return str(SOURCE / "deploy" / "configs" / f"{name}.textproto")


@pytest.fixture
def paper_2usv():
    return scenario("paper_2usv")


@pytest.fixture
def flotilla_bin():
    path = BIN / "flotilla"
    assert path.exists(), f"{path}: not built (deploy/run.sh build)"
    return path
