"""The page rules of book/contributing.md that a program can check: short visible code cells, chapter length,
a stated time to learn."""
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
CHAPTERS = sorted(BOOK.glob("[0-9][0-9]_*.ipynb"))
#: what a reader sees: the book's pages, the widget notebooks, the student editions (an assignment's master also
#: holds solutions and hidden tests, instructor material; see book/contributing.md)
READ = [*sorted(BOOK.glob("*.ipynb")), *sorted((ROOT / "notebooks" / "widgets").glob("*.ipynb")),
        *sorted((ROOT / "notebooks" / "assignments").glob("*/student/*.ipynb"))]
HIDDEN = {"hide-input", "remove-input", "hide-cell", "remove-cell"}

#: words of narrative (Markdown cells, math left out). Chapters 5 and 9 were cut to 3,500 (the deep dive on
#: weight decay moved to the appendix), chapters 4, 6 and 8 from 4,100-4,500 to about 3,500 by editing alone;
#: every chapter is held at "about 3,500" by a ceiling of 3,800.
MAX_WORDS = {"05_learning_features": 3500, "09_uncertainty": 3500, "04_fourier_edmd": 3600, "06_flows": 3600,
             "08_ensembles": 3600}
CEILING = 3800


def _cells(path):
    return json.loads(path.read_text())["cells"]


def narrative_words(path):
    text = " ".join("".join(c["source"]) for c in _cells(path) if c["cell_type"] == "markdown")
    text = re.sub(r"\$\$.*?\$\$|\$[^$\n]*\$", " ", text, flags=re.S)
    return len(re.findall(r"[A-Za-z][A-Za-z'-]*", text))


def test_there_are_fifteen_chapters():
    assert len(CHAPTERS) == 15, [p.name for p in CHAPTERS]


@pytest.mark.parametrize("path", READ, ids=lambda p: str(p.relative_to(ROOT)))
def test_visible_code_cells_are_short_unless_they_are_the_lesson(path):
    long = []
    for i, c in enumerate(_cells(path)):
        tags = set(c.get("metadata", {}).get("tags", []))
        if c["cell_type"] != "code" or tags & HIDDEN or "lesson" in tags:
            continue
        n = sum(1 for line in "".join(c["source"]).splitlines() if line.strip())
        if n > 25:
            long.append((i, n))
    assert not long, (f"{path.name}: visible code cells (index, non-blank lines) over 25 lines: {long}; move the "
                      "logic into enkode_lite, or tag the cell `lesson` if the code is what it teaches")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_length_and_time_to_learn(path):
    words = narrative_words(path)
    assert words <= MAX_WORDS.get(path.stem, CEILING), f"{path.name}: {words} words of narrative"
    text = " ".join("".join(c["source"]) for c in _cells(path) if c["cell_type"] == "markdown")
    m = re.search(r"[Tt]ime to learn\D{0,40}?(\d+)\s*min", text)
    assert m, f"{path.name}: no 'time to learn' in minutes"
    # about 200 words a minute of reading, plus the exercises: never less than the reading alone
    assert int(m.group(1)) >= words / 200, (path.name, words, m.group(1))
