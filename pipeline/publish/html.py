"""HTML renderings of the figure page and of Markdown documents (the replication report).

Jinja2 templates (``pipeline/publish/templates/``, package data) give the structure; the
Markdown fragments (scene lines, each figure's ``numbers`` tables, the report) are converted by
Python-Markdown with its ``tables`` extension.  Autoescaping is on: only converted Markdown is
inserted as markup.
"""

from __future__ import annotations

import functools

import jinja2
import markdown
from markupsafe import Markup

from pipeline.publish.content import Page

STATUS_WORDS = {
    "pass": "pass",
    "differs": "differs from the paper (documented)",
    "fail": "FAIL",
    "not evaluated": "not evaluated",
    "unknown": "status unknown (no report yet)",
}


def markdown_html(text: str) -> Markup:
    """Markdown (with tables) converted to HTML, marked safe for the templates."""
    return Markup(markdown.markdown(text, extensions=["tables"], output_format="html"))


def _md_lines(lines: tuple[str, ...] | list[str]) -> Markup:
    return markdown_html("\n".join(lines))


@functools.cache
def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("pipeline.publish", "templates"),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["md"] = markdown_html
    env.filters["md_lines"] = _md_lines
    env.filters["status_class"] = lambda s: "status-" + str(s).replace(" ", "-")
    env.globals["STATUS_WORDS"] = STATUS_WORDS
    return env


def page_html(page: Page, report: str = "replication_report.html") -> str:
    """The figure page as one HTML document; claim links point into ``report``."""
    return _environment().get_template("page.html.j2").render(page=page, report=page.link_dir + report)


def document_html(title: str, text: str) -> str:
    """A Markdown document (the replication report) as one HTML document."""
    return _environment().get_template("document.html.j2").render(title=title, body=markdown_html(text))
