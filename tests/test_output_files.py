"""esec_drake.output_files, the one writer of output files: whole files or none, a
symlink at the path replaced (its target untouched), a directory at the path refused."""
import json
import os

import pytest

from esec_drake.output_files import (
    OutputError,
    atomic_path,
    check_output_path,
    save_figure,
    write_json,
    write_text,
)


def leftovers(folder):
    """Temporary files a writer left behind (they start with a dot)."""
    return [n for n in os.listdir(folder) if n.startswith(".")]


def test_json_has_a_final_newline_and_refuses_nan(tmp_path):
    path = tmp_path / "a" / "b" / "out.json"        # folders are made
    write_json(str(path), {"x": [1, 2.5]})
    assert json.loads(path.read_text()) == {"x": [1, 2.5]} and path.read_text().endswith("\n")
    with pytest.raises(ValueError):
        write_json(str(path), {"x": float("nan")})
    assert json.loads(path.read_text()) == {"x": [1, 2.5]}   # the old file stays
    assert leftovers(path.parent) == []


def test_text_replaces_the_file_whole(tmp_path):
    path = tmp_path / "t.html"
    write_text(str(path), "old")
    write_text(str(path), "new")
    assert path.read_text() == "new" and leftovers(tmp_path) == []


def test_figure_in_the_format_of_its_extension(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    save_figure(fig, str(tmp_path / "f.png"), dpi=50)
    save_figure(fig, str(tmp_path / "f.svg"))
    plt.close(fig)
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("writer", ["json", "text", "figure", "atomic_path"])
def test_a_symlink_is_replaced_and_its_target_untouched(tmp_path, writer):
    target = tmp_path / "target.txt"
    target.write_text("precious")
    link = tmp_path / "out.png"
    link.symlink_to(target)
    if writer == "json":
        write_json(str(link), {"a": 1})
    elif writer == "text":
        write_text(str(link), "text")
    elif writer == "figure":
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig = plt.figure()
        save_figure(fig, str(link), dpi=20)
        plt.close(fig)
    else:
        with atomic_path(str(link), suffix=".png") as tmp:
            with open(tmp, "w") as f:
                f.write("through a temporary path")
    assert not link.is_symlink() and link.is_file()
    assert target.read_text() == "precious"


def test_a_directory_at_the_path_is_an_error_before_anything_is_written(tmp_path):
    folder = tmp_path / "out.json"
    folder.mkdir()
    with pytest.raises(OutputError, match="is a directory"):
        write_json(str(folder), {"a": 1})
    with pytest.raises(OutputError, match="is a directory"):
        check_output_path(str(folder))
    assert list(folder.iterdir()) == [] and leftovers(tmp_path) == []


def test_a_file_where_a_folder_should_be_is_an_error(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="not a directory"):
        write_text(str(tmp_path / "file" / "out.txt"), "y")


def test_an_exception_while_writing_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "out.svg"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(str(path), suffix=".svg") as tmp:
            with open(tmp, "w") as f:
                f.write("half")
            raise RuntimeError("interrupted")
    assert path.read_text() == "old" and leftovers(tmp_path) == []


def test_the_file_gets_the_usual_permissions(tmp_path):
    path = tmp_path / "out.txt"
    write_text(str(path), "x")
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(path).st_mode & 0o777 == 0o666 & ~umask
