"""Sphinx extension of the enkode-lite book (loaded through ``sphinx: local_extensions`` in _config.yml).

It does nine small things that the configuration file alone cannot:

1. **Execution cache per mode and per package version.** jupyter-cache keys a notebook only on its code cells
   and kernelspec, not on ``ENKODE_LITE_MODE`` nor on the package code the cells call. So the cache directory
   is ``<output>/.jupyter_cache/<mode>-<hash of enkode_lite's source and of results/>``: quick-mode outputs never
   leak into the book build, and a change to the package or to the committed results re-executes the notebooks
   instead of showing stale outputs.
2. **Launch links only to a real repository.** Binder needs the public repository URL. It is taken from
   ``ENKODE_BOOK_REPOSITORY_URL`` (or ``repository: url:``); without one the Binder link is left out, instead of
   Jupyter Book's default of pointing at its own repository (or the theme crashing on an empty URL).
3. **Offline assets must be there.** A warning (an error under ``-W``) if the vendored MathJax / require.js /
   ipywidgets files are missing from ``_static/vendor``, with the command that fetches them.
4. **Each widget rendered once.** ``enkode_lite.widgets.explore`` displays its widget box and also returns it;
   as the last expression of a cell the returned box is displayed again (an ``execute_result`` with the same
   widget-view ``model_id``), so the page showed two copies of every explorer. Within one cell, repeated views
   of the same widget model are dropped.
5. **No CDN in matplotlib's animation player, and buttons that show.** ``FuncAnimation.to_jshtml`` (the static
   twin of every explorer) links Font Awesome from a CDN for its buttons. ``enkode_lite._html.offline_player``
   (the package's one rewriter, which ``enkode_lite.widgets`` already applies) drops the link and draws the
   icons as inline SVG; any player in a page that did not go through it is passed through it here.
6. **Each inline script once.** Some extensions register inline scripts (``app.add_js_file(None, body=...)``)
   more than once (sphinx-togglebutton, sphinx-thebe), and Sphinx keeps both copies: the second
   ``const THEBE_JS_URL = ...`` is a JavaScript error on every page. The page's script list is de-duplicated
   by (file, body) just before rendering.
7. **Chapter numbers once in the navigation.** Chapters are numbered by the toctree (``numbered: 1`` in
   _toc.yml), which gives per-chapter equation and figure numbers such as (5.1); their titles also carry the
   number ("# 5. Learning the features"), as the book's outline asks. The sidebar and page links would read
   "5. 5. Learning the features": the title's own "5. " is dropped from the navigation title when it equals the
   toctree's number (the page heading keeps it; its automatic number is hidden by _static/enkode-book.css).
8. **Author-year labels in the reference lists.** Citations read "[Li et al., 2024]" (``bibtex_reference_style:
   author_year``); the pybtex style ``enkode`` (``bibtex_default_style``) labels the entries of each reference
   list the same way instead of "[1]", "[2]", whose numbers would differ from page to page.
9. **{glue:text} of NumPy scalars.** With NumPy 2 a glued ``np.float64(0.84)`` has the text ``"np.float64(0.84)"``,
   which myst-nb 1.4 cannot format with ``:.3f`` (a build warning). myst-nb's ``format_plain_text`` is wrapped to
   unwrap ``np.float64(...)``, ``np.int64(...)`` and the like first, so ``glue("cs", cs.mean())`` just works.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
from pathlib import Path

from sphinx.util import logging

from enkode_lite._html import offline_player

LOGGER = logging.getLogger(__name__)

# What book/_build_book.py puts in _static/vendor (relative to the static folder).
VENDOR_FILES = (
    "vendor/mathjax/tex-chtml.js",
    "vendor/require.js",
    "vendor/html-manager/embed-amd.js",
)


def package_source_hash() -> str:
    """A short hash of what notebook outputs depend on besides their own code: the enkode_lite package source and
    data files, and the committed results the pages read (``results/``: regenerated results must not leave a
    page showing the old numbers from the cache)."""
    try:
        import enkode_lite
    except ImportError:  # pragma: no cover - the book needs the package anyway
        return "nopkg"
    return tree_hash([Path(enkode_lite.__file__).resolve().parent, Path(__file__).resolve().parents[2] / "results"])


def tree_hash(roots) -> str:
    """A short hash of the names and bytes of every file under ``roots`` (compiled Python left out)."""
    h = hashlib.sha256()
    for base in roots:
        for path in sorted(Path(base).rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                h.update(f"{Path(base).name}/{path.relative_to(base).as_posix()}".encode())
                h.update(path.read_bytes())
    return h.hexdigest()[:12]


def _set_cache_path(app, config):
    if config.nb_execution_cache_path:  # set explicitly by the user: respect it
        return
    mode = os.environ.get("ENKODE_LITE_MODE", "quick").strip().lower() or "quick"
    base = Path(app.outdir).parent / ".jupyter_cache"
    current = base / f"{mode}-{package_source_hash()}"
    config.nb_execution_cache_path = str(current)
    # caches of older package versions of this mode are never read again
    for old in base.glob(f"{mode}-*"):
        if old.is_dir() and old != current:
            shutil.rmtree(old, ignore_errors=True)
            LOGGER.info("[enkode_book] removed the stale execution cache %s", old)


def _set_launch_buttons(app, config):
    opts = config.html_theme_options
    url = os.environ.get("ENKODE_BOOK_REPOSITORY_URL", "").strip() or opts.get("repository_url", "")
    if url and "executablebooks/jupyter-book" not in url:
        opts["repository_url"] = url
        return
    opts["repository_url"] = ""
    launch = dict(opts.get("launch_buttons") or {})
    for key in ("binderhub_url", "jupyterhub_url", "colab_url", "deepnote_url", "thebe"):
        launch.pop(key, None)
    opts["launch_buttons"] = launch


def _config_inited(app, config):
    _set_cache_path(app, config)
    _set_launch_buttons(app, config)


def _check_vendor(app):
    if app.builder.format != "html":
        return
    confdir = Path(app.confdir)
    missing = []
    for rel in VENDOR_FILES:
        if not any((confdir / static / rel).is_file() for static in app.config.html_static_path):
            missing.append(rel)
    if missing:
        LOGGER.warning(
            "offline book assets missing from _static: %s; fetch them with `make book-assets` "
            "(python book/_build_book.py assets)", ", ".join(missing), type="enkode_book", subtype="vendor")


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
_VIEW = re.compile(r'<script type="application/vnd\.jupyter\.widget-view\+json">(.*?)</script>', re.S)
def _model_ids(text):
    ids = []
    for m in _VIEW.finditer(text):
        try:
            ids.append(json.loads(m.group(1))["model_id"])
        except (ValueError, KeyError, TypeError):
            pass
    return ids


def _clean_outputs(app, doctree):
    from docutils import nodes

    # 5. matplotlib's JS animation: enkode_lite._html.offline_player already dropped the CDN link and drew the
    #    icons; a player made some other way is made offline the same way here
    for raw in list(doctree.findall(nodes.raw)):
        text = raw.astext()
        if "html" in raw.get("format", "") and "anim-buttons" in text:
            new = offline_player(text)
            if new != text:
                raw.replace_self(nodes.raw(raw.rawsource, new, format=raw["format"]))
    # 4. one view per widget model and cell: drop a later output (the whole mime bundle, so that its text/plain
    #    fallback "VBox(children=...)" is not shown instead) whose widget views were all shown before
    def is_bundle(n):
        return isinstance(n, nodes.container) and n.get("nb_element") == "mime_bundle"

    for cell in doctree.findall(lambda n: isinstance(n, nodes.container) and "cell" in n.get("classes", [])):
        seen = set()
        for bundle in list(cell.findall(is_bundle)):
            ids = [i for child in bundle.children if child.get("mime_type") == WIDGET_VIEW
                   for i in _model_ids(child.astext())]
            if ids and all(i in seen for i in ids):
                bundle.parent.remove(bundle)
            seen.update(ids)


def _dedupe_scripts(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, unique = set(), []
    for js in scripts:
        filename = getattr(js, "filename", js)
        body = (getattr(js, "attributes", None) or {}).get("body")
        key = (str(filename or ""), body)  # inline scripts come with filename None or ""
        if key in seen:
            continue
        seen.add(key)
        unique.append(js)
    if len(unique) != len(scripts):
        context["script_files"] = unique


def _strip_number(node, number):
    """Drop a leading "N. " from the first text of ``node`` (a title, or a toc entry's reference)."""
    from docutils import nodes

    text = next(iter(node.findall(nodes.Text)), None)
    if text is None:
        return
    m = re.match(rf"\s*{number}\.\s+", str(text))
    if m:
        text.parent.replace(text, nodes.Text(str(text)[m.end():]))


def _strip_title_numbers(app, env):
    from docutils import nodes

    for docname, secnumbers in env.toc_secnumbers.items():
        number = secnumbers.get("")
        if not number or len(number) != 1:
            continue
        if docname in env.titles:  # prev/next links and the like
            _strip_number(env.titles[docname], number[0])
        toc = env.tocs.get(docname)  # the entry in the sidebar's toctree
        ref = next(iter(toc.findall(nodes.reference)), None) if toc is not None else None
        if ref is not None:
            _strip_number(ref, number[0])
    return []


def _register_pybtex_style():
    """The pybtex formatting style ``enkode``: pybtex's ``plain``, with labels "Koopman, 1931", "Lusch and
    Brunton, 2018", "Li et al., 2024" (a, b, ... appended when two entries of one list would share a label)."""
    from collections import Counter

    import pybtex.plugin
    from pybtex.richtext import Text
    from pybtex.style.formatting.plain import Style as PlainStyle
    from pybtex.style.labels import BaseLabelStyle

    def plain(latex):
        try:
            return Text.from_latex(latex).render_as("text")
        except Exception:  # pragma: no cover - odd LaTeX: fall back to the raw string
            return latex.replace("{", "").replace("}", "")

    class AuthorYearLabels(BaseLabelStyle):
        def format_label(self, entry):
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [plain(" ".join(p.prelast_names + p.last_names)) for p in people]
            if not names:
                who = plain(entry.fields.get("title", entry.key)).split(":")[0]
            elif len(names) == 1:
                who = names[0]
            elif len(names) == 2:
                who = f"{names[0]} and {names[1]}"
            else:
                who = f"{names[0]} et al."
            return f"{who}, {entry.fields.get('year', 'n.d.')}"

        def format_labels(self, sorted_entries):
            labels = [self.format_label(e) for e in sorted_entries]
            total, seen = Counter(labels), Counter()
            for label in labels:
                if total[label] > 1:
                    seen[label] += 1
                    label += "abcdefghijklmnopqrstuvwxyz"[seen[label] - 1]
                yield label

    class EnkodeStyle(PlainStyle):
        default_label_style = "enkode_authoryear"

    # force: a second Sphinx app in the same process re-registers the same classes
    pybtex.plugin.register_plugin("pybtex.style.labels", "enkode_authoryear", AuthorYearLabels, force=True)
    pybtex.plugin.register_plugin("pybtex.style.formatting", "enkode", EnkodeStyle, force=True)


_NUMPY_SCALAR = re.compile(r"^\s*np\.(?:float|int|uint|complex|bool|longdouble|half|single|double)\w*\((.*)\)\s*$",
                           re.S)


def _patch_glue_numpy_scalars():
    import myst_nb.core.variables as variables
    import myst_nb.ext.glue.crossref as crossref
    import myst_nb.ext.glue.roles as roles

    original = variables.format_plain_text
    if getattr(original, "_enkode_unwraps_numpy", False):
        return

    def format_plain_text(text, fmt_spec):
        m = _NUMPY_SCALAR.match(text) if isinstance(text, str) else None
        return original(m.group(1) if m else text, fmt_spec)

    format_plain_text._enkode_unwraps_numpy = True
    for module in (variables, crossref, roles):
        module.format_plain_text = format_plain_text


def setup(app):
    _register_pybtex_style()
    _patch_glue_numpy_scalars()
    app.connect("config-inited", _config_inited, priority=900)
    app.connect("builder-inited", _check_vendor)
    app.connect("doctree-read", _clean_outputs)
    # after the toctree collector assigned the section numbers (env-get-updated, priority 500)
    app.connect("env-get-updated", _strip_title_numbers, priority=900)
    app.connect("html-page-context", _dedupe_scripts, priority=900)  # after every extension added its scripts
    return {"version": "0.1", "parallel_read_safe": True, "parallel_write_safe": True}
