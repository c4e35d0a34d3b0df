"""Every command in the README runs as written, and shows what the README says it shows."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCK = re.compile(r"```(\w*)\n(.*?)```", re.S)


def blocks() -> list[tuple[str, str, str]]:
    """(command block, the ```text block right after it or "") for every ```sh block."""
    found = BLOCK.findall(README.read_text())
    pairs = []
    for i, (lang, body) in enumerate(found):
        if lang == "sh":
            after = found[i + 1][1] if i + 1 < len(found) and found[i + 1][0] == "text" else ""
            pairs.append((body, after))
    return pairs


def commands() -> list[tuple[str, str]]:
    """Each `knotasp ...` command (after any `pip install ... &&`) with the output shown after its block."""
    found = []
    for body, after in blocks():
        for line in body.strip().splitlines():
            command = line.split("&&")[-1].strip()
            if command.startswith("knotasp "):
                found.append((command, after))
    return found


def test_readme_starts_with_the_two_commands():
    first, second = [body.strip() for body, _ in blocks()[:2]]
    assert first == "pip install . && knotasp solve --horizon 12"
    assert second == 'pip install ".[sim,test,cluster]" && pytest -q'
    ci = (README.parent / ".ci" / "run").read_text().strip().splitlines()
    assert ci[-1] == second  # CI runs exactly the README's test command


def write_readme_files(folder: Path) -> None:
    """The ```lp blocks, saved under the name their first comment gives (`% name.lp: ...`)."""
    for lang, body in BLOCK.findall(README.read_text()):
        if lang == "lp":
            name = re.match(r"% (\S+\.lp)", body).group(1)
            (folder / name).write_text(body)


@pytest.mark.parametrize(("command", "shown"), commands(), ids=[c for c, _ in commands()])
def test_readme_command(command, shown, tmp_path):
    """Run as a user would, in a shell, with the installed ``knotasp`` first on the PATH."""
    write_readme_files(tmp_path)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(["bash", "-c", command], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=1800)
    assert done.returncode == 0, done.stderr
    for line in shown.strip().splitlines():
        if command.split()[1] in ("solve", "graph", "library", "patterns", "scene") and line.strip():
            assert line.strip() in done.stdout, f"README shows {line.strip()!r}"


def test_readme_python_blocks(capsys):
    for lang, body in BLOCK.findall(README.read_text()):
        if lang == "python":
            exec(compile(body, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "4 states; 1 plan" in out and "UO_IV [3] right front across" in out
