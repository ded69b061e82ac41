"""Sphinx configuration: the user guide (Markdown) and the API reference (docstrings).

Build with ``sphinx-build -W --keep-going -b html docs docs/_build/html``. Nothing is
downloaded at build time: no intersphinx inventories, a built-in theme.
"""

import sys

import sphinx.ext.autosummary

import escs

project = "escs"
author = "escs developers"
copyright = "escs developers, MIT licence"
release = escs.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
highlight_language = "text"  # a bare code fence is a synopsis or output, not Python
exclude_patterns = ["_build"]
templates_path = ["_templates"]

# The API reference: one page per top-level name, generated from the docstrings.
autosummary_generate = True
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autodoc_member_order = "bysource"
# A summary line ends at its first full stop, except after these: "Eq. (22)" is one sentence.
sphinx.ext.autosummary.WELL_KNOWN_ABBREVIATIONS += ("Eq.", "Eqs.")

# numpydoc: the docstrings' own sections; no member tables (autosummary lists them).
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_show_inherited_class_members = False
numpydoc_xref_param_type = False

# MyST: GitHub-style heading anchors, so that ``errata.md#fact-5`` works here as on GitHub.
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

html_theme = "alabaster"
html_title = f"escs {release}"
html_theme_options = {
    "description": "The Ethical Steering Control System of Pickering & Burnham, reproduced",
    "fixed_sidebar": False,
    "page_width": "1180px",  # the CLI's tables are wide
}


# The reference documents the top-level names, wherever they are implemented. Two things
# a docstring finds in its own module are looked up there:


def _defining_modules(name, obj):
    """The ``escs`` submodules that bind ``name`` to ``obj``, innermost first."""
    found = [
        module
        for module_name, module in sorted(sys.modules.items())
        if module_name.startswith("escs.") and getattr(module, name, None) is obj
    ]
    return sorted(found, key=lambda module: -module.__name__.count("."))


def _attribute_docstring(app, what, name, obj, options, lines):
    """A constant's docstring: the string literal after its assignment, in its module.

    Not the docstring of its type (``PAPER`` would read as ``ModelParameters``); a
    constant without a docstring shows its value.
    """
    from sphinx.pycode import ModuleAnalyzer, PycodeError

    if what != "data":
        return
    short = name.rpartition(".")[2]
    for module in _defining_modules(short, obj):
        try:
            docs = ModuleAnalyzer.for_module(module.__name__).find_attr_docs()
        except PycodeError:
            continue
        if ("", short) in docs:
            lines[:] = list(docs[("", short)])
            return
    value = repr(obj)  # no docstring of its own: its value, if that is short
    lines[:] = [f"``{value}``", ""] if len(value) < 80 else []


def _module_references(app, what, name, obj, options, lines):
    """Cite the paper: ``[1]_`` in a docstring refers to its module's References."""
    from numpydoc.docscrape import NumpyDocString

    text = "\n".join(lines)
    if "]_" not in text or "References" in text:
        return
    module = sys.modules.get(getattr(obj, "__module__", "") or "")
    if module is None or not module.__doc__:
        return
    references = NumpyDocString(module.__doc__)["References"]
    if references:
        lines.extend(["", "References", "----------", *references])


def _every_public_name_listed(app):
    """Warn (an error under ``-W``) about a name of ``escs.__all__`` that api.rst omits."""
    import re
    from pathlib import Path

    from sphinx.util import logging

    text = (Path(app.srcdir) / "api.rst").read_text(encoding="utf-8")
    listed = set(re.findall(r"^ {3}(\w+)$", text, flags=re.M))
    for name in sorted(set(escs.__all__) - listed):
        logging.getLogger(__name__).warning(
            "escs.%s is public (escs.__all__) but not in docs/api.rst", name
        )


def setup(app):
    """Register the look-ups before numpydoc reads the docstrings, and the check."""
    app.connect("autodoc-process-docstring", _attribute_docstring, priority=100)
    app.connect("autodoc-process-docstring", _module_references, priority=100)
    app.connect("builder-inited", _every_public_name_listed)
