"""Another revision of this checkout, importable beside the working tree: for measuring
old code against new in one run (``esec bench --study-baseline``, the held-out
recordings' ``evaluate.py --commit``).

``extracted(rev)`` writes ``git archive rev`` to a temporary folder (the checkout is not
touched) and lays it out as the package is installed (``[tool.setuptools.package-dir]``
of that revision's pyproject.toml: ``systems/`` is ``esec_drake``, ``sequences/``
``esec_drake.cli``, ...), so that a process started with the yielded environment imports
that revision's ``esec_drake``.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import tempfile
import tomllib
from collections.abc import Iterator

import esec_drake


def checkout() -> str:
    """The git checkout the running esec_drake comes from (an editable install)."""
    return os.path.dirname(os.path.realpath(os.path.dirname(esec_drake.__file__)))


def short(rev: str) -> str:
    """``rev`` as a short commit id; ValueError if the checkout has no such revision."""
    found = subprocess.run(["git", "-C", checkout(), "rev-parse", "--short", "--verify", "--quiet",
                            f"{rev}^{{commit}}"], capture_output=True, text=True)
    if found.returncode:
        raise ValueError(f"no commit {rev!r} in {checkout()}")
    return found.stdout.strip()


@contextlib.contextmanager
def extracted(rev: str) -> Iterator[tuple[str, dict]]:
    """(folder, environment): ``rev`` extracted under ``folder``/tree, and ``os.environ``
    with a PYTHONPATH under which ``import esec_drake`` is that revision's. The folder
    is removed afterwards. ValueError if ``rev`` predates the package layout."""
    tmp = tempfile.mkdtemp(prefix="esec_at_")
    try:
        tree = os.path.join(tmp, "tree")
        os.makedirs(tree)
        archive = subprocess.run(["git", "-C", checkout(), "archive", rev], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tree], input=archive, check=True)
        try:
            with open(os.path.join(tree, "pyproject.toml"), "rb") as f:
                folders = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            raise ValueError(f"{rev} is not laid out as the package esec_drake (no "
                             "[tool.setuptools.package-dir] in its pyproject.toml)") from None
        root = folders.pop("esec_drake")
        for package, folder in folders.items():
            os.symlink(os.path.join(tree, folder),
                       os.path.join(tree, root, package.removeprefix("esec_drake.")))
        os.makedirs(os.path.join(tmp, "path"))
        os.symlink(os.path.join(tree, root), os.path.join(tmp, "path", "esec_drake"))
        yield tmp, dict(os.environ, PYTHONPATH=os.path.join(tmp, "path"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
