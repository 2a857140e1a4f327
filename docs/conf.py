"""Sphinx configuration of the slip-hopper documentation (Sphinx + MyST-Parser + Furo).

Build: ``sphinx-build -n -W --keep-going -b html docs docs/_build/html`` (what ``.ci/run`` runs). The env
page, ``env.md``, is generated from the ``SlipHopperEnv`` docstring at every build
(``docs/scripts/gen_env_page.py``, run by the ``builder-inited`` hook below).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "scripts"))

from sphinx.ext import napoleon  # noqa: E402

import slip_common  # noqa: E402

project = "slip-hopper"
author = "slip-hopper contributors"
copyright = "2026, slip-hopper contributors"  # noqa: A001
release = slip_common.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "sphinx.ext.mathjax",
    # MathJax shipped with the build (copied to _static/mathjax), so no page loads a script from the network.
    "sphinx-mathjax-offline",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "scripts", "results/data", "results/templates", "Thumbs.db", ".DS_Store"]

html_theme = "furo"
html_title = f"slip-hopper {release}"
# Only the stylesheet folder: the GIF beside it is an image of the pages, copied once by Sphinx as such.
html_static_path = ["_static/css"]
html_css_files = ["slip.css"]  # keeps tables and printed output inside the column (see the file)

# The build runs offline, without intersphinx: these third-party names, which autodoc writes itself (base
# classes, type aliases, annotations), have no inventory to link to.
nitpick_ignore = [
    ("py:class", "collections.abc.Callable"),
    ("py:class", "pydantic.functional_validators.BeforeValidator"),
    ("py:class", "pydantic.types.Strict"),
]
# NumPy's array and scalar types, from the fields' annotations (NDArray[np.float64], ...).
nitpick_ignore_regex = [("py:class", r"numpy\.\w+")]

autodoc_member_order = "bysource"
# No "Bases:" line: autodoc reads a flag given here as set whatever its value, so it is left out, not False.
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_typehints = "none"
autodoc_inherit_docstrings = False
# A class's "Attributes:" section as fields, so that autodoc's own member entries are not duplicated.
napoleon_use_ivar = True
# The env class's docstring is the env page (markdown sections and tables, not reST): the API reference
# links there instead of rendering it a second time.
_DOCSTRING_PAGES = {"slip_env.hopper.SlipHopperEnv": "the env page (docs/env.md), generated from it"}


_CODE_SPAN = re.compile(r"(``.*?``)")
_FIELD_ALIAS = re.compile(r"Alias for field number \d+")


def _markdown_tables_as_literal(lines: list[str]) -> list[str]:
    """The docstrings' Markdown tables (lines starting with ``|``) as literal blocks, and every other ``|``
    outside a code span escaped: reST reads ``|x|`` as a substitution."""
    out: list[str] = []
    in_table = False
    for line in lines:
        if line.lstrip().startswith("|"):
            if not in_table:
                out += ["::", ""]
                in_table = True
            out.append("    " + line)
            continue
        if in_table:
            out.append("")
            in_table = False
        parts = _CODE_SPAN.split(line)
        out.append("".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts))
    return out


def _napoleon_except_on_data(app, what, name, obj, options, lines):
    """Napoleon on every docstring but a constant's, a field's or a property's: those are prose, and napoleon
    would read the text before a first line's colon ("Default grid: ...") as the value's type."""
    if what not in ("data", "attribute", "property"):
        napoleon._process_docstring(app, what, name, obj, options, lines)


def _process_docstring(app, what, name, obj, options, lines):
    if name in _DOCSTRING_PAGES:
        lines[:] = [f"Documented on {_DOCSTRING_PAGES[name]}."]
        return
    lines[:] = _markdown_tables_as_literal(lines)


def _skip_member(app, what, name, obj, skip, options):
    """A NamedTuple field's own entry is skipped: its docstring is the generated "Alias for field number N", and
    the class's "Attributes:" section documents it."""
    if what == "class" and _FIELD_ALIAS.fullmatch((getattr(obj, "__doc__", None) or "").strip()):
        return True
    return None


def _generate_pages(app):
    import gen_env_page

    gen_env_page.main([])


def setup(app):
    for listener in list(app.events.listeners["autodoc-process-docstring"]):
        if listener.handler is napoleon._process_docstring:
            app.disconnect(listener.id)
            app.connect("autodoc-process-docstring", _napoleon_except_on_data, priority=listener.priority)
    app.connect("builder-inited", _generate_pages)
    app.connect("autodoc-process-docstring", _process_docstring)
    app.connect("autodoc-skip-member", _skip_member)
