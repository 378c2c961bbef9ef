#!/usr/bin/env python3
"""Generates the course's web book from the repository's own files, then builds it with mdBook.

Nothing of the course is copied into book/: every page is made here, at build time, from
docs/learn.md (the front page), docs/tour.md (split at its `## ` chapters; chapter 7 at its
`### ` sections, one page per stage), the stage programs examples/0N-*.rs (shown whole, with
their diff from the stage before), exercises/*/README.md + hints.md + solutions/, the other
docs/*.md, and every source file the course links (one page each, with line anchors, so that
`file#L42` links land on the line).

    book/build.py [--repo DIR] [--out DIR]

writes the mdBook project to target/book-project/ and the book to target/book/ (of the repo).
"""

import argparse
import difflib
import html
import os
import posixpath
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.dont_write_bytecode = True  # mathtext, beside this file: no __pycache__ in the repository

from pygments import lex
from pygments.formatters import HtmlFormatter
from pygments.lexers import TextLexer, get_lexer_by_name, get_lexer_for_filename
from pygments.token import STANDARD_TYPES, Token
from pygments.util import ClassNotFound

import mathtext

BOOK = Path(__file__).resolve().parent
IMAGE_SUFFIXES = {".png", ".svg", ".jpg", ".jpeg", ".gif", ".webp"}
STAGE_FILE = re.compile(r"^0(\d)-.*\.rs$")
EXERCISE_DIR = re.compile(r"^(\d+)-")
LINK = re.compile(r"(!?)\[((?:[^\[\]]|\[[^\]]*\])*)\]\(([^()\s]*(?:\([^()\s]*\)[^()\s]*)*)(\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def slug(text):
    """GitHub's heading anchor, which the repository's links use (and tests/docs.rs checks)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link keeps its text
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    return "".join(c for c in text.replace(" ", "-") if c.isalnum() or c in "-_")


def plain(text):
    """A heading as sidebar text: no code marks, links or emphasis."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    return text.replace("`", "").replace("**", "").replace("*", "")


def code_spans(text):
    """(start, end) of each code span of a paragraph."""
    return [(m.start(), m.end()) for m in re.finditer(r"(`+)(?!`).*?(?<!`)\1(?!`)", text, re.S)]


def md_code(text, language):
    """A fenced code block holding `text` exactly, whatever backticks it contains."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return f"{fence}{language}\n{text.rstrip(chr(10))}\n{fence}\n"


class Page:
    """One chapter of the book: its path under src/, its sidebar title, its markdown."""

    def __init__(self, path, title, source=None, text=""):
        self.path = path  # e.g. "tour/1-the-equation-three-times.md"
        self.title = title
        self.source = source  # the repository file it comes from, for link resolution
        self.text = text
        self.children = []


class Book:
    def __init__(self, repo):
        self.repo = repo
        self.src = {}  # repo markdown path -> default page path
        self.anchors = {}  # (repo markdown path, anchor) -> page path
        self.sources = {}  # repo file path -> source page path (filled while links resolve)
        self.images = set()  # repo paths of images the pages show
        self.dirs = {}  # repo directory -> page path
        self.warnings = []

    # --- discovery -------------------------------------------------------------------------

    def stages(self):
        files = sorted(p.name for p in (self.repo / "examples").glob("0*.rs") if STAGE_FILE.match(p.name))
        return [f"examples/{name}" for name in files]

    def exercises(self):
        folders = [p for p in (self.repo / "exercises").iterdir()
                   if p.is_dir() and EXERCISE_DIR.match(p.name) and (p / "README.md").exists()]
        folders.sort(key=lambda p: int(EXERCISE_DIR.match(p.name).group(1)))
        return [f"exercises/{p.name}" for p in folders]

    # --- markdown transforms ---------------------------------------------------------------

    def resolve(self, url, source, page):
        """The book's link for a repository link `url` written in `source`, shown on `page`."""
        if re.match(r"^[a-z][a-z0-9+.-]*:", url) or url.startswith("//"):
            return url
        path, _, anchor = url.partition("#")
        if path:
            target = posixpath.normpath(posixpath.join(posixpath.dirname(source), path))
        else:
            target = source
        if target.startswith("../") or target == "..":
            self.warnings.append(f"{source}: link {url} leaves the repository")
            return url
        full = self.repo / target
        if full.is_dir():
            if (full / "README.md").exists():
                target = posixpath.join(target, "README.md").lstrip("./") if target != "." else "README.md"
            else:
                book_path = self.dirs.setdefault(target, f"source/{target}/index.md")
                return self.relative(book_path, page) + (f"#{anchor}" if anchor else "")
        elif not full.exists():
            self.warnings.append(f"{source}: link {url}: {target} does not exist")
            return url
        suffix = posixpath.splitext(target)[1].lower()
        if suffix in IMAGE_SUFFIXES:
            self.images.add(target)
            return self.relative(target, page)
        if suffix == ".md":
            if target not in self.src:
                # mdBook renders a chapter named README.md as index.html: name it so.
                folder, name = posixpath.split(target)
                name = "index.md" if name.lower() == "readme.md" else name
                self.src[target] = posixpath.join("other", folder, name)
            book_path = self.anchors.get((target, anchor), self.src[target]) if anchor else self.src[target]
        else:
            book_path = self.sources.setdefault(target, f"source/{target}.md")
            # GitHub's line ranges (#L10-L20) land on their first line.
            anchor = re.sub(r"^(L\d+)-L\d+$", r"\1", anchor)
        link = self.relative(book_path, page)
        return link + (f"#{anchor}" if anchor else "")

    @staticmethod
    def relative(target, page):
        return posixpath.relpath(target, posixpath.dirname(page) or ".")

    def transform(self, text, source, page, shift=0, headings_of=None):
        """Links resolved, headings given their repository anchors, equations typeset."""
        anchors = list(headings_of) if headings_of is not None else self.headings(text)
        out, paragraph = [], []
        lines = text.split("\n")

        def flush():
            if paragraph:
                out.append(self.inline("\n".join(paragraph), source, page))
                paragraph.clear()

        i = 0
        while i < len(lines):
            line = lines[i]
            match = FENCE.match(line)
            if match:
                flush()
                fence, block = match.group(2), []
                j = i + 1
                while j < len(lines) and not (lines[j].strip().startswith(fence)
                                              and lines[j].strip().strip(fence[0]) == ""):
                    block.append(lines[j])
                    j += 1
                out.extend(self.code_block(line, block, fence, closed=j < len(lines)))
                i = j + 1
                continue
            previous_blank = i == 0 or not lines[i - 1].strip()
            # An indented block after a blank line that holds only equations is shown typeset.
            if previous_blank and line.startswith("    ") and line.strip():
                flush()
                j = i
                while j < len(lines) and lines[j].startswith("    ") and lines[j].strip():
                    j += 1
                display = mathtext.display([l.strip() for l in lines[i:j]])
                out.extend([display] if display else lines[i:j])
                i = j
                continue
            heading = HEADING.match(line)
            if heading:
                flush()
                level = max(1, len(heading.group(1)) - shift)
                title = heading.group(2)
                # The repository's anchor, given explicitly: the title may now hold typeset math.
                anchor = anchors.pop(0) if anchors else slug(title)
                out.append(f"{'#' * level} {self.inline(title, source, page)} {{#{anchor}}}")
            elif not line.strip():
                flush()
                out.append(line)
            else:
                paragraph.append(line)
            i += 1
        flush()
        return "\n".join(out)

    def code_block(self, header, block, fence, closed=True):
        """A ```text block of equations becomes display math; any other block stays."""
        info = header.strip()[len(fence):].strip()
        if info in ("", "text"):
            display = mathtext.display([l.strip() for l in block if l.strip()])
            if display:
                return [display]
        closing = [header[: len(header) - len(header.lstrip())] + fence] if closed else []
        return [header] + block + closing

    def inline(self, text, source, page, math=True):
        """Links of a paragraph resolved and its equations marked, outside code spans."""
        out, last = [], 0
        for link in LINK.finditer(text):
            if any(start < link.start() < end for start, end in code_spans(text)):
                continue
            out.append(self.prose(text[last:link.start()], math))
            bang, label, url, title = link.groups()
            label = self.inline(label, source, page, math) if not bang else label
            out.append(f"{bang}[{label}]({self.resolve(url, source, page)}{title or ''})")
            last = link.end()
        out.append(self.prose(text[last:], math))
        return "".join(out)

    @staticmethod
    def prose(text, math):
        if not math:
            return text
        out, last = [], 0
        for start, end in code_spans(text):
            out.append(mathtext.inline(text[last:start]))
            out.append(text[start:end])
            last = end
        out.append(mathtext.inline(text[last:]))
        return "".join(out)

    # --- pages -----------------------------------------------------------------------------

    def read(self, path):
        return (self.repo / path).read_text(encoding="utf-8")

    @staticmethod
    def split(text, level):
        """(heading line or None, body lines) sections of `text` at headings of `level` #s."""
        sections, current, fence = [], [None, []], None
        for line in text.split("\n"):
            match = FENCE.match(line)
            if match and not fence:
                fence = match.group(2)
            elif fence and line.strip().startswith(fence):
                fence = None
            elif not fence and re.match(rf"^#{{{level}}}\s", line):
                sections.append(current)
                current = [line, []]
                continue
            current[1].append(line)
        sections.append(current)
        return sections

    @staticmethod
    def headings(text):
        """The GitHub anchors of every heading of a file, in order, duplicates numbered."""
        seen, anchors, fence = {}, [], None
        for line in text.split("\n"):
            match = FENCE.match(line)
            if match and not fence:
                fence = match.group(2)
                continue
            if fence:
                if line.strip().startswith(fence):
                    fence = None
                continue
            heading = HEADING.match(line)
            if heading:
                base = slug(heading.group(2))
                count = seen.get(base, 0)
                seen[base] = count + 1
                anchors.append(base if count == 0 else f"{base}-{count}")
        return anchors

    def page_name(self, heading, chapter=""):
        """A short ASCII file name for a tour heading: its number (or its chapter's) and first words."""
        title = plain(HEADING.match(heading).group(2))
        number = re.match(r"^(\d+(?:\.\d+)*)\.?\s+", title)
        words = "".join(c for c in slug(title[number.end():] if number else title) if c.isascii()).split("-")
        stem = "-".join(w for w in words[:5] if w)
        prefix = number.group(1).replace(".", "-") if number else chapter
        return f"{prefix}-{stem}" if prefix else stem

    def plan(self):
        """Every page, its place in the sidebar, and which page holds each anchor."""
        self.front = Page("index.md", None, "docs/learn.md")
        self.src["docs/learn.md"] = "index.md"

        tour = "docs/tour.md"
        text = self.read(tour)
        anchors = self.headings(text)
        chapters = self.split(text, 2)
        intro = Page("tour/index.md", plain(chapters[0][1][0].lstrip("# ")) if chapters[0][1] else "The course", tour)
        intro.body = chapters[0][1]
        self.src[tour] = intro.path
        cursor = 0
        assign = [(intro, chapters[0][1], 0)]
        stage_files = self.stages()
        self.stage_pages = []
        for heading, body in chapters[1:]:
            chapter_number = re.match(r"^##\s+(\d*)", heading).group(1)
            page = Page(f"tour/{self.page_name(heading)}.md", plain(heading.lstrip("# ")), tour)
            intro.children.append(page)
            sections = self.split("\n".join(body), 3)
            stage_heading = any(s[0] and re.search(r"examples/0\d-", s[0]) for s in sections[1:])
            if stage_heading:
                assign.append((page, [heading] + sections[0][1], 1))
                for sub_heading, sub_body in sections[1:]:
                    sub = Page(f"tour/{self.page_name(sub_heading, chapter_number)}.md", plain(sub_heading.lstrip("# ")), tour)
                    stage = next((s for s in stage_files if s in sub_heading), None)
                    sub.stage = stage
                    page.children.append(sub)
                    assign.append((sub, [sub_heading] + sub_body, 2))
                self.stage_parent = page
            else:
                assign.append((page, [heading] + body, 1))
        # Each page's anchors, in file order, so that links find the page holding their heading.
        for page, lines, shift in assign:
            count = len(self.headings("\n".join(lines)))
            page.anchors = anchors[cursor:cursor + count]
            page.lines, page.shift = lines, shift
            cursor += count
            for anchor in page.anchors:
                self.anchors[(tour, anchor)] = page.path
        self.tour_pages = assign

        # A stage the tour has no section for still gets its page.
        covered = {getattr(p, "stage", None) for p, _, _ in assign}
        for stage in stage_files:
            if stage not in covered:
                page = Page(f"tour/stage-{Path(stage).stem}.md", f"Stage {stage}", tour)
                page.stage, page.lines, page.shift, page.anchors = stage, [f"# Stage `{stage}`"], 0, None
                (getattr(self, "stage_parent", None) or intro).children.append(page)
                assign.append((page, page.lines, 0))

        # Exercises, their solutions.
        self.exercise_index = Page("exercises/index.md", "The exercises", "exercises/README.md")
        self.src["exercises/README.md"] = self.exercise_index.path
        self.solution_index = None
        if (self.repo / "exercises/solutions/README.md").exists():
            self.solution_index = Page("exercises/solutions/index.md", "Solutions", "exercises/solutions/README.md")
            self.src["exercises/solutions/README.md"] = self.solution_index.path
        for folder in self.exercises():
            name = posixpath.basename(folder)
            readme = f"{folder}/README.md"
            first = self.read(readme).split("\n", 1)[0]
            page = Page(f"exercises/{name}.md", plain(first.lstrip("# ")), readme)
            page.folder = folder
            self.src[readme] = page.path
            for anchor in self.headings(self.read(readme)):
                self.anchors[(readme, anchor)] = page.path
            self.exercise_index.children.append(page)
            solution = f"exercises/solutions/{name}"
            if (self.repo / solution).is_dir():
                sol = Page(f"exercises/solutions/{name}.md", f"Solution: {plain(first.lstrip('# '))}", None)
                sol.folder, sol.exercise = solution, page
                page.solution = sol
                self.dirs[solution] = sol.path
                (self.solution_index or self.exercise_index).children.append(sol)

        # The other pages of docs/: beyond the course, in name order.
        self.beyond = []
        for doc in sorted((self.repo / "docs").glob("*.md")):
            path = f"docs/{doc.name}"
            if path in self.src:
                continue
            self.src[path] = path
            for anchor in self.headings(doc.read_text(encoding="utf-8")):
                self.anchors[(path, anchor)] = path
            self.beyond.append(path)

    def render(self):
        """Every page's markdown, links resolved (which discovers the source pages)."""
        pages = {}
        learn = self.read("docs/learn.md")
        self.front.title = plain(learn.split("\n", 1)[0].lstrip("# "))
        pages["index.md"] = self.transform(learn, "docs/learn.md", "index.md")

        for page, lines, shift in self.tour_pages:
            text = self.transform("\n".join(lines), "docs/tour.md", page.path, shift, list(page.anchors or []))
            stage = getattr(page, "stage", None)
            if stage:
                text += "\n\n" + self.stage_text(stage, page.path)
            pages[page.path] = text

        pages[self.exercise_index.path] = self.transform(self.read("exercises/README.md"), "exercises/README.md",
                                                         self.exercise_index.path)
        if self.solution_index:
            pages[self.solution_index.path] = self.transform(self.read(self.solution_index.source),
                                                             self.solution_index.source, self.solution_index.path)
        for page in self.exercise_index.children:
            pages[page.path] = self.exercise_text(page)
            solution = getattr(page, "solution", None)
            if solution:
                pages[solution.path] = self.solution_text(solution)

        for path in self.beyond:
            pages[path] = self.transform(self.read(path), path, path)

        # Markdown pages found only through links (README.md, CONTRIBUTING.md, ...): a page
        # each, until no new one appears.
        self.others = []
        done = set(pages)
        while True:
            todo = [(repo, book) for repo, book in self.src.items() if book not in done]
            if not todo:
                break
            for repo, book in todo:
                for anchor in self.headings(self.read(repo)):
                    self.anchors.setdefault((repo, anchor), book)
                pages[book] = self.transform(self.read(repo), repo, book)
                done.add(book)
                self.others.append((repo, book))
        return pages

    def stage_text(self, stage, page):
        """A stage's whole program and its diff from the stage before, from the files."""
        stages = self.stages()
        at = stages.index(stage)
        program = self.read(stage)
        source_page = self.sources.setdefault(stage, f"source/{stage}.md")
        lines = len(program.splitlines())
        out = [f"## The program: `{stage}` {{#the-program}}", "",
               f"The whole stage, {lines} lines, as the repository holds it "
               f"([with line numbers]({self.relative(source_page, page)})).", "",
               f'<div class="stage-program" data-stage="{stage}">', "", md_code(program, "rust"), "</div>", ""]
        if at == 0:
            out += ["## What it adds {#the-diff}", "",
                    "The first stage: everything is new, so it has no diff.", ""]
            return "\n".join(out)
        before = stages[at - 1]
        diff = difflib.unified_diff(self.read(before).splitlines(), program.splitlines(),
                                    fromfile=before, tofile=stage, lineterm="", n=3)
        out += [f"## What it adds to `{before}` {{#the-diff}}", "",
                f"`diff -u {before} {stage}`: lines it adds in green, lines it removes in red.", "",
                diff_html(list(diff), before, stage), ""]
        return "\n".join(out)

    def exercise_text(self, page):
        """An exercise: its README, its hints folded one at a time, the way to its solution."""
        readme = page.source
        text = self.transform(self.read(readme), readme, page.path, 0, self.headings(self.read(readme)))
        hints_file = f"{page.folder}/hints.md"
        if (self.repo / hints_file).exists():
            hints = self.split(self.read(hints_file), 2)[1:]
            text += "\n\n## Hints {#hints}\n\nOpen one at a time; the next appears when the one before is open.\n"
            for number, (heading, body) in enumerate(hints, 1):
                title = self.inline(heading.lstrip("# ").strip(), hints_file, page.path)
                body = self.transform("\n".join(body).strip(), hints_file, page.path)
                text += f'\n<details class="hint" id="hint-{number}"><summary>{title}</summary>\n\n{body}\n\n</details>\n'
        solution = getattr(page, "solution", None)
        if solution:
            text += (f"\n## Solution {{#solution}}\n\n[The reference solution]({self.relative(solution.path, page.path)}),"
                     f" `{solution.folder}/`, once `vkphong exercise check` passes or you are stuck"
                     f" past the last hint.\n")
        return text

    def solution_text(self, page):
        """A solution folder: each file whole, and what it changes in the exercise's file."""
        folder, exercise = page.folder, page.exercise
        out = [f"# {page.title}", "",
               f"The files of `{folder}/`. Back to [the exercise]({self.relative(exercise.path, page.path)}).", ""]
        for file in sorted((self.repo / folder).iterdir()):
            path = f"{folder}/{file.name}"
            text = file.read_text(encoding="utf-8")
            start = f"{exercise.folder}/{file.name}"
            out += [f"## `{file.name}`", ""]
            if (self.repo / start).exists():
                diff = difflib.unified_diff(self.read(start).splitlines(), text.splitlines(),
                                            fromfile=start, tofile=path, lineterm="", n=3)
                out += [f"What the solution changes in the starting file `{start}`:", "",
                        diff_html(list(diff), start, path), ""]
            language = {".rs": "rust", ".toml": "toml"}.get(file.suffix, "glsl" if file.suffix in
                                                           (".glsl", ".vert", ".frag", ".comp") else "text")
            out += ["The whole file:", "", md_code(text, language), ""]
        return "\n".join(out)

    def source_text(self, path, page):
        """A source file with one anchor per line (L1, L2, ...), highlighted by Pygments."""
        code = self.read(path)
        return (f"# `{path}`\n\nThe file as the book was built from it; each line number is a link"
                f" to that line.\n\n{source_html(path, code)}\n")

    def dir_text(self, folder, page):
        out = [f"# `{folder}/`", ""]
        for entry in sorted((self.repo / folder).iterdir()):
            if entry.is_file():
                target = self.sources.setdefault(f"{folder}/{entry.name}", f"source/{folder}/{entry.name}.md")
                out.append(f"- [`{entry.name}`]({self.relative(target, page)})")
        return "\n".join(out) + "\n"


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


def summary(book, pages):
    """SUMMARY.md: the sidebar, in reading order."""

    def entry(page, depth):
        lines = [f"{'  ' * depth}- [{page.title}]({page.path})"]
        for child in page.children:
            lines += entry(child, depth + 1)
        return lines

    out = ["# Summary", "", f"[{book.front.title}](index.md)", "", "# The course", ""]
    out += entry(book.tour_intro, 0)
    out += ["", "# Practice", ""]
    out += entry(book.exercise_index, 0)
    if book.solution_index:
        out += entry(book.solution_index, 0)
    if book.beyond or book.others:
        out += ["", "# Beyond the course", ""]
        for path in book.beyond:
            out.append(f"- [{title_of(pages[path], path)}]({path})")
        for repo, page in book.others:
            out.append(f"- [{title_of(pages[page], repo)}]({page})")
    out += ["", "# Source files", ""]
    for path, page in sorted(book.sources.items()):
        out.append(f"- [{path}]({page})")
    for folder, page in sorted(book.dirs.items()):
        if page.startswith("source/"):
            out.append(f"- [{folder}/]({page})")
    return "\n".join(out) + "\n"


def title_of(text, fallback):
    for line in text.split("\n"):
        heading = HEADING.match(line)
        if heading:
            return plain(re.sub(r"\s*\{#[^}]*\}$", "", heading.group(2)))
    return fallback


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", type=Path, default=BOOK.parent, help="the repository to build from")
    parser.add_argument("--out", type=Path, help="where the book goes (default REPO/target/book)")
    parser.add_argument("--katex", type=Path, help="KaTeX's dist/ (default REPO/target/book-tools/katex)")
    parser.add_argument("--mdbook", default="mdbook")
    parser.add_argument("--site-url", default="/", help="where the book is served (its 404 page needs it)")
    args = parser.parse_args()
    repo = args.repo.resolve()
    out = (args.out or repo / "target/book").resolve()
    project = repo / "target/book-project"
    katex = (args.katex or repo / "target/book-tools/katex").resolve()
    if not (katex / "katex.min.js").exists():
        sys.exit(f"book: no KaTeX in {katex}: run .ci/install-book first")

    book = Book(repo)
    book.plan()
    book.tour_intro = book.tour_pages[0][0]
    pages = book.render()
    # Source pages last: rendering the others is what finds them; a directory page adds more.
    for folder, page in list(book.dirs.items()):
        if page.startswith("source/"):
            pages[page] = book.dir_text(folder, page)
    for path, page in list(book.sources.items()):
        pages[page] = book.source_text(path, page)

    if project.exists():
        shutil.rmtree(project)
    src = project / "src"
    for path, text in pages.items():
        (src / path).parent.mkdir(parents=True, exist_ok=True)
        (src / path).write_text(text, encoding="utf-8")
    (src / "SUMMARY.md").write_text(summary(book, pages), encoding="utf-8")
    # No heading: mdBook's 404 page has a <base> at the site's root, so a heading's own
    # anchor link there would lead to the front page.
    (src / "404.md").write_text("**This page is not in the book.** Start again from"
                                " [the reading order](index.md).\n", encoding="utf-8")
    for image in sorted(book.images):
        (src / image).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(repo / image, src / image)
    shutil.copytree(katex, src / "katex", ignore=shutil.ignore_patterns("contrib", "*.mjs", "katex.js", "katex.css"))
    shutil.copytree(BOOK / "theme", project / "theme")
    (project / "theme" / "source.css").write_text(pygments_css(), encoding="utf-8")
    config = (BOOK / "book.toml").read_text(encoding="utf-8")
    config = config.replace("[output.html]\n", f'[output.html]\nsite-url = "{args.site_url}"\n', 1)
    config += f'\n[build]\nbuild-dir = "{os.path.relpath(out, project)}"\ncreate-missing = false\n'
    (project / "book.toml").write_text(config, encoding="utf-8")

    for warning in book.warnings:
        print(f"book: warning: {warning}", file=sys.stderr)
    result = subprocess.run([args.mdbook, "build", str(project)])
    if result.returncode != 0:
        sys.exit(f"book: mdbook build failed ({result.returncode})")
    if not (out / "index.html").exists():
        sys.exit(f"book: mdbook wrote no {out}/index.html")
    print(f"book: {len(pages)} pages ({len(book.stages())} stages, {len(book.exercises())} exercises,"
          f" {len(book.sources)} source files) in {out}")


def pygments_css():
    light = HtmlFormatter(style="default").get_style_defs([".light .source", ".rust .source"])
    dark = HtmlFormatter(style="monokai").get_style_defs([".coal .source", ".navy .source", ".ayu .source"])
    # The page's own background, not the style's.
    return re.sub(r"background(-color)?: #[0-9a-fA-F]+;?", "", light + "\n" + dark)


if __name__ == "__main__":
    main()
