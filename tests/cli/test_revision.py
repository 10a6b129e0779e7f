"""esec_drake.cli.revision: another revision of the checkout, importable beside the working
tree (esec bench --study-baseline, tests/recordings/evaluate.py --commit)."""
import os
import subprocess
import sys

import pytest

from esec_drake.cli import revision


@pytest.fixture(scope="module")
def checkout():
    root = revision.checkout()
    if subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], capture_output=True).returncode:
        pytest.skip("esec_drake is not installed from a git checkout")
    return root


def test_a_revision_is_extracted_and_imported_from_its_own_tree(checkout):
    rev = revision.short("HEAD")
    with revision.extracted(rev) as (folder, env):
        found = subprocess.run([sys.executable, "-c", "import esec_drake.cli.study as m; print(m.__file__)"],
                               env=env, cwd=folder, capture_output=True, text=True, check=True)
        path = os.path.realpath(found.stdout.strip())
        assert path.startswith(os.path.realpath(folder)) and path.endswith(os.path.join("sequences", "study.py"))
    assert not os.path.exists(folder)   # removed afterwards


def test_an_unknown_revision_is_refused_with_its_name(checkout):
    with pytest.raises(ValueError, match="no commit 'no-such-revision'"):
        revision.short("no-such-revision")
