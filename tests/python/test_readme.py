"""Every ```python block of README.md runs on its own (its own imports and data, a fresh
namespace), from where a reader stands, and writes nothing there: files go to scratch
folders the blocks make themselves."""

import os
import pathlib
import re
import tempfile

import pytest

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)


def test_readme_has_its_python_blocks() -> None:
    assert len(BLOCKS) >= 4, "README.md should show the quickstart, recordings, gyro, exports"


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs_on_its_own(index: int, tmp_path, monkeypatch) -> None:
    # Run where a reader stands (the repository's root, whose tests/data the blocks read),
    # in a scratch copy of it: the data are linked in, anything else written would show. The
    # blocks' own temporary folders go to this test's scratch space.
    root = tmp_path / "root"
    root.mkdir()
    (root / "tests").symlink_to(README.parent / "tests", target_is_directory=True)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    cwd = os.getcwd()
    os.chdir(root)
    try:
        exec(compile(BLOCKS[index], f"README.md python block {index + 1}", "exec"), {})
    finally:
        os.chdir(cwd)
    assert sorted(p.name for p in root.iterdir()) == ["tests"], (
        f"README block {index + 1} left files where it ran"
    )
