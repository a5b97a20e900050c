"""The README's Python example runs as written and gives what it says."""
import contextlib
import io
import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[3] / "README.md"


def test_readme_example_runs():
    text = README.read_text()
    section = text[text.index("## Python"):]
    block = re.search(r"```python\n(.*?)```", section, re.S)
    assert block, "no python block in the README's Python section"
    out = io.StringIO()
    scope: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(block.group(1), "README.md", "exec"), scope)
    assert scope["sim"].step_count == 500
    beta = scope["result"].exponents["beta"]["value"]
    # Random deposition's growth exponent, within its error of 1/2.
    assert abs(beta - 0.5) < 0.05, beta
    assert out.getvalue().startswith("500 (8, 180, 3) ["), out.getvalue()[:80]
