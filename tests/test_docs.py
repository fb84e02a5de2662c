"""The README and the docs site stay true: the README's length, the strict site build (links,
anchors, and every equation number linked to the references), every Python block runs,
every command parses with the real parser under its exact flag names, and the generated
pages match their sources."""

from __future__ import annotations

import html
import importlib.util
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
README_MAX_LINES = 200
#: every Markdown file a reader meets: the README, the standard files, the docs pages
#: (the generated ones and the dated reports included)
PAGES = sorted([README, ROOT / "CONTRIBUTING.md", ROOT / "CHANGELOG.md",
                *(p for p in (ROOT / "docs").rglob("*.md") if "_overview" not in p.parts)])
#: a Python block right after this comment is not run; the comment gives the reason
SKIP = re.compile(r"<!--\s*docs-test:\s*skip\s+(.+?)\s*-->")
PY_TIMEOUT = 300  # s, one block (the README's training example trains PPO for 8192 steps)


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _blocks(path: Path, language: str) -> list[tuple[int, str, str | None]]:
    """``(line, code, skip reason)`` of each fenced block of ``path`` in ``language``
    (``""``: a fence with no language)."""
    lines = path.read_text().split("\n")
    out, i = [], 0
    while i < len(lines):
        fence = re.match(r"^(\s*)```(\w*)\s*$", lines[i])
        if not fence:
            i += 1
            continue
        start, body, i = i + 1, [], i + 1
        while i < len(lines) and not lines[i].strip().startswith("```"):
            body.append(lines[i][len(fence.group(1)):])
            i += 1
        i += 1
        if fence.group(2) == language:
            before = next((lines[j] for j in range(start - 2, -1, -1) if lines[j].strip()),
                          "")
            skip = SKIP.search(before)
            out.append((start, "\n".join(body), skip.group(1) if skip else None))
    return out


def test_readme_is_a_short_front_door():
    n = len(README.read_text().splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines, at most {README_MAX_LINES}"


def test_readme_links_are_absolute_and_name_files_that_exist():
    """The README is the package's long description, which PyPI renders away from the
    repository: every link and image is absolute, and each one into this repository names
    a file it has."""
    repo = "https://github.com/hopper-envs/hopper_envs/blob/main/"
    raw = "https://raw.githubusercontent.com/hopper-envs/hopper_envs/main/"
    text = README.read_text()
    targets = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'src="([^"]+)"', text)
    assert targets
    for target in targets:
        assert target.startswith("https://"), f"README.md: relative link {target!r}"
        for prefix in (repo, raw):
            if target.startswith(prefix):
                path = target[len(prefix):].split("#")[0]
                assert (ROOT / path).exists(), f"README.md: {target} names no file here"


def test_readme_keeps_the_lines_ci_runs():
    """``.ci/run`` reads the Quick start's second bash line and the rllib pytest line."""
    text = README.read_text()
    quick = text[text.index("## Quick start"):].split("```bash\n", 1)[1].split("```")[0]
    assert quick.splitlines()[1] == ('python -m pip install -c constraints.txt -e ".[all]" '
                                     "&& python -m pytest -n 2")
    ray = text[text.index("## Training on a Ray cluster"):].split("\n## ")[0]
    assert "tests/test_rllib.py" in ray and "```bash" in ray


# -- the site ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def site(tmp_path_factory):
    if importlib.util.find_spec("mkdocs") is None or \
            importlib.util.find_spec("mkdocstrings") is None:
        pytest.skip("mkdocs is not installed (the docs extra): the site build is not tested")
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]),
        "NO_MKDOCS_2_WARNING": "1"}
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                          str(out)], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return out


def test_the_site_builds_strictly(site):
    """Warnings are errors: a broken link or anchor, a page outside the nav, a docstring
    mkdocstrings cannot render (``strict: true`` and the ``validation`` block of
    mkdocs.yml)."""
    assert (site / "index.html").is_file()
    for page in ("envs/VerticalHop-v0", "results", "reproduce", "benchmark", "references",
                 "api/train", "reports/2026-12-21-benchmark-log"):
        assert (site / page / "index.html").is_file(), page


def _text_outside(page: str, tags: tuple[str, ...]) -> str:
    """The page's text with the elements ``tags`` (and all tags) removed."""
    for tag in tags:
        page = re.sub(rf"<{tag}\b.*?</{tag}>", " ", page, flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def test_every_equation_number_links_to_the_references(site):
    """"eq. (N)" and "sec. N" are the hopping document's numbers: each is a link to its
    entry on the references page (``docs/hooks.py``), outside code and headings."""
    number = re.compile(r"\b(?:eqs?\.\s*\(\d+\)|eqs?\.\s*\d+|secs?\.\s*\d+)")
    unlinked = {}
    for page in site.rglob("*.html"):
        if page.parent.name == "references" or page.parent == site / "search":
            continue
        text = page.read_text()
        body = text[text.find('<article'):text.find('</article>')]
        for link in re.findall(r'<a class="ref-eq" href="([^"]+)"', body):
            assert link.endswith("references/#hopping-document"), (page, link)
        bare = number.findall(_text_outside(body, ("a", "code", "pre", "h1", "h2", "h3",
                                                    "h4", "h5", "h6")))
        if bare:
            unlinked[str(page.relative_to(site))] = bare[:5]
    assert not unlinked, unlinked


def test_the_word_seed_means_a_random_seed():
    """The source documents are never "seeds" in the pages a reader meets (the dated
    reports included)."""
    pattern = re.compile(r"\b(?:HZD seed|second seed|the seed's (?:D|rigid|epsilon|equations)|"
                         r"seed document)", re.I)
    found = {_rel(p): pattern.findall(p.read_text()) for p in PAGES}
    assert not {k: v for k, v in found.items() if v}


# -- code blocks ---------------------------------------------------------------------------

PY_BLOCKS = [(path, line, code, skip) for path in PAGES
             for line, code, skip in _blocks(path, "python")]


@pytest.mark.parametrize("path, line, code, skip", PY_BLOCKS,
                         ids=[f"{_rel(p)}:{n}" for p, n, _, _ in PY_BLOCKS])
def test_python_block_runs(path, line, code, skip, tmp_path):
    if skip:
        pytest.skip(f"marked in {_rel(path)}: {skip}")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]),
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "OMP_NUM_THREADS": "1"}
    run = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=PY_TIMEOUT)
    assert run.returncode == 0, f"{_rel(path)}:{line}\n{run.stderr[-3000:]}"


def test_every_skipped_block_says_why():
    for path, line, _, skip in PY_BLOCKS:
        assert skip is None or len(skip.split()) >= 3, f"{_rel(path)}:{line}: {skip!r}"


# -- commands ------------------------------------------------------------------------------

#: ``python -m train|eval|hopper_envs.train|hopper_envs.eval ...`` or ``hopper-envs ...``
COMMAND = re.compile(r"(?:python -m (?:hopper_envs\.)?(?:train|eval)|hopper-envs)\b(?![.\w])")
#: a placeholder for a value in the text (a training seed ``S``, ``N`` episodes)
PLACEHOLDERS = {"S": "0", "N": "1", "K": "2", "W": "0.5", "P": "50"}


def _shell_lines(code: str) -> list[str]:
    """A bash block's commands: continuation lines joined, comments dropped, ``&&`` split."""
    joined = re.sub(r"\\\n\s*", " ", code)
    out = []
    for line in joined.split("\n"):
        line = re.sub(r"(^|\s)#.*$", "", line).strip()
        out += [part.strip() for part in line.split("&&") if part.strip()]
    return out


def _inline_spans(text: str) -> list[str]:
    """Inline code spans outside fenced blocks (a span may wrap over a line break)."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    return [re.sub(r"\s+", " ", s) for s in re.findall(r"(?<!`)`([^`]+)`(?!`)", text)]


def _commands(path: Path) -> list[tuple[str, bool]]:
    """``(command, inline)``: the commands of the bash blocks, then the inline spans."""
    text = path.read_text()
    found = []
    for lang in ("bash", ""):
        for _, code, _ in _blocks(path, lang):
            found += [(c, False) for c in _shell_lines(code) if COMMAND.match(c)]
    for span in _inline_spans(text):
        m = COMMAND.search(span)
        if m and m.start() == 0:
            found.append((span, True))
    return found


def _argv(command: str) -> list[str] | None:
    """The ``parse_command`` argv of a command line (``["train", ...]``), or None for one
    that elides arguments (``...``) or ends mid-command in the prose."""
    if "..." in command or "|" in command.replace("ppo|sac", "").replace(
            "bench|select|curves", ""):
        return None
    words = shlex.split(command)
    words = words[2:] if words[0] == "python" else words[1:]
    if words and words[0].startswith("hopper_envs."):
        words[0] = words[0].split(".", 1)[1]
    words = [PLACEHOLDERS.get(w, w) for w in words]
    if words == ["train"]:  # the tool named in the prose, not a command line
        return None
    return words if words and words[0] in ("train", "eval") else None


COMMANDS = sorted({(path, command, inline) for path in PAGES
                   for command, inline in _commands(path)},
                  key=lambda pci: (str(pci[0]), pci[1]))
#: the errors of a command named in the prose with one flag or none (``python -m train
#: --vec native``): its flags are still checked, not the arguments it leaves out
FRAGMENT = re.compile(r"the following arguments are required|expected one argument$")


def _parse_command():
    from hopper_envs.cli import parse_command

    return parse_command


_OPTIONS: dict[tuple[str, ...], set[str]] = {}


def _option_strings(parse, head: tuple[str, ...]) -> set[str]:
    """The exact ``--flag`` names the parser of ``head`` (``("eval", "bench")``) takes, read
    from its ``--help``."""
    if head not in _OPTIONS:
        import contextlib
        import io

        out = io.StringIO()
        with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
            parse([*head, "--help"])
        _OPTIONS[head] = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", out.getvalue()))
    return _OPTIONS[head]


def test_the_pages_hold_commands_to_check():
    assert len(COMMANDS) > 50
    assert any(_argv(c) and _argv(c)[:2] == ["eval", "select"] for _, c, _ in COMMANDS)


@pytest.mark.parametrize("path, command, inline", COMMANDS,
                         ids=[f"{_rel(p)}:{c[:60]}" for p, c, _ in COMMANDS])
def test_command_parses_with_exact_flags(path, command, inline):
    """A command line parses as the real parser parses it; one the prose names by a flag
    or two (inline, short of its required arguments) has its flags checked alone."""
    import contextlib
    import io

    argv = _argv(command)
    if argv is None:
        pytest.skip("names the tool, elides its arguments ('...') or lists alternatives")
    parse = _parse_command()
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            parse(argv)
    except SystemExit as exit_:
        message = err.getvalue().strip().splitlines()[-1:] or [""]
        if not (inline and FRAGMENT.search(message[0])):
            pytest.fail(f"{_rel(path)}: `{command}` does not parse (exit {exit_.code}): "
                        f"{message[0]}")
    from hopper_envs.cli import PARSERS

    head = tuple(argv[:2]) if tuple(argv[:2]) in PARSERS else (argv[0],)
    known = _option_strings(parse, head)
    flags = {w.split("=")[0] for w in argv if w.startswith("--")}
    assert flags <= known, (f"{_rel(path)}: `{command}`: not exact option strings "
                            f"(argparse takes prefixes): {sorted(flags - known)}")


def test_module_commands_name_modules_that_exist():
    """``python -m hopper_envs.baselines.tail3d_split`` and the like."""
    missing = set()
    for path in PAGES:
        for module in re.findall(r"python -m (hopper_envs\.[\w.]+)", path.read_text()):
            if module not in ("hopper_envs.train", "hopper_envs.eval") and \
                    importlib.util.find_spec(module) is None:
                missing.add((_rel(path), module))
    assert not missing, missing


# -- generated pages -----------------------------------------------------------------------

def test_generated_pages_are_fresh():
    """The env pages (docstrings and task rows), the reproduce page (each shipped policy's
    command.txt and shipped.json) and the benchmark tables (docs/data/bench.json) are what
    ``python docs/gen_pages.py`` writes from their sources today."""
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import gen_pages
    finally:
        sys.path.remove(str(ROOT / "docs"))
    stale = [_rel(path) for path, text in gen_pages.pages().items()
             if not path.is_file() or path.read_text() != text]
    assert not stale, f"run python docs/gen_pages.py: {stale}"


def _results_table() -> str:
    from hopper_envs.eval.results import RESULTS_PAGE, TABLE_BEGIN, TABLE_END

    text = RESULTS_PAGE.read_text()
    return text[text.index(TABLE_BEGIN):text.index(TABLE_END)]


def _numbers(text: str) -> set[str]:
    text = re.sub(r"`[^`]*`", "", text)
    return set(re.findall(r"(?<![\w.])\d+\.\d+(?![\w.])", text))


def test_the_quoted_results_are_the_tables():
    """Every decimal figure of the README's results lines and of the results page's
    paragraphs is one the generated table prints."""
    table = _numbers(_results_table())
    readme = README.read_text()
    quoted = {"README.md": _numbers(readme[readme.index("## Results"):].split("\n## ")[0]),
              "docs/results.md": _numbers((ROOT / "docs" / "results.md").read_text()
                                          .split("## Per task", 1)[1])}
    assert all(quoted.values())
    for where, numbers in quoted.items():
        assert numbers <= table, (where, sorted(numbers - table))


def _resolve(name: str) -> bool:
    """Whether ``a.b.c`` is a module, or an attribute of the longest module prefix."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        module = ".".join(parts[:i])
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if found:
            obj = importlib.import_module(module)
            for attr in parts[i:]:
                if not hasattr(obj, attr):
                    return False
                obj = getattr(obj, attr)
            return True
    return False


def test_the_code_names_in_the_current_pages_exist():
    """Every ``hopper_envs.x.y`` a current page names (not a dated report, whose names
    are those of its date) is a module or an attribute of one, so that a rename shows."""
    current = [p for p in PAGES if "reports" not in p.parts]
    missing = set()
    for path in current:
        for span in _inline_spans(path.read_text()):
            for name in re.findall(r"\bhopper_envs(?:\.[A-Za-z_]\w*)+", span):
                if not _resolve(name.rstrip(".")):
                    missing.add((_rel(path), name))
    assert not missing, sorted(missing)


def test_the_files_the_current_pages_name_exist():
    """Every repository path a current page gives (``hopper_envs/envs/vector.py``,
    ``tests/test_vector.py``) is there; one with a placeholder (``<Env>``) is skipped."""
    current = [p for p in PAGES if "reports" not in p.parts]
    missing = set()
    for path in current:
        for span in _inline_spans(path.read_text()):
            for name in re.findall(r"(?<![\w/.])((?:hopper_envs|tests|assets|docs|baselines|"
                                   r"train|eval)/[\w./<>-]*[\w>])", span):
                env_id = re.fullmatch(r"hopper_envs/\w+-v\d+", name)
                if "<" not in name and not env_id and not (ROOT / name).exists():
                    missing.add((_rel(path), name))
    assert not missing, sorted(missing)
