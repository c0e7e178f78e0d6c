"""The built documentation site: every page under ``docs/`` is reachable by its title.

Builds the site with Sphinx (the gallery's notebooks not executed: ``nb_execution_mode=off``;
the full build with them is ``sphinx-build -W`` in ``.ci/run``) and walks the navigation
(the toctrees) from ``index.html``; with ``FOVCA_DOCS_SITE`` set, the site already built there
(``.ci/run`` checks its own build so). A page Sphinx cannot reach, or one whose name Sphinx takes
for its own (``search.html``: ``docs/search.md`` was overwritten by the search page), fails.
"""

from __future__ import annotations

import html
import os
import posixpath
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SKIP = {"_build", "jupyter_execute"}
RESERVED = {"search", "genindex", "py-modindex"}  # pages Sphinx writes itself
TOCTREE_LINK = re.compile(
    r'<li class="toctree-l\d+"><a class="reference internal" href="([^"#]+)(?:#[^"]*)?">(.*?)</a>',
    re.S,
)


def _pages() -> list[Path]:
    return sorted(
        p
        for p in DOCS.rglob("*")
        if p.suffix in (".md", ".rst") and not SKIP & set(p.relative_to(DOCS).parts)
    )


def _title(page: Path) -> str:
    """The page's first heading as plain text (Markdown ``# T`` or an underlined reST title)."""
    lines = page.read_text().splitlines()
    for k, line in enumerate(lines):
        if page.suffix == ".md" and line.startswith("# "):
            return line[2:].replace("`", "").strip()
        nxt = lines[k + 1] if k + 1 < len(lines) else ""
        if page.suffix == ".rst" and line.strip() and re.fullmatch(r"[=\-~^*#]{3,}", nxt):
            return line.replace("``", "").strip()
    raise AssertionError(f"{page}: no title")


def _text(fragment: str) -> str:
    """Plain text of an HTML fragment, Sphinx's typographic quotes made plain."""
    text = html.unescape(re.sub(r"<[^>]+>", "", fragment))
    return " ".join(text.translate(str.maketrans("‘’“”", "''\"\"")).split())


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    built = os.environ.get("FOVCA_DOCS_SITE")  # .ci/run: the site it has just built
    if built:
        return Path(built).resolve()
    out = tmp_path_factory.mktemp("site")
    command = [sys.executable, "-m", "sphinx", "-q", "-b", "html", "-D", "nb_execution_mode=off",
               "-d", str(out / ".doctrees"), str(DOCS), str(out)]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return out


def _navigation(site: Path) -> dict[str, str]:
    """Every page reachable from ``index.html`` through toctree links: path -> link text."""
    reached, todo = {"index.html": "index"}, ["index.html"]
    while todo:
        page = todo.pop()
        base = posixpath.dirname(page)
        for href, text in TOCTREE_LINK.findall((site / page).read_text()):
            target = posixpath.normpath(posixpath.join(base, href))
            if target not in reached:
                reached[target] = _text(text)
                todo.append(target)
    return reached


def test_no_page_takes_a_name_sphinx_writes_itself() -> None:
    assert [p for p in _pages() if p.stem in RESERVED] == []


@pytest.mark.slow  # a Sphinx build: 15 CPU-s, 30 to 60 s on a shared machine
def test_every_page_is_reachable_in_the_navigation_by_its_title(site: Path) -> None:
    reached = _navigation(site)
    missing = []
    for page in _pages():
        built = page.relative_to(DOCS).with_suffix(".html").as_posix()
        if built == "index.html":
            continue
        if reached.get(built) != _title(page):
            missing.append((built, _title(page), reached.get(built)))
    assert missing == []


@pytest.mark.slow
def test_the_fuzzing_page_is_on_the_site_and_search_is_sphinx_s(site: Path) -> None:
    assert "fovca fuzz" in _text((site / "fuzzing.html").read_text())
    assert "searchindex.js" in (site / "search.html").read_text()
    assert "<title>The search" not in (site / "search.html").read_text()
