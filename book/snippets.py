"""The HTML the book's pages hold beside their markdown: a diff as coloured lines, a source
file with one anchor per line (highlighted by Pygments), and the highlighting's style sheet.
"""

import html
import re

from pygments import lex
from pygments.formatters import HtmlFormatter
from pygments.lexers import TextLexer, get_lexer_by_name, get_lexer_for_filename
from pygments.token import STANDARD_TYPES
from pygments.util import ClassNotFound


def diff_html(lines, before, after):
    """A unified diff as coloured lines: additions, removals, hunk headers, context."""
    rows = []
    for line in lines:
        kind = ("file" if line.startswith(("---", "+++")) else "hunk" if line.startswith("@@")
                else "add" if line.startswith("+") else "del" if line.startswith("-") else "ctx")
        rows.append(f'<span class="{kind}">{html.escape(line) or " "}</span>')
    if not lines:
        rows.append('<span class="ctx">(the two files are the same)</span>')
    return (f'<pre class="stage-diff" data-before="{html.escape(before)}" data-after="{html.escape(after)}">'
            + "".join(rows) + "</pre>")


def lexer_for(path):
    if path.endswith((".glsl", ".vert", ".frag", ".comp")):
        return get_lexer_by_name("glsl")
    try:
        return get_lexer_for_filename(path)
    except ClassNotFound:
        return TextLexer()


def source_html(path, code):
    """`code` as <pre>, one <span id="LN"> per line with its number as a link."""
    lines, current = [], []
    for token, value in lex(code, lexer_for(path)):
        css = ""
        while token not in STANDARD_TYPES:
            token = token.parent
        css = STANDARD_TYPES.get(token, "")
        for k, piece in enumerate(value.split("\n")):
            if k:
                lines.append("".join(current))
                current = []
            if piece:
                escaped = html.escape(piece)
                current.append(f'<span class="{css}">{escaped}</span>' if css else escaped)
    if current:
        lines.append("".join(current))
    if code.endswith("\n") and lines and lines[-1] == "":
        lines.pop()
    rows = [f'<span class="line" id="L{n}"><a class="ln" href="#L{n}">{n}</a>{text}</span>'
            for n, text in enumerate(lines, 1)]
    # One line of HTML: no blank line can end the block early, and each span is a line.
    return '<pre class="source">' + "".join(rows) + "</pre>"


def pygments_css():
    light = HtmlFormatter(style="default").get_style_defs([".light .source", ".rust .source"])
    dark = HtmlFormatter(style="monokai").get_style_defs([".coal .source", ".navy .source", ".ayu .source"])
    # The page's own background, not the style's.
    return re.sub(r"background(-color)?: #[0-9a-fA-F]+;?", "", light + "\n" + dark)
