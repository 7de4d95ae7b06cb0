"""A griffe extension for the API reference: reST bits of numpydoc docstrings to Markdown.

icropt's docstrings follow numpydoc, whose cross-references (``:func:`~icropt.x```)
and citations (``.. [1] Author, "Title", year.``) are reStructuredText, which
mkdocstrings would show verbatim. Before the docstrings are parsed this
extension rewrites

* a role ``:func:`path``` (also ``:class:``, ``:data:``, ``:meth:``, ...) into an
  *optional* autorefs cross-reference: a link when ``path`` is documented on
  some page, plain code otherwise (never a warning); ``~`` keeps the last
  component as the title, and a bare name is looked up in the docstring's
  module;
* a citation ``.. [1] text`` into a list item ``[1] text``;
* a paragraph ending in reST's literal-block marker ``::`` into one ending in
  ``:`` (the indented block after it is a code block in Markdown too).

mkdocs.yml loads it with ``extensions: [docs/griffe_rst.py]``; the docstrings
themselves stay numpydoc, readable by ``help()`` and by Sphinx alike.
"""

from __future__ import annotations

import html
import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|data|attr|mod|exc|obj|const|term):`(~?)([^`<]+)`")
CITATION = re.compile(r"^(?P<indent>[ \t]*)\.\. \[(?P<label>[^\]]+)\][ \t]*", re.MULTILINE)
LITERAL = re.compile(r"(?<=\S)::[ \t]*$(?=\n[ \t]*\n)", re.MULTILINE)


def _module_path(obj: griffe.Object) -> str:
    mod = obj if obj.is_module else obj.module
    return mod.path


def rewrite(text: str, module: str) -> str:
    """``text`` with its reST roles and citations turned into Markdown."""

    def role(m: re.Match) -> str:
        short, target = m.group(1) == "~", m.group(2).strip().removesuffix("()")
        title = target.rsplit(".", 1)[-1] if short else target
        ident = target if "." in target else f"{module}.{target}"
        return (
            f'<autoref identifier="{html.escape(ident)}" optional>'
            f"<code>{html.escape(title)}</code></autoref>"
        )

    text = ROLE.sub(role, text)
    text = LITERAL.sub(":", text)
    return CITATION.sub(lambda m: f"{m.group('indent')}- [{m.group('label')}] ", text)


class RestToMarkdown(griffe.Extension):
    """Rewrite every docstring once the object tree is complete."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.is_alias or obj.docstring is None:
            return
        obj.docstring.value = rewrite(obj.docstring.value, _module_path(obj))
