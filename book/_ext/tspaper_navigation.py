"""The reading path: out of the API reference, a link to the next chapter, in order.

- **No "Next" into the API.** Sphinx links each page to the next one in the
  table of contents, so the last page's "Next" would open the API
  reference and its ~200 generated pages, and the API's "Previous" would
  lead back. The API is the last part of ``_toc.yml``; the two links that
  cross between the chapters and the API are cut (``html-page-context``).
  The sidebar still lists the API part.
- **A link to the next chapter** closes every page of the reading path
  (a paragraph of class ``tspaper-next``), so a reader at the end of a
  chapter's argument goes on without the footer.
- **The status page in reading order.** myst-nb's ``{nb-exec-table}`` lists
  the chapters alphabetically and marks them with emoji (empty boxes
  without an emoji font); the rows are put in the order of the table of
  contents and the marks written as text ("ok", "failed").

The API pages are ``api`` and everything under ``_autosummary/``.
"""

import posixpath

from docutils import nodes
from sphinx import addnodes
from sphinx.transforms.post_transforms import SphinxPostTransform

API_ROOT = "api"
API_PREFIX = "_autosummary/"


def is_api_page(docname: str) -> bool:
    """Whether ``docname`` belongs to the API reference.

    Examples
    --------
    >>> is_api_page("api"), is_api_page("_autosummary/tspaper.ts"), is_api_page("intro")
    (True, True, False)
    """
    return docname == API_ROOT or docname.startswith(API_PREFIX)


def _cut_links(app, pagename, templatename, context, doctree):
    here = is_api_page(pagename)
    for key in ("prev", "next"):
        link = context.get(key)
        if not link:
            continue
        if is_api_page(link_target(pagename, link["link"])) != here:
            context[key] = None


def link_target(pagename: str, href: str, suffix: str = ".html") -> str:
    """Return the docname a relative ``href`` of page ``pagename`` points at.

    Examples
    --------
    >>> link_target("_autosummary/tspaper.ts", "../status.html")
    'status'
    >>> link_target("status", "api.html#x")
    'api'
    """
    base = posixpath.dirname(pagename)
    path = posixpath.normpath(posixpath.join(base, href.split("#")[0]))
    return path[: -len(suffix)] if path.endswith(suffix) else path


def reading_order(env) -> list[str]:
    """Return the docnames from the root page on, following each page's "next"."""
    relations = env.collect_relations()
    order, doc = [], env.config.root_doc
    while doc is not None and doc not in order:
        order.append(doc)
        doc = relations.get(doc, [None, None, None])[2]
    return order


def _next_chapter(app, doctree, docname):
    if is_api_page(docname) or app.builder.format != "html":
        return
    relations = app.env.collect_relations()
    nxt = relations.get(docname, [None, None, None])[2]
    if nxt is None or is_api_page(nxt):
        return
    ref = nodes.reference(
        "",
        app.env.titles[nxt].astext(),
        internal=True,
        refuri=app.builder.get_relative_uri(docname, nxt),
    )
    para = nodes.paragraph("", "", classes=["tspaper-next"])
    para += [nodes.Text("Next: "), ref]
    doctree.append(para)


#: The text of myst-nb's status marks.
STATUS_TEXT = {"✅": "ok", "❌": "failed"}


class StatusTableInOrder(SphinxPostTransform):
    """Sort ``{nb-exec-table}`` in reading order, with text marks (before myst-nb's, 8)."""

    default_priority = 7

    def run(self, **kwargs) -> None:
        """Replace each placeholder by the table in reading order."""
        from myst_nb.ext.execution_tables import (
            ExecutionStatsNode,
            make_stat_table,
        )
        from myst_nb.sphinx_ import NbMetadataCollector

        order = {d: i for i, d in enumerate(reading_order(self.env))}
        here = self.env.docname
        for node in list(self.document.findall(ExecutionStatsNode)):
            table = make_stat_table(
                here, NbMetadataCollector.get_doc_data(self.env)
            )
            for text in list(table.findall(nodes.Text)):
                if str(text) in STATUS_TEXT:
                    text.parent.replace(
                        text, nodes.Text(STATUS_TEXT[str(text)])
                    )
            for tbody in table.findall(nodes.tbody):
                rows = list(tbody.children)
                rows.sort(
                    key=lambda r: order.get(_row_doc(r, here), len(order))
                )
                tbody.children = rows
            node.replace_self(table)


def _row_doc(row, here: str) -> str:
    xref = next(iter(row.findall(addnodes.pending_xref)), None)
    if xref is None:
        return ""
    base = posixpath.dirname(here)
    return posixpath.normpath(posixpath.join(base, xref["reftarget"]))


def setup(app):
    """Connect the handlers; the links are cut before the theme renders them."""
    app.connect("html-page-context", _cut_links, priority=400)
    app.connect("doctree-resolved", _next_chapter)
    app.add_post_transform(StatusTableInOrder)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
