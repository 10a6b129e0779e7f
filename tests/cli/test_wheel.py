"""The wheel: one import package, esec_drake, with its data (models, scenes, sequences,
libraries, reference data, the example tracks file, the human experiment's page) and the ``esec`` console script.
Built from a copy of the checkout (no build/ left in it, none of its stale files in the
wheel); not installed (installing Drake in a fresh venv is too slow for the tests)."""
import configparser
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SKIP = shutil.ignore_patterns(".git", ".venv", "build", "out", "*.egg-info", "__pycache__",
                              ".pytest_cache", "*.pyc")

# Files that must be in the wheel (besides every module), by the package path.
DATA = [
    "esec_drake/models/package.xml",
    "esec_drake/models/block_world/table.dmd.yaml",
    "esec_drake/models/block_world/table.sdf",
    "esec_drake/models/robot_cell/config1.dmd.yaml",
    "esec_drake/models/robot_cell/config2.dmd.yaml",
    "esec_drake/models/robot_cell/iiwa14.sdf",
    "esec_drake/models/robot_cell/box.sdf",
    "esec_drake/models/robot_cell/box_shell.obj",
    "esec_drake/models/robot_cell/unit_box.obj",
    "esec_drake/cli/scenes/block_world.yaml",
    "esec_drake/cli/scenes/robot_cell.yaml",
    "esec_drake/cli/sequence1.yaml",
    "esec_drake/cli/sequence2.yaml",
    "esec_drake/cli/sequence3.yaml",
    "esec_drake/cli/examples/hide.tracks.json",
    "esec_drake/libraries/block_world_esec.json",
    "esec_drake/libraries/block_world_sec.json",
    "esec_drake/reference/figure1_hide_esec.json",
    "esec_drake/reference/paper_tables.json",
    "esec_drake/reference/iiwa14_kinematics.json",
    "esec_drake/human_study/static/index.html",
    "esec_drake/human_study/static/experiment.js",
    "esec_drake/human_study/static/player.js",
    "esec_drake/human_study/static/style.css",
]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"
    shutil.copytree(REPO, source, ignore=SKIP, symlinks=True)
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps",
                           "-q", "-w", str(tmp / "dist")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    (path,) = (tmp / "dist").glob("*.whl")
    with zipfile.ZipFile(path) as archive:
        yield archive


def test_one_import_package(wheel):
    tops = {name.split("/")[0] for name in wheel.namelist()}
    dist_info = {t for t in tops if t.endswith(".dist-info")}
    assert tops - dist_info == {"esec_drake"}
    (info,) = dist_info
    assert wheel.read(f"{info}/top_level.txt").decode().split() == ["esec_drake"]


def test_every_module_of_the_checkout(wheel):
    names = set(wheel.namelist())
    for folder, package in (("systems", "esec_drake"), ("diagrams", "esec_drake/diagrams"),
                            ("sequences", "esec_drake/cli")):
        for root, dirs, files in os.walk(os.path.join(REPO, folder)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            rel = os.path.relpath(root, os.path.join(REPO, folder))
            for name in files:
                if name.endswith(".py"):
                    inside = os.path.normpath(os.path.join(package, rel, name))
                    assert inside in names, inside


def test_the_data_files(wheel):
    names = set(wheel.namelist())
    missing = [name for name in DATA if name not in names]
    assert missing == []
    # every model file of the checkout, whatever new ones are added
    for root, _, files in os.walk(os.path.join(REPO, "models")):
        for name in files:
            if name.endswith((".sdf", ".dmd.yaml", ".obj", ".xml")):
                rel = os.path.relpath(os.path.join(root, name), os.path.join(REPO, "models"))
                assert f"esec_drake/models/{rel}" in names, rel


def test_the_console_script(wheel):
    (info,) = {n.split("/")[0] for n in wheel.namelist() if ".dist-info/" in n}
    entry_points = configparser.ConfigParser()
    entry_points.read_string(wheel.read(f"{info}/entry_points.txt").decode())
    assert dict(entry_points["console_scripts"]) == {"esec": "esec_drake.cli.main:main"}
