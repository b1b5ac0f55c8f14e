"""Build the enkode-lite Jupyter Book, offline-ready.

    python book/_build_book.py assets                 # fetch MathJax, require.js, the ipywidgets manager
    python book/_build_book.py build --mode book      # -> _build/html            (what `make book` runs)
    python book/_build_book.py build --mode quick     # -> _build/quick/_build/html (what `make book-quick` runs)
    python book/_build_book.py check DIR              # no http(s) URL in any script/link/img of DIR/**/*.html

``assets`` downloads three npm packages with ``npm pack`` (the npm registry is the one place they come from),
unpacks them in a temporary folder and copies what the book serves into ``book/_static/vendor/`` (gitignored):

- ``mathjax@3`` ``es5/`` -> ``vendor/mathjax/`` (``_config.yml``: ``mathjax_path: vendor/mathjax/tex-chtml.js``;
  MathJax loads its fonts and extensions relative to that file),
- ``requirejs`` ``require.js`` -> ``vendor/require.js``,
- ``@jupyter-widgets/html-manager`` ``dist/embed-amd.js`` and its Font Awesome fonts -> ``vendor/html-manager/``
  (``nb_ipywidgets_js`` in ``_config.yml``; ``_static/enkode-widgets-setup.js`` tells it where the fonts are).

It is skipped when ``vendor/VERSIONS.json`` already lists the pinned versions. ``build`` runs the assets step if
needed, then ``jupyter-book build --all`` with ``-W -n --keep-going`` (any warning or notebook error fails the
build) and ``ENKODE_LITE_MODE`` set, then ``check`` on the result. Notebook outputs are cached by jupyter-cache
in ``<output>/_build/.jupyter_cache/<mode>-<package hash>/`` (see book/_ext/enkode_book.py), so a rebuild only
re-executes notebooks whose code, mode, package source or committed results changed.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

BOOK = Path(__file__).resolve().parent
ROOT = BOOK.parent
VENDOR = BOOK / "_static" / "vendor"

# Pinned npm packages: html-manager 1.0.x renders ipywidgets 8 widget state (controls 2.x, base 2.x, output 1.x).
PACKAGES = {
    "mathjax": "3.2.2",
    "requirejs": "2.3.7",
    "@jupyter-widgets/html-manager": "1.0.15",
}
FONT_SUFFIXES = (".woff2", ".woff", ".ttf", ".eot", ".svg")

OUTPUTS = {"book": ROOT, "quick": ROOT / "_build" / "quick"}  # jupyter-book --path-output


def _log(msg):
    print(f"[book] {msg}", flush=True)


def _wanted_versions():
    return {name: version for name, version in PACKAGES.items()}


def assets_ok(vendor=VENDOR):
    stamp = vendor / "VERSIONS.json"
    try:
        have = json.loads(stamp.read_text())
    except (OSError, ValueError):
        return False
    needed = [vendor / "mathjax" / "tex-chtml.js", vendor / "require.js", vendor / "html-manager" / "embed-amd.js"]
    return have.get("packages") == _wanted_versions() and all(p.is_file() for p in needed)


def _npm_pack(spec, dest):
    npm = shutil.which("npm")
    if npm is None:
        sys.exit("[book] npm is needed to fetch the book's offline JavaScript (apt-get install npm)")
    out = subprocess.run([npm, "pack", spec, "--silent", "--pack-destination", str(dest)],
                         cwd=dest, check=True, capture_output=True, text=True).stdout.strip().splitlines()
    tgz = dest / out[-1].strip()
    if not tgz.is_file():
        sys.exit(f"[book] npm pack {spec} did not produce {tgz}")
    unpack = dest / tgz.name.removesuffix(".tgz")
    with tarfile.open(tgz) as tf:
        tf.extractall(unpack, filter="data")
    return unpack / "package"


def fetch_assets(force=False, vendor=VENDOR):
    if assets_ok(vendor) and not force:
        _log(f"offline assets present in {vendor}")
        return
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="enkode-book-npm-") as tmp:
        tmp = Path(tmp)
        pkg = {name: _npm_pack(f"{name}@{version}", tmp) for name, version in PACKAGES.items()}
        staging = tmp / "vendor"
        (staging / "html-manager").mkdir(parents=True)
        shutil.copytree(pkg["mathjax"] / "es5", staging / "mathjax")
        shutil.copy2(pkg["mathjax"] / "LICENSE", staging / "mathjax" / "LICENSE")
        shutil.copy2(pkg["requirejs"] / "require.js", staging / "require.js")
        dist = pkg["@jupyter-widgets/html-manager"] / "dist"
        shutil.copy2(dist / "embed-amd.js", staging / "html-manager" / "embed-amd.js")
        for f in dist.iterdir():
            if f.suffix in FONT_SUFFIXES:
                shutil.copy2(f, staging / "html-manager" / f.name)
        for name, src in (("requirejs", pkg["requirejs"]), ("html-manager", pkg["@jupyter-widgets/html-manager"])):
            for lic in ("LICENSE", "LICENSE.txt", "LICENSE.md"):
                if (src / lic).is_file():
                    shutil.copy2(src / lic, staging / f"LICENSE.{name}")
        (staging / "VERSIONS.json").write_text(json.dumps(
            {"packages": _wanted_versions(), "source": "npm registry (npm pack)"}, indent=2) + "\n")
        if vendor.exists():
            shutil.rmtree(vendor)
        vendor.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(staging), str(vendor))
    _log(f"fetched offline assets into {vendor} in {time.time() - t0:.1f} s")


# A URL with a scheme (or protocol-relative) in an attribute that makes the browser load it at view time.
_LOADED = re.compile(
    r"<(script|link|img|iframe|source|video|audio|embed)\b[^>]*?\s(src|href|data-src)\s*=\s*[\"']((?:https?:)?//[^\"']+)",
    re.IGNORECASE)


def check_offline(html_dir):
    """List (file, tag, url) for every page resource that would be fetched from another host."""
    problems = []
    for page in sorted(Path(html_dir).rglob("*.html")):
        text = page.read_text(encoding="utf-8", errors="replace")
        for m in _LOADED.finditer(text):
            tag, url = m.group(1).lower(), m.group(3)
            full = m.group(0).lower()
            # <link rel="canonical|prev|next|search" href> are links, not loads; stylesheets/preloads/icons load.
            if tag == "link" and not re.search(r"rel=[\"'](stylesheet|preload|modulepreload|icon|shortcut icon|"
                                               r"apple-touch-icon|manifest|prefetch)", full):
                continue
            problems.append((str(page.relative_to(html_dir)), tag, url))
    return problems


def _toc_notebooks(source, toc=None):
    """The .ipynb files the table of contents lists, in order."""
    import yaml

    data = yaml.safe_load(Path(toc or source / "_toc.yml").read_text())
    files = []

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                files.append(node["file"])
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(data)
    return [source / f"{f}.ipynb" for f in files if (source / f"{f}.ipynb").is_file()]


def _execute(path, timeout):
    """Run one notebook where myst-nb would (its own folder); return (path, executed notebook or None, seconds,
    error text)."""
    import nbformat
    from jupyter_cache.executors.utils import single_nb_execution

    nb = nbformat.read(path, as_version=4)
    result = single_nb_execution(nb, cwd=str(Path(path).parent), allow_errors=False, timeout=timeout,
                                 meta_override=True)
    return str(path), (None if result.err else nb), result.time, (result.exc_string if result.err else None)


SLOW_FIRST = ("explorers.ipynb",)


def prefill_cache(mode, source, path_output, toc=None, jobs=2, timeout=600):
    """Execute the book's notebooks in parallel into the execution cache that jupyter-book will read.

    jupyter-book runs notebooks one after the other; on this 2-core machine the book's notebooks are mostly
    single-threaded Python, so two at a time halves the wall time. The cache directory and the notebook hashing
    are exactly those of the build (``book/_ext/enkode_book.py`` chooses the directory; jupyter-cache hashes the
    code cells), so the build then only reads the outputs. A notebook that fails is left for the build, which
    reports it. Cache writes happen in this process only (the cache is one SQLite file).
    """
    from concurrent.futures import ProcessPoolExecutor, as_completed

    import nbformat
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn

    sys.path.insert(0, str(source / "book" / "_ext"))
    from enkode_book import package_source_hash

    cache = get_cache(str(Path(path_output) / "_build" / ".jupyter_cache" / f"{mode}-{package_source_hash()}"))
    todo = []
    for nb_path in _toc_notebooks(source, toc):
        try:
            cache.match_cache_notebook(nbformat.read(nb_path, as_version=4))
        except KeyError:
            todo.append(nb_path)
    if not todo:
        return 0
    # longest first (the explorers page takes about four chapters' time): the pool then ends with short
    # notebooks on both cores instead of one core idle while the last long one runs
    todo.sort(key=lambda p: Path(p).name not in SLOW_FIRST)
    _log(f"executing {len(todo)} notebook(s), {jobs} at a time, into the execution cache")
    t0 = time.time()
    failed = 0
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_execute, p, timeout) for p in todo]
        for f in as_completed(futures):
            path, nb, seconds, err = f.result()
            name = Path(path).relative_to(source)
            if nb is None:
                failed += 1
                _log(f"  {name}: failed after {seconds:.0f} s (the build will report it)")
                continue
            record = cache.add_nb_to_project(path)
            cache.cache_notebook_bundle(CacheBundleIn(nb, record.uri, data={"execution_seconds": seconds}),
                                        check_validity=False, overwrite=True)
            _log(f"  {name}: {seconds:.1f} s")
    _log(f"executed in {time.time() - t0:.0f} s ({failed} failed)")
    return failed


def build(mode, toc=None, source=ROOT, out=None, builder="html", incremental=False, jobs=2):
    source = Path(source).resolve()
    vendor = source / "book" / "_static" / "vendor"
    fetch_assets(vendor=vendor)
    path_output = Path(out).resolve() if out else OUTPUTS[mode]
    env = dict(os.environ, ENKODE_LITE_MODE=mode, ENKODE_LITE_BOOK="1")   # explorers show their static twin
    os.environ.update(ENKODE_LITE_MODE=mode, ENKODE_LITE_BOOK="1")          # for the parallel pre-execution too
    if jobs > 1:
        prefill_cache(mode, source, path_output, toc=toc, jobs=jobs)
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb), "build", str(source), "--builder", builder, "-W", "-n", "--keep-going"]
    if not incremental:
        # a fresh Sphinx environment: pages are re-read (notebook outputs still come from the execution cache),
        # which avoids stale-environment failures such as sphinxcontrib-bibtex's KeyError after a .bib change
        cmd.append("--all")
    if path_output != source:
        cmd += ["--path-output", str(path_output)]
    if toc:
        cmd += ["--toc", str(Path(toc).resolve())]
    _log(f"ENKODE_LITE_MODE={mode} {' '.join(cmd)}")
    t0 = time.time()
    rc = subprocess.run(cmd, env=env, cwd=source).returncode
    html = path_output / "_build" / "html"
    if rc != 0:
        _log(f"jupyter-book build failed (exit {rc}) after {time.time() - t0:.0f} s: see the warnings above "
             f"and the execution reports in {html.parent / 'html' / 'reports'}")
        return rc
    problems = check_offline(html)
    if problems:
        for page, tag, url in problems[:50]:
            _log(f"external resource in {page}: <{tag}> {url}")
        _log(f"{len(problems)} page resources would be fetched from the internet: the book must work offline")
        return 1
    _log(f"built in {time.time() - t0:.0f} s ({mode} mode); the book is at {html / 'index.html'}")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("assets", help="fetch the offline JavaScript assets into book/_static/vendor")
    a.add_argument("--force", action="store_true")
    b = sub.add_parser("build", help="build the book")
    b.add_argument("--mode", choices=sorted(OUTPUTS), default="book")
    b.add_argument("--toc", help="another table of contents (e.g. a private one for a few chapters)")
    b.add_argument("--source", default=str(ROOT), help="book source folder (default: the repository)")
    b.add_argument("--out", help="jupyter-book --path-output (default: . for book, _build/quick for quick)")
    b.add_argument("--incremental", action="store_true",
                   help="reuse the Sphinx environment (faster; default is a fresh one, outputs stay cached)")
    b.add_argument("--jobs", type=int, default=2, help="notebooks executed at a time before the build (1: serial)")
    c = sub.add_parser("check", help="fail if built pages load anything from another host")
    c.add_argument("html_dir")
    args = p.parse_args(argv)
    if args.cmd == "assets":
        fetch_assets(force=args.force)
        return 0
    if args.cmd == "check":
        problems = check_offline(args.html_dir)
        for page, tag, url in problems:
            print(f"{page}: <{tag}> {url}")
        return 1 if problems else 0
    return build(args.mode, toc=args.toc, source=args.source, out=args.out, incremental=args.incremental,
                 jobs=args.jobs)


if __name__ == "__main__":
    sys.exit(main())
