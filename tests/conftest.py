"""Test options: ``--full-matrix`` runs every robot action for both robots in both
configurations (about 20 actions x 25 s); without it CI runs one per configuration.
``--full-demo`` runs ``make demo``'s game in all three modes (about 6 minutes); without
it the demo test plays the ESEC game only (the modes share every line of the demo's
code but the mode's name)."""
import pytest


def pytest_addoption(parser):
    parser.addoption("--full-matrix", action="store_true", default=False,
                     help="run the robot cell's full action x robot x configuration matrix")
    parser.addoption("--full-demo", action="store_true", default=False,
                     help="run the demo test with the game in all three modes")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--full-matrix"):
        return
    skip = pytest.mark.skip(reason="part of the full robot matrix: pytest --full-matrix")
    for item in items:
        if "full_matrix" in item.keywords:
            item.add_marker(skip)
