"""Number glued tables as tables.

``{glue:figure}`` wraps any glued output in a figure, so a glued DataFrame
is numbered "Fig. N" among the plots. ``{glue:table}`` takes the same
argument and options, and makes a captioned table instead: it is numbered
with Sphinx's tables ("Table N", in its caption and in ``{numref}``), and
its caption stands above the data::

    ```{glue:table} tab_params
    :name: tab-params

    Parameters used in this book.
    ```

The HTML is that of a figure (``<figure class="tspaper-table">``, with the
``<figcaption>`` first, and the data in a ``tspaper-scroll`` box that
scrolls when wider than the column); ``book/_static/tspaper.css`` styles it.
"""

from docutils import nodes
from myst_nb.ext.glue.directives import PasteFigureDirective

CLASS = "tspaper-table"
#: The class of an intended scroll wrapper (book/_static/tspaper.css).
SCROLL = "tspaper-scroll"


class glued_table(nodes.figure):  # noqa: N801 (docutils names nodes in lower case)
    """A glued output with a caption, numbered as a table."""


class PasteTableDirective(PasteFigureDirective):
    """``{glue:table}``: as ``{glue:figure}``, numbered as a table."""

    def run(self):
        """Paste the glued output as a figure would, then make it a table."""
        name = self.options.pop("name", None)
        result = super().run()
        figure = result[0]
        if not isinstance(figure, nodes.figure):  # a glue warning
            return result
        table = glued_table(figure.rawsource, **figure.attributes)
        table.source, table.line = figure.source, figure.line
        captions = [
            c for c in figure.children if isinstance(c, nodes.caption)
        ]
        table.extend(captions)
        for child in figure.children:
            if not isinstance(child, nodes.caption):
                # The data scroll in their own box when wider than the column.
                child["classes"].append(SCROLL)
                table.append(child)
        table["classes"].append(CLASS)
        if name is not None:
            self.options["name"] = name
            self.add_name(table)
        return [table, *result[1:]]


def _visit(self, node):
    self.visit_figure(node)


def _depart(self, node):
    self.depart_figure(node)


def setup(app):
    """Register the node, its visitors and the directive with Sphinx."""
    visitors = {
        fmt: (_visit, _depart)
        for fmt in ("html", "latex", "text", "man", "texinfo")
    }
    app.add_enumerable_node(glued_table, "table", **visitors)
    app.add_directive_to_domain("glue", "table", PasteTableDirective)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
