"""`esec SUBCOMMAND`: one command dispatching to each module's main; `esec --help` lists
the subcommands without importing Drake; every subcommand's usage reads `esec NAME`."""
import os
import subprocess
import sys

import pytest

from esec_drake.cli import main as dispatcher

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_help_lists_every_subcommand_on_one_line(capsys):
    assert dispatcher.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: esec SUBCOMMAND")
    table = out[out.index("subcommands:"):].splitlines()[1:]
    listed = [line.split()[0] for line in table]
    assert listed == ["encode", "study", "figure5", "chain", "robot-action", "run", "demo",
                      "bench", "human-study"]
    assert max(map(len, out.splitlines())) <= 80


def test_help_is_fast_it_imports_no_subcommand():
    code = ("import sys; from esec_drake.cli.main import main; main(['--help']); "
            "loaded = [m for m in sys.modules if m.startswith(('pydrake', 'numpy', "
            "'esec_drake.cli.encode'))]; assert not loaded, loaded")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_version(capsys):
    from esec_drake import __version__
    assert dispatcher.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"esec {__version__}"


@pytest.mark.parametrize("argv", [["encdoe"], []])
def test_unknown_or_no_subcommand_is_exit_2(capsys, argv):
    assert dispatcher.main(argv) == 2
    err = capsys.readouterr().err
    if argv:
        assert len(err.strip().splitlines()) == 1 and "encdoe" in err and "robot-action" in err
    else:
        assert "usage: esec" in err


@pytest.mark.parametrize("name", list(dispatcher.SUBCOMMANDS))
def test_subcommand_usage_names_esec(capsys, name):
    with pytest.raises(SystemExit) as exit_info:
        dispatcher.main([name, "--help"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: esec {name} ")
    assert dispatcher._via is None   # reset after the subcommand


def test_module_run_directly_keeps_its_own_usage(capsys):
    from esec_drake.cli import chain
    with pytest.raises(SystemExit):
        chain.main(["--help"])
    assert capsys.readouterr().out.startswith("usage: python -m sequences.chain ")


def test_subcommand_exit_status_passes_through(capsys, tmp_path):
    # encode's bad input is exit status 2 with one line, through esec as well
    assert dispatcher.main(["encode", str(tmp_path / "missing.json")]) == 2
    assert "missing.json" in capsys.readouterr().err


def test_python_dash_m_sequences_in_the_checkout():
    proc = subprocess.run([sys.executable, "-m", "sequences", "--help"], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: python -m sequences SUBCOMMAND")


def test_console_script_is_installed():
    script = os.path.join(os.path.dirname(sys.executable), "esec")
    if not os.path.exists(script):
        pytest.skip("no esec script beside this interpreter (pip install -e . makes it)")
    proc = subprocess.run([script, "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.startswith("esec ")
