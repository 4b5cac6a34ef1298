"""Every ```python block of README.md runs, in order, in one namespace (as a reader would)."""

import os
import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_blocks_run(tmp_path) -> None:
    blocks = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)
    assert len(blocks) >= 2, "README.md should show the Python quickstart and the recording API"
    namespace: dict = {}
    cwd = os.getcwd()
    # Run where a reader stands (the repository's root, whose tests/data the blocks read),
    # but write into a scratch folder: the data are linked in.
    (tmp_path / "tests").symlink_to(README.parent / "tests", target_is_directory=True)
    os.chdir(tmp_path)
    try:
        for i, code in enumerate(blocks):
            exec(compile(code, f"README.md python block {i + 1}", "exec"), namespace)
    finally:
        os.chdir(cwd)
    assert "cal" in namespace
