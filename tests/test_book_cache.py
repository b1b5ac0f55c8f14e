"""The book's execution cache is keyed on what the pages' outputs depend on: the package and the committed results."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "book" / "_ext"))

from enkode_book import package_source_hash, tree_hash  # noqa: E402


def test_the_cache_key_changes_with_the_package_or_the_results(tmp_path):
    pkg, results = tmp_path / "enkode_lite", tmp_path / "results"
    (pkg / "__pycache__").mkdir(parents=True)
    (results / "paper").mkdir(parents=True)
    (pkg / "a.py").write_text("x = 1\n")
    (results / "paper" / "t00.json").write_text('{"cs": [0.5]}\n')
    key = tree_hash([pkg, results])
    (pkg / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"compiled")
    assert tree_hash([pkg, results]) == key                 # compiled files do not count
    (results / "paper" / "t00.json").write_text('{"cs": [0.6]}\n')
    assert tree_hash([pkg, results]) != key                 # a regenerated result re-executes the pages
    (results / "paper" / "t00.json").write_text('{"cs": [0.5]}\n')
    assert tree_hash([pkg, results]) == key
    (pkg / "a.py").write_text("x = 2\n")
    assert tree_hash([pkg, results]) != key                 # so does a change to the package


def test_the_real_key_covers_the_package_and_the_committed_results():
    import enkode_lite

    root = Path(__file__).resolve().parents[1]
    assert package_source_hash() == tree_hash([Path(enkode_lite.__file__).resolve().parent, root / "results"])
    assert package_source_hash() != tree_hash([Path(enkode_lite.__file__).resolve().parent])
