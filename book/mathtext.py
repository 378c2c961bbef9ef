"""The course's equations, written as plain text in its markdown (I = Ia·ka + Ip·kd·(N·L) + ...,
R = 2N(N·L) − L, (M⁻¹)ᵀ), found and turned into TeX for KaTeX.

The markdown stays as it reads in the repository; the book wraps each equation in
`<span class="math" data-tex="TEX">original text</span>` (a `<div>` for a displayed one), and
book/theme/math.js typesets it when the page loads. The original text stays inside, so the
search index and a reader without scripts see the course's own notation.
"""

import html
import re

# The marks that make a run of text an equation rather than prose.
MARKS = "·⁻ᵀ^²³′"
OPERAND = r"[A-Za-z0-9().|⁻¹ᵀ²³′·^θαβ]+"
OPERATOR = r"[=+−/≤≥<>×]"
RUN = re.compile(rf"(?<![\w`\\/#&])({OPERAND}(?:[ ]{OPERATOR}[ ]{OPERAND})*)")
SYMBOLS = {"·": r"\cdot ", "−": "-", "≤": r"\le ", "≥": r"\ge ", "×": r"\times ", "⁻¹": "^{-1}",
           "ᵀ": r"^{\mathsf{T}}", "²": "^2", "³": "^3", "′": "'", "θ": r"\theta ", "α": r"\alpha ",
           "β": r"\beta "}
FUNCTIONS = {"cos", "sin", "max", "min"}
TOKEN = re.compile(r"⁻¹|[A-Za-z][A-Za-z0-9]*|\d+(?:\.\d+)?|\s+|.")


def tex(text):
    """The course's notation as TeX: Ia → I_a, N·L → N\\cdot L, (M⁻¹)ᵀ → (M^{-1})^{\\mathsf{T}}."""
    out = []
    for token in TOKEN.findall(text):
        if token in SYMBOLS:
            out.append(SYMBOLS[token])
        elif re.fullmatch(r"[Ik][a-z]", token):  # Ia, Ip, ka, kd, ks: a quantity and its subscript
            out.append(f"{token[0]}_{token[1]}")
        elif token in FUNCTIONS:
            out.append(f"\\{token} ")
        elif re.fullmatch(r"[A-Za-z][A-Za-z0-9]+", token):
            out.append(rf"\operatorname{{{token}}}")
        elif token in "{}%$&#_\\~":
            out.append("\\" + token)
        else:
            out.append(token)
    return "".join(out).strip()


def is_equation(text):
    """A whole run that reads as mathematics: it has a mark, every operand is symbol-like."""
    if re.fullmatch(r"I[ap]|k[ads]", text):  # a quantity of the equation named alone: kd
        return True
    if not any(mark in text for mark in MARKS):
        return False
    if text.count("(") != text.count(")"):
        return False
    for operand in re.split(rf" {OPERATOR} ", text):
        bare = operand.strip("()")
        if any(mark in operand for mark in MARKS):
            continue
        # A symbol, a number or a short call such as Ip(d); a word of three letters is prose.
        if re.search(r"[A-Za-z]{3}", bare) or not re.fullmatch(r"[A-Za-z0-9()|.]{1,6}", bare):
            return False
    return True


def trim(run):
    """A run without the prose around it: a sentence's full stop, an unmatched bracket."""
    start, end = 0, len(run)
    while end > start and run[end - 1] in ".":
        end -= 1
    while run[start:end].count("(") > run[start:end].count(")"):
        opening = run.find("(", start, end)
        start = opening + 1
    while run[start:end].count(")") > run[start:end].count("(") and run[end - 1] == ")":
        end -= 1
    return start, end


def span(text, display=False):
    kind = "math display" if display else "math"
    tag = "div" if display else "span"
    return (f'<{tag} class="{kind}" data-tex="{html.escape(tex(text), quote=True)}">'
            f"{html.escape(text, quote=False)}</{tag}>")


def inline(text):
    """`text` (markdown outside code spans and link targets) with its equations marked."""
    out, last = [], 0
    for match in RUN.finditer(text):
        found = longest_equation(match.group(1))
        if found is None:
            continue
        start, end = found
        at = match.start(1)
        out.append(text[last:at + start])
        out.append(span(text[at + start:at + end]))
        last = at + end
    out.append(text[last:])
    return "".join(out)


def longest_equation(run):
    """(start, end) of the longest equation that starts the run (N·L of "N·L = cos"), or None."""
    ends = [m.start() for m in re.finditer(rf" {OPERATOR} ", run)] + [len(run)]
    for end in reversed(ends):
        start, stop = trim(run[:end])
        if stop > start and is_equation(run[start:stop]):
            return start, stop
    return None


def display(lines):
    """A displayed block of equations (each line one or more, apart by wide gaps) as one
    typeset `<div>`, or None where a line is not all equations."""
    if not lines:
        return None
    equations = []
    for line in lines:
        for part in re.split(r"\s{3,}", line.strip()):
            if not is_equation(part) or "=" not in part:
                return None
            equations.append(part)
    text = "    ".join(equations)
    body = r" \qquad ".join(tex(e) for e in equations)
    return (f'<div class="math display" data-tex="{html.escape(body, quote=True)}">'
            f"{html.escape(text, quote=False)}</div>\n")
