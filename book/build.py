#!/usr/bin/env python3
"""Generates the course's web book from the repository's own files, then builds it with mdBook.

Nothing of the course is copied into book/: every page is made here, at build time, from
docs/learn.md (the front page), docs/tour.md (split at its `## ` chapters; chapter 7 at its
`### ` sections, one page per stage), the stage programs examples/0N-*.rs (shown whole, with
their diff from the stage before), exercises/*/README.md + hints.md + solutions/, the other
docs/*.md, and every source file the course links (one page each, with line anchors, so that
`file#L42` links land on the line). links.py rewrites the markdown for the book (links,
anchors, equations by mathtext.py); snippets.py makes the diffs' and source pages' HTML.

    book/build.py [--repo DIR] [--out DIR]

writes the mdBook project to target/book-project/ and the book to target/book/ (of the repo).
"""

import argparse
import difflib
import os
import posixpath
import re
import shutil
import subprocess
import sys
from pathlib import Path

sys.dont_write_bytecode = True  # the modules beside this file: no __pycache__ in the repository

from links import HEADING, Rewriter, headings, md_code, plain, slug, split, title_of  # noqa: E402
from snippets import diff_html, pygments_css, source_html  # noqa: E402

BOOK = Path(__file__).resolve().parent
STAGE_FILE = re.compile(r"^0(\d)-.*\.rs$")
EXERCISE_DIR = re.compile(r"^(\d+)-")


class Page:
    """One chapter of the book: its path under src/, its sidebar title, its markdown."""

    def __init__(self, path, title, source=None, text=""):
        self.path = path  # e.g. "tour/1-the-equation-three-times.md"
        self.title = title
        self.source = source  # the repository file it comes from, for link resolution
        self.text = text
        self.children = []


class Book(Rewriter):
    """The book's pages: which there are, their place in the sidebar, their markdown."""

    # --- discovery -------------------------------------------------------------------------

    def stages(self):
        files = sorted(p.name for p in (self.repo / "examples").glob("0*.rs") if STAGE_FILE.match(p.name))
        return [f"examples/{name}" for name in files]

    def exercises(self):
        folders = [p for p in (self.repo / "exercises").iterdir()
                   if p.is_dir() and EXERCISE_DIR.match(p.name) and (p / "README.md").exists()]
        folders.sort(key=lambda p: int(EXERCISE_DIR.match(p.name).group(1)))
        return [f"exercises/{p.name}" for p in folders]

    # --- pages -----------------------------------------------------------------------------

    def read(self, path):
        return (self.repo / path).read_text(encoding="utf-8")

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
        self.plan_tour()
        self.plan_exercises()
        self.plan_docs()

    def plan_tour(self):
        """The tour's chapters, chapter 7's stages, and which page holds each of its anchors."""
        tour = "docs/tour.md"
        text = self.read(tour)
        anchors = headings(text)
        chapters = split(text, 2)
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
            sections = split("\n".join(body), 3)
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
            count = len(headings("\n".join(lines)))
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

    def plan_exercises(self):
        """The exercise list, an exercise per folder, a solution per solutions/ folder."""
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
            for anchor in headings(self.read(readme)):
                self.anchors[(readme, anchor)] = page.path
            self.exercise_index.children.append(page)
            solution = f"exercises/solutions/{name}"
            if (self.repo / solution).is_dir():
                sol = Page(f"exercises/solutions/{name}.md", f"Solution: {plain(first.lstrip('# '))}", None)
                sol.folder, sol.exercise = solution, page
                page.solution = sol
                self.dirs[solution] = sol.path
                (self.solution_index or self.exercise_index).children.append(sol)

    def plan_docs(self):
        """The other pages of docs/: beyond the course, in name order."""
        self.beyond = []
        for doc in sorted((self.repo / "docs").glob("*.md")):
            path = f"docs/{doc.name}"
            if path in self.src:
                continue
            self.src[path] = path
            for anchor in headings(doc.read_text(encoding="utf-8")):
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
                for anchor in headings(self.read(repo)):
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
        text = self.transform(self.read(readme), readme, page.path, 0, headings(self.read(readme)))
        hints_file = f"{page.folder}/hints.md"
        if (self.repo / hints_file).exists():
            hints = split(self.read(hints_file), 2)[1:]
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


if __name__ == "__main__":
    main()
